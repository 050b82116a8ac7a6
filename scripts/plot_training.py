"""Training curves: the evaluation's mean J against training steps, beside the fixed laws.

``python scripts/plot_training.py RUN [RUN ...] [--offsets N ...] --out PATH`` reads each
run's ``evaluations.json`` (written by ``python train.py``; RUN is its run folder or the
file itself, such as ``models/residual.evaluations.json``) and plots the mean J of the
evaluation scenarios (the first of the validation set) against the training steps, with
the distribution-wide fixed laws' mean J on the same scenarios as horizontal lines (those
of the first run), and the win rates against them. ``--offsets`` adds a number of steps to
each run's: a run started from another's model (``-i``) counts its steps from zero, and
its offset places it after the step of that model. ``--log`` draws J on a logarithmic axis
with every fixed law on it.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+",
                        help="run folders of python train.py, or their evaluations.json files")
    parser.add_argument("--offsets", type=int, nargs="*", default=None,
                        help="steps added to each run's (default 0 each)")
    parser.add_argument("--labels", nargs="*", default=None, help="a label per run (default: the folder names)")
    parser.add_argument("--log", action="store_true",
                        help="a logarithmic axis of J, with every fixed law on it (runs whose J spans decades)")
    parser.add_argument("--out", type=Path, required=True, help="PNG to write")
    args = parser.parse_args()
    labels = args.labels or [f"{run.parent.name}/{run.name}" for run in args.runs]
    offsets = args.offsets or [0] * len(args.runs)
    if len(labels) != len(args.runs) or len(offsets) != len(args.runs):
        parser.error("give one label and one offset per run")
    records = [json.loads((run if run.is_file() else run / "evaluations.json").read_text()) for run in args.runs]
    fig = Figure(figsize=(10.0, 4.0), dpi=110)
    FigureCanvasAgg(fig)
    ax, ax_win = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    baselines: dict[str, float] = {}
    for data, label, offset in zip(records, labels, offsets, strict=True):
        steps = [offset + e["timesteps"] for e in data["evaluations"]]
        line = ax.plot(steps, [e["objective_J_mean"] for e in data["evaluations"]], marker="o", markersize=3,
                       label=label)[0]
        for spec, style in zip(data["baselines"], ("--", "-.", ":"), strict=False):
            wins = [e["win_rate"][spec] for e in data["evaluations"]]
            ax_win.plot(steps, wins, linestyle=style, color=line.get_color(), label=f"{label} vs {spec}")
        if not baselines:
            baselines = {spec: float(np.mean(b["objective_J"])) for spec, b in data["baselines"].items()}
    drawn = {spec: value for spec, value in baselines.items() if args.log or spec.startswith("taper")}
    others = ", ".join(f"{spec} {value:.3g}" for spec, value in baselines.items() if spec not in drawn)
    for (spec, value), style in zip(drawn.items(), (":", "--", "-."), strict=False):
        ax.axhline(value, linestyle=style, color="k", label=f"{spec} (passive)")
    if args.log:
        ax.set_yscale("log")
    ax.set_xlabel("training steps")
    ax.set_ylabel("mean J on the evaluation scenarios")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"mean J (off the chart: {others})" if others else "mean J", fontsize=9)
    ax_win.set_xlabel("training steps")
    ax_win.set_ylabel("win rate (lower J than the law)")
    ax_win.set_ylim(-0.02, 1.02)
    ax_win.grid(True, alpha=0.3)
    ax_win.legend(fontsize=7)
    ax_win.set_title("win rate on the evaluation scenarios", fontsize=9)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out)
    print(f"saved {args.out}")


if __name__ == "__main__":
    main()
