"""Speed of our bead-chain kernel, and against MoorDyn on the same fixed-length line.

Run ``python benchmarks/bench_speed.py [--json PATH] [--cpu N] [--repeats R]``. In one
process pinned to one core it measures

1. the first kernel call (numba compilation, or loading numba's on-disk cache), timed
   apart on a short deployment, with the cache outcome read from numba's dispatcher
   statistics;
2. the paper's nominal deployment (100 beads, no brake) from release to ground impact,
   ``Deployment(...).run_to_impact()`` alone (``tether_env.simulate`` runs a second,
   nominal deployment for the miss distance);
3. our kernel on the paper's line at full length: 1000 ft in 100 segments, EA 62,500
   lbf, 0.01 lbf/ft, d 0.0082 ft, damping ratio 0.3, C_fp 1.1, C_sf 0.007, the 19.62-lbf
   follower with a constant C_D, towed at 500 ft/s straight behind the lead at the
   constant air density of 25,000 ft (``start="deployed"``, records every 5 ms);
4. MoorDyn on the same line (``time_moordyn``: only its loop of ``moordyn.Step`` calls,
   one per 10 ms coupling interval, sub-stepping internally at ``dtM``, no state
   read-back): RK2 (its default) at its stable step, RK4 at its stable step, and RK2 at
   the smaller step that is also stable on slack, damped segments (for reference; the
   towed line stays taut).

Each timing is the best of ``--repeats`` runs. The real-time factor (RTF) is simulated
seconds per wall-clock second; the ratios compare RTFs on the same simulated time.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
from machine import cpu_model

LINE_SECONDS = 10.0  # simulated time of the fixed-length line runs [s]
COUPLING_S = 0.01  # MoorDyn coupling interval (one moordyn.Step call) [s]
TARGET_DEPLOYMENT_WALL_S = 1.0
TARGET_RATIO = 3.0


def version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def best_of(repeats: int, run) -> tuple[float, float, object]:
    """Smallest and median wall time of ``run()`` (which returns (wall_s, payload)) over repeats."""
    best, payload, walls = math.inf, None, []
    for _ in range(repeats):
        wall, out = run()
        walls.append(wall)
        if wall < best:
            best, payload = wall, out
    return best, float(np.median(walls)), payload


def paper_line(te, units, aero, atmosphere):
    """Scenario and initial node states of the paper's towed 100-segment line."""
    altitude_m = units.ft_to_m(25_000.0)
    density, sound = (float(v) for v in atmosphere.standard_atmosphere(altitude_m))
    speed = units.ft_to_m(500.0)
    cd = float(aero.lead_drag_coefficient(speed / sound))
    sc = te.Scenario(
        drop_speed_fps=500.0,
        mass_ratio=0.01,  # 19.62 lbf follower on the 1962 lbf lead
        drag_ratio=2.0,
        tether_stiffness_lbf=62_500.0,
        n_beads=99,  # 100 segments
        lead=te.LeadParams(weight_lbf=1962.0, cd_mach=(0.0, 5.0), cd=(cd, cd)),
        tether=te.TetherParams(
            length_ft=1000.0,
            weight_per_length_lbf_ft=0.01,
            diameter_ft=0.0082,
            damping_ratio=0.3,
            skin_friction_cd=0.007,
            flat_plate_cd=1.1,
        ),
        environment=te.Environment(
            air_density_slug_ft3=units.kg_m3_to_slug_ft3(density),
            speed_of_sound_fps=units.m_to_ft(sound),
        ),
    )
    n = sc.n_beads + 1
    length = units.ft_to_m(sc.tether.length_ft)
    pos = np.zeros((n + 1, 3))
    pos[:, 0] = -np.linspace(0.0, length, n + 1)
    pos[:, 2] = -altitude_m
    vel = np.zeros((n + 1, 3))
    vel[:, 0] = speed
    return sc, pos, vel, cd


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, help="write the results to this JSON file")
    parser.add_argument("--cpu", type=int, help="core to pin to (default: the last one allowed)")
    parser.add_argument("--repeats", type=int, default=7, help="repeats per timing, best taken (>= 3)")
    args = parser.parse_args(argv)
    repeats = max(3, args.repeats)

    allowed = sorted(os.sched_getaffinity(0))
    cpu = allowed[-1] if args.cpu is None else args.cpu
    os.sched_setaffinity(0, {cpu})

    t0 = time.perf_counter()
    import tether_env as te
    from tether_env import aero, atmosphere, units
    from tether_env import physics as dyn

    import_s = time.perf_counter() - t0

    # -- 1. first kernel call: compilation or cache load -----------------------------------
    before_hits = sum(dyn.integrate.stats.cache_hits.values())
    before_misses = sum(dyn.integrate.stats.cache_misses.values())
    t0 = time.perf_counter()
    te.Deployment().advance(0.05)
    first_call_s = time.perf_counter() - t0
    hits = sum(dyn.integrate.stats.cache_hits.values()) - before_hits
    misses = sum(dyn.integrate.stats.cache_misses.values()) - before_misses
    if hits and not misses:
        cache = f"hit: loaded from numba's on-disk cache ({dyn.integrate.stats.cache_path})"
    elif misses:
        cache = "miss: compiled (and written to numba's on-disk cache)"
    else:
        cache = "unknown (no numba cache statistics): first call incl. compile or cache load"

    # -- 2. the paper's nominal deployment, release to impact -----------------------------
    def nominal():
        sim = te.Deployment(te.Scenario(), "none")
        t = time.perf_counter()
        sim.run_to_impact()
        return time.perf_counter() - t, sim

    dep_wall, dep_median, dep_sim = best_of(repeats, nominal)
    dep_simulated = dep_sim.time_s
    dep_steps = int(dep_sim.sc[dyn.S_STEPS])

    # -- 3. ours on the fixed-length line ----------------------------------------------
    sc, pos, vel, cd = paper_line(te, units, aero, atmosphere)

    def fixed_line():
        sim = te.Deployment(sc, "none", lead_prescribed=True, start="deployed", positions_m=pos, velocities_m_s=vel)
        t = time.perf_counter()
        sim.advance(LINE_SECONDS)
        return time.perf_counter() - t, sim

    line_wall, line_median, line_sim = best_of(repeats, fixed_line)
    line_simulated = line_sim.time_s

    rows = [
        {
            "name": "ours: nominal deployment, 100 beads, release to impact",
            "scheme": "semi-implicit Euler",
            "dt_s": dep_sim.dt,
            "steps": dep_steps,
            "simulated_s": dep_simulated,
            "wall_s": dep_wall,
            "median_wall_s": dep_median,
        },
        {
            "name": "ours: fixed-length line, 100 segments",
            "scheme": "semi-implicit Euler",
            "dt_s": line_sim.dt,
            "steps": int(line_sim.sc[dyn.S_STEPS]),
            "simulated_s": line_simulated,
            "wall_s": line_wall,
            "median_wall_s": line_median,
        },
    ]

    # -- 4. MoorDyn on the same line ------------------------------------------------------
    moordyn_version = version("moordyn")
    final_gap_m = None
    try:
        sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
        import moordyn_reference as md_ref

        md_ref._import_moordyn()
    except ImportError:
        md_ref = None
    if md_ref is not None:
        case = md_ref.line_case_from_scenario(sc, pos, vel)
        params = md_ref.moordyn_line_parameters(case)
        slack_dt = 0.9 * 2.0 / (2.0 * params.damping_ratio * params.omega_n_rad_s)  # RK2 on slack, damped segments
        variants = [
            ("MoorDyn: RK2 (default) at its stable step", "RK2", md_ref.moordyn_stable_dt(case, "RK2")),
            ("MoorDyn: RK4 at its stable step", "RK4", md_ref.moordyn_stable_dt(case, "RK4")),
            ("MoorDyn: RK2 at the slack-safe step", "RK2", min(slack_dt, md_ref.moordyn_stable_dt(case, "RK2"))),
        ]
        for name, scheme, dt in variants:

            def run(scheme=scheme, dt=dt):
                timing = md_ref.time_moordyn(
                    case, LINE_SECONDS, dt_s=dt, coupling_interval_s=COUPLING_S, time_scheme=scheme
                )
                return timing.wall_s, timing

            wall, median, timing = best_of(repeats, run)
            rows.append(
                {
                    "name": name,
                    "scheme": scheme,
                    "dt_s": timing.dt_s,
                    "steps": timing.n_couplings * timing.n_substeps,
                    "simulated_s": timing.simulated_s,
                    "wall_s": wall,
                    "median_wall_s": median,
                }
            )
            if final_gap_m is None:  # same line, same physics: where the followers end up
                final_gap_m = float(np.linalg.norm(timing.node_positions_m[-1] - line_sim.pos[-1]))

    for row in rows:
        row["rtf"] = row["simulated_s"] / row["wall_s"]
        row["wall_per_simulated_s"] = row["wall_s"] / row["simulated_s"]
        row["us_per_step"] = 1e6 * row["wall_s"] / row["steps"]

    ratios = {}
    if md_ref is not None:
        md_rk2, md_rk4 = rows[2]["rtf"], rows[3]["rtf"]
        ratios = {
            "ours_line_over_moordyn_rk2": rows[1]["rtf"] / md_rk2,
            "ours_line_over_moordyn_rk4": rows[1]["rtf"] / md_rk4,
            "ours_deployment_over_moordyn_rk2": rows[0]["rtf"] / md_rk2,
            "ours_deployment_over_moordyn_rk4": rows[0]["rtf"] / md_rk4,
        }

    out = {
        "machine": {
            "cpu_model": cpu_model(),
            "pinned_cpu": cpu,
            "cpus_allowed": len(allowed),
            "platform": platform.platform(),
        },
        "versions": {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "numba": version("numba"),
            "moordyn": moordyn_version,
            "tether_env": te.__version__,
        },
        "repeats": repeats,
        "import_s": import_s,
        "first_call_s": first_call_s,
        "numba_cache": cache,
        "deployment": {
            "impact_time_s": dep_simulated,
            "wall_s": dep_wall,
            "target_wall_s": TARGET_DEPLOYMENT_WALL_S,
            "meets_target": dep_wall < TARGET_DEPLOYMENT_WALL_S,
        },
        "line": {
            "segments": sc.n_beads + 1,
            "simulated_s": LINE_SECONDS,
            "record_interval_s": line_sim.record_interval_s,
            "moordyn_coupling_interval_s": COUPLING_S,
            "follower_cd": cd,
            "final_follower_gap_ours_vs_moordyn_m": final_gap_m,
        },
        "rows": rows,
        "ratios": ratios,
        "target_ratio": TARGET_RATIO,
    }
    report(out)
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
        print(f"\nwrote {args.json}")
    return out


