"""Reel laws against Eqs. 13-14, and the implicit friction step of the reel."""

import numpy as np
import pytest

import tether_env as te
from tether_env import physics as dyn
from tether_env.laws import B_COMMAND, B_RATE_CAP, B_RATE_DECEL, B_RATE_GAIN
from tether_env.units import FOOT_M, lbf_to_n


@pytest.mark.parametrize("rate", [0.0, 20.0, 42.62, 43.0, 45.0, 60.0])
def test_lrm_is_eq_13(rate):
    law = te.LRM()
    expected = 1697.26 * (rate - 42.62) ** 2 + 1.0 if rate >= 42.62 else 1.0
    assert law.force_lbf(500.0, rate) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("payout", [0.0, 100.0, 314.83, 500.0, 1000.0])
def test_llm_is_eq_14(payout):
    law = te.LLM()
    expected = 0.2511 * (payout - 314.83) + 1.0 if payout >= 314.83 else 1.0
    assert law.force_lbf(payout, 100.0) == pytest.approx(expected, rel=1e-12)


def test_none_and_constant():
    assert te.NoBrake().force_lbf(500.0, 100.0) == 0.0
    assert te.ConstantBrake(12.5).force_lbf(0.0, 0.0) == pytest.approx(12.5)


def test_implicit_lrm_step_solves_the_backward_euler_equation():
    b = te.LRM().coefficients(1000.0)
    length = 1000.0 * FOOT_M
    m_eff, dt = 1.2, 2.5e-4
    for rate, tension in [(13.0, 300.0), (13.1, 5000.0), (12.99, 0.0), (14.0, 100.0)]:
        u, applied = dyn.solve_reel_rate(b, 100.0, rate, tension, m_eff, dt, length)
        assert u >= 0.0
        if u > 0.0:
            residual = m_eff * (u - rate) / dt - (tension - dyn.brake_force(b, 100.0, u, length))
            assert abs(residual) < 1e-6 * max(1.0, tension)
            assert applied == pytest.approx(dyn.brake_force(b, 100.0, u, length), rel=1e-9)


def test_stopped_reel_stays_stopped_below_the_brake_force():
    b = te.ConstantBrake(50.0).coefficients(1000.0)
    length = 1000.0 * FOOT_M
    u, applied = dyn.solve_reel_rate(b, 10.0, 0.0, lbf_to_n(49.0), 1.0, 1e-3, length)
    assert u == 0.0
    assert applied == pytest.approx(lbf_to_n(49.0))  # static friction holds what the line pulls
    u, _ = dyn.solve_reel_rate(b, 10.0, 0.0, lbf_to_n(51.0), 1.0, 1e-3, length)
    assert u > 0.0
    # a brake far above the tension stops a moving reel but never reverses it
    u, applied = dyn.solve_reel_rate(b, 10.0, 0.01, 0.0, 1.0, 1e-3, length)
    assert u == 0.0
    assert 0.0 <= applied <= lbf_to_n(50.0)


def test_brake_force_interface_adds_its_force_to_the_passive_law():
    force = te.BrakeForce(force_max_lbf=50.0)
    b = force.coefficients(np.array([0.0]), te.LLM(), 1000.0)
    assert b[B_COMMAND] == pytest.approx(lbf_to_n(25.0))
    np.testing.assert_array_equal(np.delete(b, B_COMMAND), np.delete(te.LLM().coefficients(1000.0), B_COMMAND))
    b = force.coefficients(force.neutral, te.LLM(), 1000.0)
    np.testing.assert_array_equal(b, te.LLM().coefficients(1000.0))
    with pytest.raises(ValueError, match="force_max_lbf"):
        te.BrakeForce(force_max_lbf=-1.0)


def test_set_brake_holds_new_coefficients_and_rejects_bad_ones():
    sim = te.Deployment(te.Scenario(n_beads=10))
    b = te.ConstantBrake(25.0).coefficients(1000.0)
    sim.set_brake(b)
    np.testing.assert_array_equal(sim.brake, b)
    b[0] = 0.0  # the simulator keeps its own copy
    assert sim.brake[0] == pytest.approx(lbf_to_n(25.0))
    with pytest.raises(ValueError, match="coefficients"):
        sim.set_brake(np.zeros(3))
    with pytest.raises(ValueError, match="coefficients"):
        sim.set_brake(np.full(b.size, np.nan))


def test_a_held_brake_holds_the_reel():
    # A brake far above any tension keeps the line on the reel: pay-out stays 0.
    sim = te.Deployment(te.Scenario(n_beads=10), te.ConstantBrake(1e5))
    sim.advance(2.0)
    r = sim.result()
    assert np.all(r.payout_ft == 0.0)


@pytest.mark.parametrize(("payout", "rate"), [(0.0, 100.0), (0.0, 260.0), (700.0, 150.0), (950.0, 40.0), (1000.0, 6.0)])
def test_tapered_rate_limit_is_its_formula(payout, rate):
    law = te.TaperedRateLimit(r1=60.0, r2=250.0, end_rate_fps=5.0)
    v_ref = min(250.0, np.sqrt(2.0 * 60.0 * (1000.0 - payout) + 25.0))
    assert law.rate_limit_fps(payout) == pytest.approx(v_ref, rel=1e-12)
    expected = 1697.26 * (rate - v_ref) ** 2 + 1.0 if rate > v_ref else 1.0
    assert law.force_lbf(payout, rate) == pytest.approx(expected, rel=1e-12)
    b = law.coefficients(1000.0)
    kernel = dyn.brake_force(b, payout * FOOT_M, rate * FOOT_M, 1000.0 * FOOT_M)
    assert kernel == pytest.approx(lbf_to_n(expected), rel=1e-9)


