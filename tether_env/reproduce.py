"""Reproduce the paper's results table and Figs. 3-10.

``python -m tether_env.reproduce --out DIR --json PATH`` runs the nominal deployment, the
LRM and the LLM with the paper's printed R1, R2, and the LLM with the model's own
Nelder-Mead design (read from ``tether_env/data/designs/llm_design_point.json``, written by
``python -m tether_env.design --law llm --at design_point --json ...``; pass
``--redesign`` to run the design again). It prints the table against the paper's, writes
the figures as PNG files to DIR and the metrics as JSON to PATH.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .design import load_design
from .laws import LLM, LRM, NoBrake, ReelLaw
from .params import Scenario
from .simulate import DeploymentResult, metrics_json, simulate

PAPER_TABLE: dict[str, dict[str, float]] = {
    "nominal": {"max_tension_lbf": 2304.0, "max_follower_accel_g": 89.4, "t_steady_s": 13.6},
    "lrm": {"max_tension_lbf": 880.0, "max_follower_accel_g": 17.5, "t_steady_s": 27.2},
    "llm": {"max_tension_lbf": 189.0, "max_follower_accel_g": 5.6, "t_steady_s": 10.3},
}
"""The paper's results table (nominal / LRM / LLM)."""

PAPER_CURVES: dict[str, float] = {
    "nominal_snatch_time_s": 6.0,
    "lrm_payout_plateau_fps": 42.0,
    "lrm_snatch_time_s": 23.5,
    "llm_max_payout_rate_fps": 215.0,
}
"""Features of the paper's Figs. 4, 9 and 10 read from its text."""

CASE_LABELS = {
    "nominal": "nominal (no brake)",
    "lrm": "LRM (paper R1, R2)",
    "llm": "LLM (paper R1, R2)",
    "llm_designed": "LLM (designed here)",
}
CASE_STYLES: dict[str, dict[str, Any]] = {
    "nominal": {"color": "k", "ls": "-"},
    "lrm": {"color": "tab:blue", "ls": "-"},
    "llm": {"color": "tab:orange", "ls": ":"},
    "llm_designed": {"color": "tab:red", "ls": "-"},
}


def stored_llm_design() -> LLM:
    """The LLM designed by this model at the paper's scenario (``tether_env/data/designs/llm_design_point.json``)."""
    law = load_design("llm", "design_point")
    assert isinstance(law, LLM)
    return law


def payout_plateau_fps(result: DeploymentResult) -> float:
    """Median pay-out rate between 25 % and 75 % of the line out [ft/s] (the LRM's plateau)."""
    length = result.scenario.tether.length_ft
    mask = (result.payout_ft > 0.25 * length) & (result.payout_ft < 0.75 * length)
    return float(np.median(result.payout_rate_fps[mask])) if np.any(mask) else 0.0


def rate_before_full_length_fps(result: DeploymentResult) -> float:
    """Pay-out rate in the last record before the reel stops at full length [ft/s]."""
    if result.snatch_time_s < 0.0:
        return float(result.payout_rate_fps[-1])
    i = int(np.searchsorted(result.time_s, result.snatch_time_s)) - 1
    return float(result.payout_rate_fps[max(i, 0)])


def run_cases(llm_designed: ReelLaw, scenario: Scenario | None = None) -> dict[str, DeploymentResult]:
    """Simulate the four cases of the reproduction."""
    laws: dict[str, ReelLaw] = {"nominal": NoBrake(), "lrm": LRM(), "llm": LLM(), "llm_designed": llm_designed}
    return {name: simulate(law, scenario) for name, law in laws.items()}


def summary(results: dict[str, DeploymentResult]) -> dict[str, dict[str, Any]]:
    """The JSON written by ``--json``: each case's metrics, its law parameters and curve features."""
    out: dict[str, dict[str, Any]] = {}
    for name, result in results.items():
        entry: dict[str, Any] = metrics_json(result)
        params = result.law.design_parameters
        if params:
            entry["r1"], entry["r2"] = params
        entry["payout_plateau_fps"] = payout_plateau_fps(result)
        entry["rate_before_full_length_fps"] = rate_before_full_length_fps(result)
        out[name] = entry
    return out