def report(out: dict) -> None:
    m, v = out["machine"], out["versions"]
    print(f"machine: {m['cpu_model']}, pinned to cpu {m['pinned_cpu']} (of {m['cpus_allowed']} allowed)")
    print(
        f"versions: python {v['python']}, numpy {v['numpy']}, numba {v['numba']}, "
        f"moordyn {v['moordyn']}, tether-env {v['tether_env']}"
    )
    print(f"timings: best of {out['repeats']} repeats (median in brackets); RTF from the best\n")
    print(f"import tether_env: {out['import_s']:.3f} s")
    print(f"first kernel call (incl. compile or cache load, 0.05 s simulated): {out['first_call_s']:.3f} s")
    print(f"  numba cache: {out['numba_cache']}\n")
    header = (
        f"{'run':<56} {'step [s]':>9} {'steps':>8} {'sim [s]':>8} {'wall [s]':>9} {'(median)':>9} "
        f"{'us/step':>8} {'RTF':>7}"
    )
    print(header)
    print("-" * len(header))
    for r in out["rows"]:
        print(
            f"{r['name']:<56} {r['dt_s']:9.3e} {r['steps']:8d} {r['simulated_s']:8.2f} "
            f"{r['wall_s']:9.4f} {'(' + format(r['median_wall_s'], '.4f') + ')':>9} "
            f"{r['us_per_step']:8.2f} {r['rtf']:7.1f}"
        )
    d = out["deployment"]
    ok = "meets" if d["meets_target"] else "MISSES"
    print(f"\nnominal deployment: {d['wall_s']:.3f} s wall for {d['impact_time_s']:.2f} s ({ok} target < 1 s)")
    line = out["line"]
    print(
        f"line: {line['segments']} segments, {line['simulated_s']:g} s simulated; ours records every "
        f"{line['record_interval_s']:g} s, MoorDyn coupled every {line['moordyn_coupling_interval_s']:g} s "
        f"(no read-back); constant follower C_D {line['follower_cd']:.4f}"
    )
    if line["final_follower_gap_ours_vs_moordyn_m"] is not None:
        print(
            f"  follower position after {line['simulated_s']:g} s, ours vs MoorDyn RK2: "
            f"{1e3 * line['final_follower_gap_ours_vs_moordyn_m']:.1f} mm apart"
        )
    if out["ratios"]:
        r = out["ratios"]
        ok = "meets" if r["ours_line_over_moordyn_rk2"] >= out["target_ratio"] else "MISSES"
        print(
            f"RTF ratio, ours / MoorDyn RK2 on the same line: {r['ours_line_over_moordyn_rk2']:.2f} "
            f"({ok} target >= {out['target_ratio']:g}); vs RK4: {r['ours_line_over_moordyn_rk4']:.2f}"
        )
        print(
            f"RTF ratio, ours (nominal deployment) / MoorDyn RK2 (line): "
            f"{r['ours_deployment_over_moordyn_rk2']:.2f}; vs RK4: {r['ours_deployment_over_moordyn_rk4']:.2f}"
        )
    else:
        print("MoorDyn is not installed (pip install moordyn): no comparison")


if __name__ == "__main__":
    main(sys.argv[1:])
