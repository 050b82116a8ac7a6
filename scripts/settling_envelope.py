"""How the follower's swings after the snatch decay, at several bead counts: the envelope behind a time to steady state.

``python scripts/settling_envelope.py --case validation:2 --law none --beads 200,400,800
[--model material] [--from 5 --to 17 --bin 0.5] [--step-scale 1]`` flies one case of the bead-count study
(``python -m agents.bead_count``) at each count and prints, for each bin of ``--bin``
seconds, the largest relative acceleration of follower and lead [g], averaged over the
objective's window as the time to steady state reads it (:func:`tether_env.metrics.relative_acceleration_g`),
then each count's snatch time, the pay-out rate the line reached full length at (the last
record before the snatch) [ft/s], the peak load [lbf] and when, and the time to steady state [s].
"""

from __future__ import annotations

import argparse

import numpy as np

import tether_env as te
from agents import bead_count
from tether_env.metrics import relative_acceleration_g


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="validation:2", help="design_point or SET:i, as the study labels them")
    parser.add_argument("--law", default="none", help="a law of the study")
    parser.add_argument("--beads", default="200,400,800", help="bead counts, comma-separated")
    parser.add_argument("--model", choices=sorted(bead_count.MODELS), default="material", help="line model")
    parser.add_argument("--from", dest="start", type=float, default=5.0, help="first bin's start [s]")
    parser.add_argument("--to", dest="stop", type=float, default=17.0, help="last bin's end [s]")
    parser.add_argument("--bin", type=float, default=0.5, help="bin width [s]")
    parser.add_argument("--step-scale", type=float, default=1.0,
                        help="the physics step as a fraction of the stable step (default 1), to tell time-step "
                             "error from the bead count's")
    args = parser.parse_args()
    beads = [int(b) for b in args.beads.split(",")]
    window = te.ObjectiveParams().steady_window_s
    traces, summary = [], []
    for n in beads:
        scenario = bead_count.with_model(bead_count.case(args.case), args.model).replace(n_beads=n)
        result = te.simulate(bead_count.make_law(args.law, args.model), scenario, step_scale=args.step_scale)
        relative_velocity = result.follower_velocity_fps - result.lead_velocity_fps
        traces.append(relative_acceleration_g(result.time_s, relative_velocity, window))
        before = result.time_s < result.snatch_time_s
        arrival_fps = float(result.payout_rate_fps[before][-1]) if before.any() else float("nan")
        summary.append((n, result.snatch_time_s, arrival_fps, result.metrics))
    print(f"{args.case}, {args.law}, {args.model}, step scale {args.step_scale:g}: "
          f"largest relative acceleration [g] in each {args.bin} s")
    print("from [s] " + " ".join(f"{n:>8d}" for n in beads))
    for start in np.arange(args.start, args.stop, args.bin):
        cells = []
        for mid, accel in traces:
            inside = (mid >= start) & (mid < start + args.bin)
            cells.append(f"{accel[inside].max():8.2f}" if inside.any() else " " * 8)
        print(f"{start:8.2f} " + " ".join(cells))
    for n, snatch, arrival_fps, metrics in summary:
        print(f"{n} beads: snatch {snatch:.3f} s at {arrival_fps:.3f} ft/s, "
              f"peak load {metrics['max_tension_lbf']:.1f} lbf at {metrics['max_tension_time_s']:.3f} s, "
              f"time to steady state {metrics['t_steady_s']:.3f} s")


if __name__ == "__main__":
    main()