def test_tapered_rate_limit_arrives_slowly_and_is_designable():
    law = te.TaperedRateLimit()
    result = te.simulate(law, te.Scenario(n_beads=20))
    assert result.metrics["deployed"] == 1.0
    # the rate follows the taper: just before full length it is near v_end, far below the cap
    near_end = (result.payout_ft > 990.0) & (result.payout_ft < 999.0)
    assert np.all(result.payout_rate_fps[near_end] < law.rate_limit_fps(990.0) + 2.0)
    assert result.max_payout_rate_fps < law.r2 + 5.0
    assert law.with_design_parameters(30.0, 200.0) == te.TaperedRateLimit(r1=30.0, r2=200.0)
    with pytest.raises(ValueError, match=r"TaperedRateLimit\.r1"):
        te.TaperedRateLimit(r1=0.0)


def test_rate_setpoint_replaces_the_cap_and_keeps_the_taper():
    taper = te.TaperedRateLimit(r1=60.0, r2=250.0)
    rate = te.RateSetpoint(rate_max_fps=200.0)
    b = rate.coefficients(np.array([0.0]), taper, 1000.0)
    assert b[B_RATE_CAP] == pytest.approx(100.0 * FOOT_M) and b[B_RATE_DECEL] == pytest.approx(60.0 * FOOT_M)
    assert b[B_RATE_GAIN] == pytest.approx(taper.coefficients(1000.0)[B_RATE_GAIN])
    b_none = rate.coefficients(np.array([0.0]), te.NoBrake(), 1000.0)
    assert b_none[B_RATE_GAIN] == pytest.approx(te.LRM().coefficients(1000.0)[B_RATE_GAIN])  # the LRM's clutch
    sim = te.Deployment(te.Scenario(n_beads=10), taper)
    sim.set_brake(b)
    sim.advance(3.0)
    assert sim.result().payout_rate_fps.max() < 101.0
    with pytest.raises(ValueError, match="rate_max_fps"):
        te.RateSetpoint(rate_max_fps=0.0)


def test_taper_with_an_llm_spring_adds_the_spring_force():
    hybrid = te.TaperedRateLimit(r1=60.0, r2=250.0).with_spring(te.LLM(r1=0.3, r2=300.0))
    assert (hybrid.spring_gain_lbf_ft, hybrid.spring_start_ft) == (0.3, 300.0)
    for payout, rate in [(100.0, 50.0), (600.0, 50.0), (950.0, 90.0)]:
        v_ref = min(250.0, np.sqrt(2.0 * 60.0 * (1000.0 - payout) + 1.0))
        expected = 1.0 + 0.3 * max(0.0, payout - 300.0) + (1697.26 * (rate - v_ref) ** 2 if rate > v_ref else 0.0)
        assert hybrid.force_lbf(payout, rate) == pytest.approx(expected, rel=1e-12)
        kernel = dyn.brake_force(hybrid.coefficients(1000.0), payout * FOOT_M, rate * FOOT_M, 1000.0 * FOOT_M)
        assert kernel == pytest.approx(lbf_to_n(expected), rel=1e-9)
    assert te.TaperedRateLimit().coefficients(1000.0)[1] == 0.0  # no spring by default


def test_a_profile_brake_interpolates_its_knots():
    from tether_env.laws import PROFILE_KNOTS, ProfileBrake

    knots = np.linspace(0.0, 1000.0, PROFILE_KNOTS)
    force = tuple(float(k) for k in range(PROFILE_KNOTS))  # 0, 1, ... lbf at the knots
    rates = tuple(200.0 - 20.0 * k for k in range(PROFILE_KNOTS))
    law = ProfileBrake(force_knots_lbf=force, rate_knots_fps=rates)
    middle = 0.5 * (knots[2] + knots[3])
    assert law.force_lbf(middle, 0.0) == pytest.approx(1.0 + 2.5, rel=1e-12)  # the + 1 and the line between
    v = np.sqrt(0.5 * (rates[2] ** 2 + rates[3] ** 2))  # the square of the limit is linear between knots
    assert law.force_lbf(middle, v + 2.0) == pytest.approx(1.0 + 2.5 + 1697.26 * 4.0, rel=1e-9)
    assert law.force_lbf(1000.0, 0.0) == pytest.approx(1.0 + force[-1])
    assert ProfileBrake(force_knots_lbf=force).force_lbf(middle, 1e4) == pytest.approx(3.5)  # no rate limit
    for bad in ({"force_knots_lbf": (1.0,) * (PROFILE_KNOTS - 1)}, {"rate_knots_fps": (-1.0,) * PROFILE_KNOTS},
                {"force_knots_lbf": (float("nan"),) * PROFILE_KNOTS}):
        with pytest.raises(ValueError, match="ProfileBrake"):
            ProfileBrake(**bad)


def test_a_profile_flies_as_the_laws_it_can_express():
    from tether_env.laws import PROFILE_KNOTS, ProfileBrake

    scenario = te.Scenario(n_beads=10)
    taper = te.TaperedRateLimit(r1=60.0, r2=1e4)  # no cap: the taper's square is linear in s
    pairs = [
        (taper, ProfileBrake.from_taper(taper)),
        (te.ConstantBrake(12.5), ProfileBrake(force_knots_lbf=(11.5,) * PROFILE_KNOTS)),
    ]
    for law, profile in pairs:
        a, b = te.simulate(law, scenario).metrics, te.simulate(profile, scenario).metrics
        for key in ("max_tension_lbf", "max_follower_accel_g", "t_steady_s", "objective_J"):
            assert b[key] == pytest.approx(a[key], rel=1e-6, abs=1e-9), (type(law).__name__, key)