def format_table(table: dict[str, dict[str, Any]]) -> str:
    """The model-against-paper table as text (Markdown)."""
    rows = [
        "| case | peak load [lbf] | paper | peak follower accel [g] | paper | t steady [s] | paper |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name in ("nominal", "lrm", "llm", "llm_designed"):
        m = table[name]
        ref = PAPER_TABLE["llm" if name.startswith("llm") else name]
        cells = [CASE_LABELS[name]]
        for key, fmt in (("max_tension_lbf", "{:.0f}"), ("max_follower_accel_g", "{:.1f}"), ("t_steady_s", "{:.1f}")):
            value, paper = m[key], ref[key]
            cells.append(f"{fmt.format(value)} ({(value - paper) / paper:+.0%})")
            cells.append(fmt.format(paper))
        rows.append("| " + " | ".join(cells) + " |")
    n, lrm, llm = table["nominal"], table["lrm"], table["llm_designed"]
    rows += [
        "",
        "| curve feature | model | paper |",
        "| --- | --- | --- |",
        f"| nominal snatch time [s] | {n['snatch_time_s']:.2f} | ~{PAPER_CURVES['nominal_snatch_time_s']:.0f} |",
        f"| LRM pay-out plateau [ft/s] | {lrm['payout_plateau_fps']:.1f} | "
        f"~{PAPER_CURVES['lrm_payout_plateau_fps']:.0f} |",
        f"| LRM snatch time [s] | {lrm['snatch_time_s']:.2f} | ~{PAPER_CURVES['lrm_snatch_time_s']} |",
        f"| designed LLM peak pay-out rate [ft/s] | {llm['max_payout_rate_fps']:.0f} | "
        f"~{PAPER_CURVES['llm_max_payout_rate_fps']:.0f} |",
        f"| designed LLM rate before full length [ft/s] | {llm['rate_before_full_length_fps']:.1f} | ~0 |",
        f"| paper-R LLM: peak load [lbf], snatch [s] | {table['llm']['max_tension_lbf']:.0f}, "
        f"{table['llm']['snatch_time_s']:.2f} | (knife edge, see README) |",
    ]
    return "\n".join(rows)


def plot_figures(results: dict[str, DeploymentResult], out_dir: Path) -> list[Path]:
    """Figures corresponding to the paper's Figs. 3-10, the cases on shared axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []

    def save(fig: Any, name: str) -> None:
        fig.tight_layout()
        path = out_dir / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)

    # Fig. 3: range of lead and follower, against time and as the trajectory
    fig, (ax_t, ax_x) = plt.subplots(1, 2, figsize=(11, 4.5))
    for name, r in results.items():
        st = CASE_STYLES[name]
        ax_t.plot(r.time_s, r.lead_position_ft[:, 0], label=f"lead, {CASE_LABELS[name]}", **st)
        ax_t.plot(r.time_s, r.follower_position_ft[:, 0], color=st["color"], ls="--", lw=0.8)
        ax_x.plot(r.lead_position_ft[:, 0], -r.lead_position_ft[:, 2], **st)
        ax_x.plot(r.follower_position_ft[:, 0], -r.follower_position_ft[:, 2], color=st["color"], ls="--", lw=0.8)
    ax_t.set(xlabel="time [s]", ylabel="downrange [ft]", title="range: lead (solid), follower (dashed)")
    ax_x.set(xlabel="downrange [ft]", ylabel="altitude [ft]", title="trajectory")
    ax_t.legend(fontsize=8)
    for ax in (ax_t, ax_x):
        ax.grid(alpha=0.3)
    fig.suptitle("Fig. 3: range of the lead and follower projectiles")
    save(fig, "fig03_range.png")

    for fig_no, attr, title in (
        (4, "lead_speed_fps", "Fig. 4: speed of the lead"),
        (5, "follower_speed_fps", "Fig. 5: speed of the follower"),
    ):
        fig, ax = plt.subplots(figsize=(7, 4))
        for name, r in results.items():
            ax.plot(r.time_s, getattr(r, attr), label=CASE_LABELS[name], **CASE_STYLES[name])
        ax.set(xlabel="time [s]", ylabel="speed [ft/s]", title=title)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        save(fig, f"fig{fig_no:02d}_{attr.removesuffix('_fps')}.png")

    # Figs. 6-8: tension in the element next to the follower, one panel per case, shared axes
    cases = [c for c in ("nominal", "lrm", "llm_designed") if c in results]
    fig, axes = plt.subplots(len(cases), 1, figsize=(7, 2.4 * len(cases)), sharex=True, sharey=True)
    for ax, name in zip(np.atleast_1d(axes), cases, strict=True):
        r = results[name]
        ax.plot(r.time_s, r.follower_element_tension_lbf, lw=0.7, color=CASE_STYLES[name]["color"])
        ax.set(ylabel="tension [lbf]", title=f"{CASE_LABELS[name]}")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    fig.suptitle("Figs. 6-8: tension in the line element adjacent to the follower")
    save(fig, "fig06-08_follower_element_tension.png")

    for fig_no, attr, ylabel, title in (
        (9, "payout_rate_fps", "pay-out rate [ft/s]", "Fig. 9: tether line pay-out rate"),
        (10, "payout_ft", "line out [ft]", "Fig. 10: tether line pay-out"),
    ):
        fig, ax = plt.subplots(figsize=(7, 4))
        for name, r in results.items():
            ax.plot(r.time_s, getattr(r, attr), label=CASE_LABELS[name], **CASE_STYLES[name])
        ax.set(xlabel="time [s]", ylabel=ylabel, title=title, xlim=(0, 30))
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        save(fig, f"fig{fig_no:02d}_{attr.removesuffix('_fps').removesuffix('_ft')}.png")
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: the table, the figures and the JSON."""
    parser = argparse.ArgumentParser(prog="python -m tether_env.reproduce", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("figures"), help="directory for the PNG figures")
    parser.add_argument("--json", type=Path, default=Path("results.json"), help="path of the metrics JSON")
    parser.add_argument("--redesign", action="store_true", help="run the LLM's Nelder-Mead design again (minutes)")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    if args.redesign:
        from .design import design

        llm_designed = design("llm").law
    else:
        llm_designed = stored_llm_design()
    results = run_cases(llm_designed)
    table = summary(results)
    print(format_table(table))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(table, indent=2, sort_keys=True) + "\n")
    print(f"\nmetrics: {args.json}")
    if not args.no_figures:
        for path in plot_figures(results, args.out):
            print(f"figure: {path}")
    print(f"({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
