"""The coarse tail (tether_env.tail): an approximation of the settled end of a flight, held to the full one."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tether_env  # noqa: F401
from agents.tail_check import main as validate
from tether_env.tail import clear_tail_cache


def fly(env, seed):
    env.reset(seed=seed)
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(env.neutral_action)
        done = terminated or truncated
    return info["metrics"]


@pytest.mark.parametrize("tail_beads", [0, 1, 2.5, "10", True])
def test_a_bad_tail_is_a_clear_error(tail_beads):
    with pytest.raises(ValueError, match="tail_beads"):
        gym.make("TetherReelRandom-v1", tail_beads=tail_beads)


def test_the_tail_leaves_the_deployment_window_alone_and_j_within_its_bound():
    full = gym.make("TetherReelResidualRandom-v1", n_beads=25).unwrapped
    tail = gym.make("TetherReelResidualRandom-v1", n_beads=25, tail_beads=6).unwrapped
    for seed in range(8):
        exact, approximate = fly(full, seed), fly(tail, seed)
        for key in ("t_steady_s", "max_tension_lbf", "max_follower_accel_g", "snatch_time_s"):
            assert approximate[key] == exact[key], key
        assert approximate["objective_J"] == pytest.approx(exact["objective_J"], rel=1e-3)
        assert abs(approximate["miss_distance_ft"] - exact["miss_distance_ft"]) < 1.0
        assert approximate["impact_range_ft"] != exact["impact_range_ft"]  # the tail did fly: not the full flight


def test_the_validation_command_writes_its_bounds(tmp_path):
    clear_tail_cache()
    out = tmp_path / "tail.json"
    assert validate(["--scenarios", "3", "--beads", "25", "--tail-beads", "6", "--json", str(out)]) == 0
    import json

    report = json.loads(out.read_text())
    assert report["scenarios"] == 3
    assert np.isfinite(report["objective_J"]["max_relative"])
    assert report["t_steady_s"]["max_abs"] == 0.0


@pytest.mark.parametrize("max_flight_time_s", [12.0, 30.0])  # before the follower settles, and after
def test_a_flight_cut_short_with_a_tail_is_truncated_as_without(max_flight_time_s):
    outcomes = []
    for tail_beads in (None, 6):
        env = gym.make("TetherReel-v1", n_beads=25, tail_beads=tail_beads, max_flight_time_s=max_flight_time_s)
        env.reset(seed=0)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(env.unwrapped.neutral_action)
            done = terminated or truncated
        outcomes.append((terminated, truncated, info["metrics"]))
    assert outcomes[0] == outcomes[1] == (False, True, None)


def test_a_no_brake_flight_with_a_tail_cut_into_pieces_lands_on_the_same_bits():
    from tether_env import Scenario, ScenarioRanges
    from tether_env.simulate import advance_many
    from tether_env.tail import nominal_impact_with_tail_ft, nominal_impacts_with_tail_ft, nominal_tail_flight

    scenarios = ScenarioRanges().draw(3, 5, Scenario(n_beads=25))
    clear_tail_cache()
    serial = [nominal_impact_with_tail_ft(s, 6) for s in scenarios]
    clear_tail_cache()
    flights = [nominal_tail_flight(s, 6) for s in scenarios]
    for _ in range(12):  # a piece of each at a time, side by side, as a batch flies them
        pieces = [(f, p) for f in flights if (p := f.piece()) is not None]
        outcomes = advance_many([p[0] for _, p in pieces], [p[1] for _, p in pieces],
                                stop_at_lock=[p[2] for _, p in pieces])
        for (flight, _), outcome in zip(pieces, outcomes, strict=True):
            flight.advanced(outcome)
    assert flights[0].sim.locked  # the pieces went past the lock
    nominal_impacts_with_tail_ft([(s, 6) for s in scenarios[:2]])  # two finished together, the last alone
    assert [nominal_impact_with_tail_ft(s, 6) for s in scenarios] == serial
    assert nominal_tail_flight(scenarios[0], 6) is None  # cached


def test_a_no_brake_flight_that_diverged_in_a_batch_piece_raises_when_finished():
    from tether_env import Scenario
    from tether_env.simulate import SimulationDivergedError
    from tether_env.tail import nominal_impact_with_tail_ft, nominal_tail_flight

    scenario = Scenario(n_beads=12)
    clear_tail_cache()
    flight = nominal_tail_flight(scenario, 4)
    flight.advanced(SimulationDivergedError("a piece flown beside a batch step diverged"))
    with pytest.raises(SimulationDivergedError):
        nominal_impact_with_tail_ft(scenario, 4)
    assert nominal_tail_flight(scenario, 4) is not flight  # dropped: the next call starts afresh
    clear_tail_cache()


def test_the_no_brake_shortcut_check_writes_its_errors(tmp_path):
    from agents.nominal_check import main as check

    out = tmp_path / "nominal.json"
    assert check(["--scenarios", "2", "--beads", "12", "--coarse", "6", "--sweep-points", "5", "--json", str(out)]) == 0
    import json

    report = json.loads(out.read_text())
    assert report["coarser_lines"]["coarse"]["6"]["shift_ft_max"] > 0.0  # a coarser line lands elsewhere
    assert set(report["interpolated_map"]) == {"drop_speed_fps", "mass_ratio", "drag_ratio", "stiffness_factor"}
    with pytest.raises(ValueError, match="sweep_points"):
        check(["--sweep-points", "4"])
