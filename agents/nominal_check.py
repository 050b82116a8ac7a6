"""Two cheaper no-brake flights for the miss distance, against the full one: a coarser line, an interpolated map.

Every new scenario flies its deployment a second time with no brake, for the miss distance
(:func:`tether_env.tail.nominal_impact_with_tail_ft` with the coarse tail): about half of an
episode's physics at 100 beads (``docs/speed.md``). Either of two shortcuts would leave the
episode's own flight exact: fly the no-brake run on a coarser line, or interpolate its
impact point over the four randomised conditions from flights made beforehand.
``python -m agents.nominal_check [--scenarios 40] [--beads 100] [--coarse 10 25 50]
[--sweep-points 17] [--json PATH]`` measures both:

- **a coarser line**: for new scenarios of ``TetherReelResidualRandom-v1`` (seeds 1000, ...;
  the neutral action, so the distribution-wide taper; the tail), how far the no-brake impact
  point moves when that flight is flown at each ``--coarse`` bead count instead of
  ``--beads``, and the largest change of J that could make (the miss distance grown by the
  shift, Eq. 16), beside the miss distance and the miss term's share of J;
- **an interpolated map**: along each condition through the middle of its range,
  ``--sweep-points`` no-brake flights at ``--beads``; how far the impact point moves end to
  end, its largest second difference, and the error of linear interpolation between every
  other point at the points between.

Neither shortcut is in the package: ``docs/speed.md`` gives the figures that rule both out.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tether_env.env import TetherReelEnv
from tether_env.metrics import objective_term
from tether_env.params import ObjectiveParams, Scenario, ScenarioRanges, check_range
from tether_env.registration import ENV_KWARGS
from tether_env.simulate import NOMINAL_MAX_TIME_S, Deployment
from tether_env.tail import DEFAULT_TAIL_BEADS, TailFlight


def no_brake_impact_ft(scenario: Scenario, tail_beads: int) -> tuple[tuple[float, float], float]:
    """The no-brake impact point [ft] of a scenario with a coarse tail (uncached), and its wall time [s]."""
    start = time.perf_counter()
    flight = TailFlight(Deployment(scenario, "none"), min(tail_beads, scenario.n_beads), NOMINAL_MAX_TIME_S)
    flight.fly()
    end = flight.tail if flight.tail is not None else flight.sim
    return end.result().impact_point_ft, time.perf_counter() - start


def coarser_lines(scenarios: int, beads: int, coarse: Sequence[int]) -> dict:
    """Shift of the no-brake impact point [ft] and bound on J's change at each coarse bead count."""
    q = ObjectiveParams()
    env = TetherReelEnv(**{**ENV_KWARGS["TetherReelResidualRandom-v1"], "n_beads": beads,
                           "tail_beads": DEFAULT_TAIL_BEADS})
    misses, shares, full_s = [], [], []
    shifts: dict[int, list[float]] = {n: [] for n in coarse}
    j_changes: dict[int, list[float]] = {n: [] for n in coarse}
    costs: dict[int, list[float]] = {n: [] for n in coarse}
    for seed in range(1000, 1000 + scenarios):
        env.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(env.neutral_action)
            done = terminated or truncated
        metrics, scenario = info["metrics"], env.scenario
        reference, seconds = no_brake_impact_ft(scenario, DEFAULT_TAIL_BEADS)  # the env's own, to the bit
        full_s.append(seconds)
        misses.append(metrics["miss_distance_ft"])
        shares.append(metrics["J_miss"] / metrics["objective_J"])
        for n in coarse:
            impact, seconds = no_brake_impact_ft(scenario.replace(n_beads=n), DEFAULT_TAIL_BEADS)
            shift = math.hypot(impact[0] - reference[0], impact[1] - reference[1])
            grown = objective_term(metrics["miss_distance_ft"] + shift, q.miss_limit_ft, q.sharpness, q.weights[3])
            shifts[n].append(shift)
            j_changes[n].append((grown - metrics["J_miss"]) / metrics["objective_J"])
            costs[n].append(seconds)
    return {
        "miss_distance_ft": {"median": float(np.median(misses)), "max": float(np.max(misses))},
        "miss_share_of_J_median": float(np.median(shares)),
        "no_brake_flight_s": float(np.mean(full_s)),
        "coarse": {str(n): {"shift_ft_max": float(np.max(shifts[n])), "shift_ft_mean": float(np.mean(shifts[n])),
                            "J_change_max": float(np.max(j_changes[n])), "J_change_mean": float(np.mean(j_changes[n])),
                            "no_brake_flight_s": float(np.mean(costs[n]))} for n in coarse},
    }


