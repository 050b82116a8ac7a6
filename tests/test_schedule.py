"""The scheduled passive law: its parameters per scenario, its checks and the env's use of it."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import tether_env
from tether_env import Scenario, ScenarioRanges, ScheduledLaw, load_design, load_schedule, simulate
from tether_env.design import passive_law_from_spec
from tether_env.schedule import CLIP, FEATURES, condition_features, law_for, schedule_factor

TAPER = load_design("taper", "distribution")


def centre_scenario() -> Scenario:
    """The scenario at the geometric centre of every training range: every log feature is zero."""
    ranges = ScenarioRanges()
    mid = {name: math.sqrt(lo * hi) for name, (lo, hi) in (
        ("mass_ratio", ranges.mass_ratio), ("drop_speed_fps", ranges.drop_speed_fps),
        ("drag_ratio", ranges.drag_ratio))}
    stiffness = Scenario().tether_stiffness_lbf * math.sqrt(ranges.stiffness_factor[0] * ranges.stiffness_factor[1])
    return Scenario(tether_stiffness_lbf=stiffness, **mid)


def test_features_are_one_and_the_log_conditions_over_their_centres():
    centre = centre_scenario()
    np.testing.assert_allclose(condition_features(centre), [1.0, 0.0, 0.0, 0.0, 0.0], atol=1e-12)
    heavier = dataclasses.replace(centre, mass_ratio=centre.mass_ratio * math.e)
    np.testing.assert_allclose(condition_features(heavier), [1.0, 1.0, 0.0, 0.0, 0.0], atol=1e-12)
    assert len(FEATURES) == 5


def test_zero_weights_are_the_base_law_and_each_weight_scales_its_condition():
    scenario = Scenario(mass_ratio=0.02, drop_speed_fps=700.0)
    assert ScheduledLaw(TAPER, {"r1": (0.0,) * 5}).law_for(scenario) == TAPER
    law = ScheduledLaw(TAPER, {"r1": (0.1, -0.5, 0.0, 0.0, 0.0)}).law_for(scenario)
    f = condition_features(scenario)
    assert law.r1 == pytest.approx(TAPER.r1 * math.exp(0.1 - 0.5 * f[1]), rel=1e-12)
    assert law.r2 == TAPER.r2  # an unscheduled parameter keeps the base law's value
    clipped = ScheduledLaw(TAPER, {"r1": (100.0, 0.0, 0.0, 0.0, 0.0)}).law_for(scenario)
    assert clipped.r1 == pytest.approx(TAPER.r1 * math.exp(CLIP), rel=1e-12)
    assert law_for(TAPER, scenario) is TAPER


def test_the_schedule_adds_its_terms_in_order_so_every_cpu_gets_the_same_bits():
    """``w . f`` is summed left to right, as no BLAS kernel promises: the factor is that sum's exp to the bit."""
    weights = load_schedule().weights["r1"]
    for scenario in (Scenario(), Scenario(mass_ratio=0.0072, drop_speed_fps=412.4, drag_ratio=4.7)):
        exponent = 0.0
        for f, w in zip(condition_features(scenario).tolist(), weights, strict=True):
            exponent += f * w
        assert schedule_factor(scenario, weights) == math.exp(exponent)
        assert schedule_factor(scenario, np.asarray(weights)) == math.exp(exponent)
    assert schedule_factor(Scenario(), (-100.0, 0.0, 0.0, 0.0, 0.0)) == math.exp(-CLIP)


@pytest.mark.parametrize(("weights", "message"), [
    ({"gain": (0.0,) * 5}, "'gain' is not a parameter"),
    ({"r1": (0.0,) * 4}, "must be 5 finite numbers"),
    ({"r1": (0.0, math.nan, 0.0, 0.0, 0.0)}, "must be 5 finite numbers"),
])
def test_bad_weights_raise_value_errors_naming_them(weights, message):
    with pytest.raises(ValueError, match=message):
        ScheduledLaw(TAPER, weights)


def test_the_package_schedule_loads_from_its_spec_on_the_distribution_taper():
    schedule = passive_law_from_spec("taper:scheduled")
    assert isinstance(schedule, ScheduledLaw)
    assert schedule == load_schedule()
    assert schedule.base == TAPER and set(schedule.weights) == {"r1"}
    assert passive_law_from_spec("taper:distribution") == TAPER
    with pytest.raises(ValueError, match="passive_law"):
        gym.make("TetherReel-v1", passive_law="taper:nonesuch")


def test_the_env_flies_the_schedules_law_for_each_scenario_as_simulate_does():
    env = gym.make("TetherReelResidualRandom-v1", n_beads=12, passive_law="taper:scheduled")
    schedule = load_schedule()
    laws = []
    for seed in (3, 4):
        env.reset(seed=seed)
        scenario = env.unwrapped.scenario
        assert env.unwrapped.passive_law == schedule.law_for(scenario)
        laws.append(env.unwrapped.passive_law.r1)
        done = False
        while not done:  # the residual's neutral action flies the passive law exactly
            _, _, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
            done = terminated or truncated
        want = simulate(schedule.law_for(scenario), scenario).metrics
        assert info["metrics"]["objective_J"] == pytest.approx(want["objective_J"], rel=1e-9)
    assert laws[0] != laws[1]  # the law moved with the scenario
    assert isinstance(tether_env.make_law(schedule.law_for(Scenario())), tether_env.TaperedRateLimit)


def test_evaluate_flies_the_schedule_as_a_passive_law_and_refuses_to_hold_it():
    from agents.evaluate import evaluate

    cases = [Scenario(n_beads=10, mass_ratio=0.006), Scenario(n_beads=10, mass_ratio=0.04)]
    out = evaluate("taper:scheduled", cases, env_kwargs={"n_beads": 10})
    schedule = load_schedule()
    want = [simulate(schedule.law_for(s), s).metrics["objective_J"] for s in cases]
    assert [e["metrics"]["objective_J"] for e in out["episodes"]] == pytest.approx(want, rel=1e-9)
    assert out["mode"] == "passive law"
    with pytest.raises(ValueError, match="--held"):
        evaluate("taper:scheduled", cases, held=True)
