"""Metrics and the objective J on known signals, and the keys of a run's metrics."""

import math

import numpy as np
import pytest

import tether_env as te
from tether_env import physics as dyn
from tether_env.metrics import METRIC_KEYS, objective, objective_term, steady_state_time
from tether_env.units import STANDARD_GRAVITY_FT_S2


def test_objective_term_is_eq_16():
    # f(x) = exp(A1 x + A0) with A1 = k / x_lim, A0 = -k
    k, lim = 5.0, 800.0
    for x in (0.0, 189.0, 800.0, 2304.0):
        assert objective_term(x, lim, k) == pytest.approx(math.exp(k / lim * x - k))
    assert objective_term(800.0, 800.0, 5.0) == 1.0
    parts = objective(80.0, 30.0, 800.0, 750.0)
    assert parts["objective_J"] == pytest.approx(4.0)
    assert parts["objective_J"] == pytest.approx(sum(parts[k] for k in ("J_accel", "J_steady", "J_load", "J_miss")))


def _relative_velocity(t, accel_g):
    """Integrate a relative acceleration [g] along x into a relative velocity [ft/s]."""
    v = np.zeros((t.size, 3))
    v[1:, 0] = np.cumsum(accel_g[1:] * np.diff(t)) * STANDARD_GRAVITY_FT_S2
    return v


def test_steady_state_is_the_last_exceedance_after_snatch():
    t = np.arange(0.0, 40.0, 0.005)
    # a decaying oscillation of the relative acceleration after a snatch at 5 s
    accel = np.where(t > 5.0, 20.0 * np.exp(-(t - 5.0) / 2.0) * np.sin(2 * np.pi * (t - 5.0)), 0.0)
    v = _relative_velocity(t, accel)
    t_ss = steady_state_time(t, v, 5.0, band_g=0.5, window_s=0.05)
    # |20 exp(-(t - 5)/2)| drops below 0.5 g at t = 5 + 2 ln 40 = 12.38 s; the last peak above it comes before
    assert 11.0 < t_ss < 12.4
    assert steady_state_time(t, v, -1.0) == t[-1]  # never fully deployed: the flight time
    quiet = _relative_velocity(t, np.full(t.size, 0.1))
    assert steady_state_time(t, quiet, 5.0) == 5.0  # nothing exceeds the band: steady at snatch


@pytest.mark.parametrize("law", ["none", "lrm"])
def test_metrics_have_every_key_and_are_finite(law):
    result = te.simulate(law, te.Scenario(n_beads=20))
    assert set(METRIC_KEYS) <= set(result.metrics)
    assert all(math.isfinite(v) for v in result.metrics.values())
    m = result.metrics
    assert m["max_tension_lbf"] <= m["max_tension_flight_lbf"] + 1e-9
    assert m["max_follower_accel_g"] <= m["max_follower_accel_flight_g"] + 1e-9
    assert m["snatch_time_s"] <= m["t_steady_s"] < m["impact_time_s"]
    if law == "none":
        assert m["miss_distance_ft"] == 0.0
    else:
        assert m["miss_distance_ft"] > 0.0


def test_divergence_stops_with_an_error_not_nan():
    sim = te.Deployment(te.Scenario(n_beads=20))
    sim.params[dyn.P_DT] *= 8.0  # far beyond the stability limit the simulator chose
    with pytest.raises(te.SimulationDivergedError, match="diverged"):
        sim.advance(2.0)


def test_runs_are_deterministic():
    a = te.simulate("lrm", te.Scenario(n_beads=20))
    b = te.simulate("lrm", te.Scenario(n_beads=20))
    assert a.metrics == b.metrics
    np.testing.assert_array_equal(a.follower_position_ft, b.follower_position_ft)
    np.testing.assert_array_equal(a.element_tension_lbf, b.element_tension_lbf)


def test_undeployed_steady_time_grows_with_the_line_left_on_the_reel():
    """Holding the reel shut is charged by the line left on it, continuously (no flat penalty)."""
    from tether_env.metrics import undeployed_penalty_s

    q = te.ObjectiveParams()
    assert undeployed_penalty_s(1000.0, 1000.0, q) == 0.0
    assert undeployed_penalty_s(1000.0, 500.0, q) == pytest.approx(500.0 / q.undeployed_rate_fps)
    scenario = te.Scenario(n_beads=10)
    shut = te.simulate(te.ConstantBrake(5000.0), scenario).metrics
    assert shut["deployed"] == 0.0
    assert shut["t_steady_s"] == pytest.approx(shut["impact_time_s"] + 1000.0 / q.undeployed_rate_fps, rel=1e-3)
    partial = te.simulate(te.LLM(r1=60.0, r2=100.0), scenario)  # stalls part-way out
    assert partial.metrics["deployed"] == 0.0
    left = 1000.0 - partial.payout_ft[-1]
    assert 0.0 < left < 1000.0
    expected = partial.impact_time_s + left / q.undeployed_rate_fps
    assert partial.metrics["t_steady_s"] == pytest.approx(expected, abs=0.01)
    assert partial.metrics["J_steady"] < shut["J_steady"]