def interpolated_map(beads: int, points: int) -> dict:
    """Along each condition through the middle of its range: how smooth the no-brake impact point is [ft]."""
    ranges, base = ScenarioRanges(), Scenario(n_beads=beads)
    names = ("drop_speed_fps", "mass_ratio", "drag_ratio", "stiffness_factor")
    middle = {name: 0.5 * sum(getattr(ranges, name)) for name in names}
    out = {}
    for name in names:
        low, high = getattr(ranges, name)
        xs = np.linspace(low, high, points)
        impacts = []
        for x in xs:
            v = {**middle, name: float(x)}
            scenario = base.replace(drop_speed_fps=v["drop_speed_fps"], mass_ratio=v["mass_ratio"],
                                    drag_ratio=v["drag_ratio"],
                                    tether_stiffness_lbf=v["stiffness_factor"] * base.tether_stiffness_lbf)
            impacts.append(no_brake_impact_ft(scenario, DEFAULT_TAIL_BEADS)[0])
        pts = np.array(impacts)
        between = np.stack([np.interp(xs[1::2], xs[::2], pts[::2, k]) for k in range(2)], axis=1)
        out[name] = {
            "end_to_end_ft": float(np.hypot(*(pts[-1] - pts[0]))),
            "second_difference_ft_max": float(np.hypot(*(pts[2:] - 2 * pts[1:-1] + pts[:-2]).T).max()),
            "interpolation_error_ft_max": float(np.hypot(*(between - pts[1::2]).T).max()),
        }
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m agents.nominal_check``: the two shortcuts' errors (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m agents.nominal_check", description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", type=int, default=40, help="new scenarios for the coarser lines")
    parser.add_argument("--beads", type=int, default=100, help="beads of the reference no-brake flight")
    parser.add_argument("--coarse", type=int, nargs="+", default=[10, 25, 50], help="coarser bead counts")
    parser.add_argument("--sweep-points", type=int, default=17, help="flights along each condition (odd)")
    parser.add_argument("--json", type=Path, default=None, help="write the report here")
    args = parser.parse_args(argv)
    check_range("scenarios", args.scenarios, 1, 100_000)
    check_range("sweep_points", args.sweep_points, 3, 10_001)
    if args.sweep_points % 2 == 0:
        raise ValueError(f"sweep_points must be odd, got {args.sweep_points}")
    report = {"beads": args.beads, "tail_beads": DEFAULT_TAIL_BEADS, "scenarios": args.scenarios,
              "coarser_lines": coarser_lines(args.scenarios, args.beads, args.coarse),
              "interpolated_map": interpolated_map(args.beads, args.sweep_points)}
    if args.json is not None:
        args.json.write_text(json.dumps(report, indent=2) + "\n")
    for n, row in report["coarser_lines"]["coarse"].items():
        print(f"no-brake flight at {n} beads: impact {row['shift_ft_mean']:.1f} ft off on average, "
              f"{row['shift_ft_max']:.0f} ft at most; J could change by {row['J_change_max']:.0%} of itself")
    for name, row in report["interpolated_map"].items():
        print(f"along {name}: {row['end_to_end_ft']:.0f} ft end to end, second differences up to "
              f"{row['second_difference_ft_max']:.1f} ft, interpolation off by "
              f"{row['interpolation_error_ft_max']:.1f} ft")
    return 0


if __name__ == "__main__":
    sys.exit(main())
