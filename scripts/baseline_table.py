"""The README's table of the baselines, at the design point and over the distribution.

``python scripts/baseline_table.py [--episodes N] [--seed S] [--json PATH]`` runs
:func:`agents.evaluate.evaluate` for every fixed law (no brake; LRM, LLM and the tapered
rate limit with the paper's values where there are some, designed at the design point
and designed over the distribution) three ways: as the env's passive law (the physics
rate, no command), as a policy at the control rate in the ``"brake"`` action mode (the
law's force, held for 0.1 s), and, for the rate laws, as a policy in the ``"rate"`` mode
(the law's rate limit, enforced by the clutch at the physics rate). ``TetherReel-v0`` is
one episode; ``TetherReelRandom-v0`` is ``N`` episodes from seed ``S``, the same
scenarios for every policy. It prints Markdown tables and writes every summary as JSON.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from agents.evaluate import evaluate

LAWS = (
    "none",
    "lrm",
    "lrm:design_point",
    "lrm:distribution",
    "llm",
    "llm:design_point",
    "llm:distribution",
    "taper:design_point",
    "taper:distribution",
)
RATE_LAWS = ("lrm", "taper")


def ways(law: str) -> list[tuple[str, dict[str, Any]]]:
    """The ways a law is flown: (label, evaluate keywords)."""
    out: list[tuple[str, dict[str, Any]]] = [("passive", {"passive": True}), ("policy, brake", {})]
    if law.split(":")[0] in RATE_LAWS:
        out.append(("policy, rate", {"env_kwargs": {"action": "rate"}}))
    return out


def row(law: str, way: str, summary: dict[str, Any], with_spread: bool) -> str:
    """One Markdown row of a summary."""
    j = summary["objective_J"]
    cells = [f"`{law}`", way, f"{j['mean']:.3g}"]
    if with_spread:
        cells += [f"{j['median']:.3g}", f"{j['p90']:.3g}", f"{j['worst']:.3g}"]
    for key in ("max_tension_lbf", "max_follower_accel_g", "t_steady_s", "miss_distance_ft"):
        cells.append(f"{summary[key]['mean']:.3g}")
    cells.append(str(summary["diverged"]))
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50, help="episodes of TetherReelRandom-v0")
    parser.add_argument("--seed", type=int, default=1000, help="seed of the first randomised episode")
    parser.add_argument("--json", type=Path, default=None, help="write every summary here")
    args = parser.parse_args()
    results: dict[str, Any] = {}
    for env_id, episodes, spread in (("TetherReel-v0", 1, False), ("TetherReelRandom-v0", args.episodes, True)):
        head = "| policy | flown as | mean J |" + (" median J | p90 J | worst J |" if spread else "")
        head += " load [lbf] | accel [g] | t_ss [s] | miss [ft] | diverged |"
        print(f"\n{env_id}, {episodes} episode(s) from seed {args.seed}\n")
        print(head)
        print("|" + " --- |" * (head.count("|") - 1))
        for law in LAWS:
            for way, kwargs in ways(law):
                out = evaluate(law, env_id, episodes=episodes, seed=args.seed, **kwargs)
                results[f"{env_id}/{law}/{way}"] = out["summary"]
                print(row(law, way, out["summary"], spread), flush=True)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=1) + "\n")
        print(f"\nsaved {args.json}")


if __name__ == "__main__":
    main()
