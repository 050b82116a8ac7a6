"""The Gymnasium environment (``tether_env.env``) against its module docstring, the spec.

Tests about the env machinery fly a coarse line (``n_beads=10`` or 20); the tests that
compare the env with :func:`tether_env.simulate` on the paper's numbers fly the real
100-bead scenario.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import pickle
import re
import warnings
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import tether_env
import tether_env.env as env_module
from tether_env import ObjectiveParams, Scenario, ScenarioRanges, load_design, simulate
from tether_env.env import PRIVILEGED_SCALES, TetherReelEnv
from tether_env.interfaces import BrakeForce, LawScale, RateSetpoint
from tether_env.laws import B_COMMAND, B_RATE_CAP, B_RATE_DECEL
from tether_env.metrics import DIVERGED_J, METRIC_KEYS
from tether_env.registration import ENV_IDS
from tether_env.simulate import SimulationDivergedError
from tether_env.units import FOOT_M, lbf_to_n

REWARD_KEYS = ("reward_accel", "reward_steady", "reward_load", "reward_miss", "reward_diverged")
"""The reward terms of ``info``, in the order env.py sums them."""

LRM_R2_FPS = 42.62
"""The paper's LRM rate threshold R2 [ft/s]."""


# -- helpers ---------------------------------------------------------------------------------


def act(a: float) -> np.ndarray:
    return np.array([a], dtype=np.float32)


@dataclass
class Episode:
    """What a rollout saw."""

    env: Any
    obs: list[np.ndarray] = field(default_factory=list)
    """Reset observation first, then one per step."""
    rewards: list[float] = field(default_factory=list)
    terminated: list[bool] = field(default_factory=list)
    truncated: list[bool] = field(default_factory=list)
    infos: list[dict] = field(default_factory=list)
    """Reset info first, then one per step."""

    @property
    def final_info(self) -> dict:
        return self.infos[-1]

    @property
    def done(self) -> bool:
        return bool(self.terminated and (self.terminated[-1] or self.truncated[-1]))


def check_obs(env: Any, obs: np.ndarray) -> None:
    space = env.observation_space
    assert isinstance(obs, np.ndarray)
    assert obs.dtype == np.float32
    assert obs.shape == space.shape
    assert space.contains(obs), f"observation {obs} outside {space}"


def rollout(
    env: Any,
    policy: Any,
    *,
    seed: int | None = None,
    options: dict | None = None,
    max_steps: int | None = None,
    reset: bool = True,
    episode: Episode | None = None,
) -> Episode:
    """Run ``policy(step_index) -> action`` until the episode ends (or ``max_steps``).

    Every observation (reset and step) is checked against the observation space.
    """
    ep = episode if episode is not None else Episode(env)
    if reset:
        obs, info = env.reset(seed=seed, options=options)
        check_obs(env, obs)
        ep.obs.append(obs)
        ep.infos.append(info)
    i = 0
    while max_steps is None or i < max_steps:
        obs, reward, terminated, truncated, info = env.step(policy(i))
        check_obs(env, obs)
        assert isinstance(reward, float)
        ep.obs.append(obs)
        ep.rewards.append(reward)
        ep.terminated.append(bool(terminated))
        ep.truncated.append(bool(truncated))
        ep.infos.append(info)
        i += 1
        if terminated or truncated:
            break
    return ep


def constant(a: float):
    action = act(a)
    return lambda _i: action


def flat_numbers(info: dict, prefix: str = "") -> dict[str, float]:
    """The numeric values of an info dict, nested dicts flattened."""
    out: dict[str, float] = {}
    for k, v in info.items():
        if isinstance(v, dict):
            out.update(flat_numbers(v, prefix + k + "."))
        elif isinstance(v, (bool, int, float, np.floating, np.integer, np.bool_)):
            out[prefix + k] = float(v)
    return out


def assert_episodes_equal(a: Episode, b: Episode) -> None:
    assert len(a.obs) == len(b.obs)
    for x, y in zip(a.obs, b.obs, strict=True):
        np.testing.assert_array_equal(x, y)
    assert a.rewards == b.rewards
    assert a.terminated == b.terminated
    assert a.truncated == b.truncated
    for x, y in zip(a.infos, b.infos, strict=True):
        fx, fy = flat_numbers(x), flat_numbers(y)
        assert fx.keys() == fy.keys()
        for k in fx:
            assert fx[k] == fy[k] or (math.isnan(fx[k]) and math.isnan(fy[k])), k


def assert_metrics_close(got: dict, want: dict, rel: float) -> None:
    assert set(got) == set(want)
    for k in want:
        assert got[k] == pytest.approx(want[k], rel=rel, abs=1e-12), k


def scenario_key(s: Scenario) -> tuple[float, float, float, float]:
    return (s.drop_speed_fps, s.mass_ratio, s.drag_ratio, s.tether_stiffness_lbf)


# -- 1. the checkers -------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env_passes_without_warnings(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id, n_beads=10)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_check_env_passes_without_warnings(env_id):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    env = gym.make(env_id, n_beads=10)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gym_make_passes_the_passive_env_checker_without_warnings(env_id):
    assert gym.spec(env_id).disable_env_checker is False  # the passive checker is on by default
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id)  # the default 100 beads: the checker looks at the first reset and step
        wrapper, found = env, False
        while isinstance(wrapper, gym.Wrapper):
            found |= isinstance(wrapper, gym.wrappers.PassiveEnvChecker)
            wrapper = wrapper.env
        assert found
        ep = rollout(env, lambda _i: env.action_space.sample(), seed=0, max_steps=3)
        assert len(ep.rewards) == 3
        env.close()


# -- 2. seeding, randomisation, reset options, pickling -------------------------------------------


def test_same_seed_gives_identical_rollouts_random_env():
    def run():
        env = gym.make("TetherReelRandom-v1", n_beads=10)
        env.action_space.seed(7)
        return rollout(env, lambda _i: env.action_space.sample(), seed=123)

    a, b = run(), run()
    assert a.done and b.done
    assert len(a.rewards) > 10
    assert_episodes_equal(a, b)
    assert "metrics" in a.final_info


def test_different_seeds_draw_different_scenarios_inside_the_documented_ranges():
    env = gym.make("TetherReelRandom-v1", n_beads=10)
    u = env.unwrapped
    base = u.base_scenario
    drawn = []
    for seed in range(50):
        env.reset(seed=seed)
        drawn.append(u.scenario)
    for _ in range(10):  # unseeded resets carry on the seeded generator
        env.reset()
        drawn.append(u.scenario)
    keys = [scenario_key(s) for s in drawn]
    assert len(set(keys)) == len(keys), "two resets drew the same scenario"
    for s in drawn:
        assert u.ranges.contains(s)
        assert 400.0 <= s.drop_speed_fps <= 900.0
        assert 0.005 <= s.mass_ratio <= 0.05
        assert 1.25 <= s.drag_ratio <= 5.0
        assert 0.5 * 62_500.0 <= s.tether_stiffness_lbf <= 2.0 * 62_500.0
        assert s.n_beads == 10
        # only the four conditions change
        assert (
            s.replace(
                drop_speed_fps=base.drop_speed_fps,
                mass_ratio=base.mass_ratio,
                drag_ratio=base.drag_ratio,
                tether_stiffness_lbf=base.tether_stiffness_lbf,
            )
            == base
        )
    # the draws spread over the ranges (fixed seeds: deterministic)
    speeds = [k[0] for k in keys]
    assert max(speeds) - min(speeds) > 250.0
    # a seed replays its scenario
    env.reset(seed=3)
    assert scenario_key(u.scenario) == keys[3]


def test_fixed_env_flies_the_papers_scenario_whatever_the_seed():
    env = gym.make("TetherReel-v1", n_beads=10)
    for seed in (0, 1, 2):
        env.reset(seed=seed)
        assert env.unwrapped.scenario == Scenario(n_beads=10)


def test_custom_ranges_are_honoured():
    ranges = ScenarioRanges(
        drop_speed_fps=(600.0, 700.0), mass_ratio=(0.02, 0.02), drag_ratio=(3.0, 4.0), stiffness_factor=(1.0, 1.5)
    )
    base = Scenario(tether_stiffness_lbf=100_000.0)
    env = gym.make("TetherReelRandom-v1", n_beads=10, ranges=ranges, scenario=base)
    u = env.unwrapped
    assert u.ranges is ranges
    for seed in range(20):
        env.reset(seed=seed)
        s = u.scenario
        assert ranges.contains(s, base)
        assert 600.0 <= s.drop_speed_fps <= 700.0
        assert s.mass_ratio == 0.02
        assert 3.0 <= s.drag_ratio <= 4.0
        assert 100_000.0 <= s.tether_stiffness_lbf <= 150_000.0  # the factor applies to the base scenario's EA
    # the default ranges are the documented ones
    assert ScenarioRanges() == ScenarioRanges(
        drop_speed_fps=(400.0, 900.0), mass_ratio=(0.005, 0.05), drag_ratio=(1.25, 5.0), stiffness_factor=(0.5, 2.0)
    )
    assert gym.make("TetherReelRandom-v1", n_beads=10).unwrapped.ranges == ScenarioRanges()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_option_scenario_pins_the_scenario(env_id):
    pinned = Scenario(drop_speed_fps=777.0, mass_ratio=0.03, drag_ratio=4.5, tether_stiffness_lbf=40_000.0, n_beads=50)
    env = gym.make(env_id, n_beads=10)
    u = env.unwrapped
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed, options={"scenario": pinned})
        check_obs(env, obs)
        assert u.scenario == pinned.replace(n_beads=10)
        assert u.sim.scenario.n_beads == 10
    ep = rollout(env, constant(-1.0), max_steps=3, reset=False)
    assert ep.infos[-1]["time_s"] > 0.0
    # the next reset without the option goes back to the env's own scenarios
    env.reset(seed=0)
    assert u.scenario != pinned.replace(n_beads=10)
    if env_id == "TetherReel-v1":
        assert u.scenario == Scenario(n_beads=10)
    else:
        assert u.ranges.contains(u.scenario)


def test_pickle_round_trip_mid_episode_continues_identically():
    env = gym.make("TetherReelRandom-v1", n_beads=10)
    rng = np.random.default_rng(5)
    actions = [act(a) for a in rng.uniform(-1.0, 1.0, size=2000)]
    head = rollout(env, lambda i: actions[i], seed=11, max_steps=15)
    assert not head.done
    clone = pickle.loads(pickle.dumps(env))
    assert clone.unwrapped is not env.unwrapped
    assert clone.unwrapped.scenario == env.unwrapped.scenario
    original = rollout(env, lambda i: actions[15 + i], reset=False)
    copied = rollout(clone, lambda i: actions[15 + i], reset=False)
    assert original.done and len(original.rewards) > 5
    assert_episodes_equal(original, copied)
    # the unpickled env's generator continues the original's: the next draw is the same
    env.reset()
    clone.reset()
    assert env.unwrapped.scenario == clone.unwrapped.scenario


# -- 3. passive laws against simulate() -----------------------------------------------------------


@pytest.mark.parametrize(
    ("law", "n_beads"),
    [("lrm", 100), ("llm", 100), ("taper", 20), ("none", 20), ("llm:design_point", 20)],
)
def test_passive_law_with_no_command_is_simulate(law, n_beads):
    kwargs = {"passive_law": law} if n_beads == 100 else {"passive_law": law, "n_beads": n_beads}
    env = gym.make("TetherReel-v1", **kwargs)
    ep = rollout(env, constant(-1.0), seed=0)
    assert ep.terminated[-1]
    reference_law = load_design(*law.split(":")) if ":" in law else law
    want = simulate(reference_law, Scenario(n_beads=n_beads)).metrics
    assert_metrics_close(ep.final_info["metrics"], want, rel=1e-9)


def test_commanded_constant_brake_is_a_constant_brake_law():
    env = gym.make("TetherReel-v1", n_beads=20)
    ep = rollout(env, constant(0.0), seed=0)
    want = simulate(tether_env.ConstantBrake(500.0), Scenario(n_beads=20)).metrics
    assert_metrics_close(ep.final_info["metrics"], want, rel=1e-6)


# -- 4 and 9. rewards and episode end on the baselines --------------------------------------------

BASELINES = {
    "none": ({"passive_law": "none"}, -1.0),
    "llm": ({"passive_law": "llm"}, -1.0),
    "lrm": ({"passive_law": "lrm"}, -1.0),
    "taper": ({"passive_law": "taper"}, -1.0),
    "brake_500lbf": ({}, 0.0),
}


@functools.cache
def baseline_episode(name: str) -> Episode:
    kwargs, a = BASELINES[name]
    env = gym.make("TetherReel-v1", n_beads=20, **kwargs)
    return rollout(env, constant(a), seed=0)


@pytest.mark.parametrize("name", list(BASELINES))
def test_return_is_minus_J_plus_J0_and_reward_is_the_sum_of_its_terms(name):
    ep = baseline_episode(name)
    u = ep.env.unwrapped
    metrics = ep.final_info["metrics"]
    expected = -metrics["objective_J"] + u.initial_objective
    assert sum(ep.rewards) == pytest.approx(expected, rel=1e-6, abs=1e-12)
    for reward, info in zip(ep.rewards, ep.infos[1:], strict=True):
        assert reward == sum(info[k] for k in REWARD_KEYS)  # exactly, in env.py's order
        assert info["reward_diverged"] == 0.0
        assert info["diverged"] is False
        assert all(math.isfinite(v) for v in flat_numbers(info).values())
    # the running terms of the last step are the episode's final terms
    for term in ("J_accel", "J_steady", "J_load", "J_miss"):
        assert ep.final_info[term] == metrics[term]
    # each term's rewards add up to minus its change
    for term in ("accel", "steady", "load", "miss"):
        total = sum(info[f"reward_{term}"] for info in ep.infos[1:])
        assert total == pytest.approx(-(metrics[f"J_{term}"] - ep.infos[0][f"J_{term}"]), rel=1e-6, abs=1e-12)


@pytest.mark.parametrize("name", list(BASELINES))
def test_episode_ends_at_impact_with_the_metrics(name):
    ep = baseline_episode(name)
    u = ep.env.unwrapped
    assert ep.terminated[-1]
    assert not any(ep.terminated[:-1])
    assert not any(ep.truncated)
    assert u.sim.impacted
    final = ep.final_info
    assert set(final["metrics"]) == set(METRIC_KEYS)
    assert final["metrics"]["impact_time_s"] > 0.0
    assert final["time_s"] == pytest.approx(final["metrics"]["impact_time_s"], abs=0.01)
    assert all("metrics" not in info for info in ep.infos[:-1])  # present, never None, at the end only
    # the step in which the reel locks flies on to impact: the episode ends there
    assert final["metrics"]["deployed"] == 1.0
    assert final["locked"] is True
    assert not any(info["locked"] for info in ep.infos[:-1])
    n_steps = len(ep.rewards)
    assert n_steps - 1 < final["metrics"]["snatch_time_s"] / u.control_interval_s <= n_steps + 1e-6
    assert ep.obs[-1][4] == pytest.approx(0.0, abs=1e-3)  # altitude at impact
    with pytest.raises(RuntimeError):
        u.step(act(0.0))
    with pytest.raises(RuntimeError):
        ep.env.step(act(0.0))  # through the wrappers too


def test_initial_objective_is_the_documented_formula():
    def j0(q: ObjectiveParams, length_ft: float) -> float:
        c1, c2, c3, c4 = q.weights
        k = q.sharpness
        return (
            c1 * math.exp(-k)
            + c2 * math.exp(k * (length_ft / q.undeployed_rate_fps / q.steady_time_limit_s - 1.0))
            + c3 * math.exp(-k)
            + c4 * math.exp(-k)
        )

    env = gym.make("TetherReel-v1", n_beads=10)
    env.reset(seed=0)
    assert env.unwrapped.initial_objective == pytest.approx(j0(ObjectiveParams(), 1000.0), rel=1e-12)
    assert env.unwrapped.initial_objective == pytest.approx(
        3 * math.exp(-5.0) + math.exp(5.0 * (1000.0 / 50.0 / 30.0 - 1.0)), rel=1e-12
    )
    q = ObjectiveParams(
        weights=(2.0, 0.5, 3.0, 0.25), sharpness=3.0, undeployed_rate_fps=80.0, steady_time_limit_s=20.0
    )
    scenario = Scenario(tether=tether_env.TetherParams(length_ft=700.0))
    env = gym.make("TetherReel-v1", n_beads=10, objective=q, scenario=scenario)
    _, info = env.reset(seed=0)
    assert env.unwrapped.initial_objective == pytest.approx(j0(q, 700.0), rel=1e-12)
    assert sum(info[k] for k in ("J_accel", "J_steady", "J_load", "J_miss")) == pytest.approx(j0(q, 700.0), rel=1e-12)


def test_initial_objective_matches_the_number_in_the_docstring():
    # the docstring's "(0.2091 with the paper's constants)": 3 e^-5 + e^(-5/3)
    match = re.search(r"\(([0-9.]+) with the paper's constants\)", env_module.__doc__ or "")
    assert match is not None
    env = gym.make("TetherReel-v1", n_beads=10)
    env.reset(seed=0)
    assert env.unwrapped.initial_objective == pytest.approx(float(match.group(1)), rel=5e-3)


def test_a_diverging_simulation_terminates_with_the_divergence_charge(monkeypatch):
    # no scenario in the documented ranges diverges (see the random-policy tests): make one step diverge
    env = gym.make("TetherReel-v1", n_beads=10)
    ep = rollout(env, constant(0.0), seed=0, max_steps=5)
    u = env.unwrapped
    before = {k: ep.infos[-1][k] for k in ("J_accel", "J_steady", "J_load", "J_miss")}

    def diverge(*_args, **_kwargs):
        raise SimulationDivergedError("test")

    monkeypatch.setattr(u.sim, "advance", diverge)
    obs, reward, terminated, truncated, info = env.step(act(0.0))
    check_obs(env, obs)
    assert terminated is True and truncated is False
    assert info["diverged"] is True
    assert info["reward_diverged"] == -DIVERGED_J == -1e6
    assert all(info[k] == 0.0 for k in REWARD_KEYS[:4])  # the running terms keep their last values
    assert reward == sum(info[k] for k in REWARD_KEYS)
    assert {k: info[k] for k in before} == before
    total = sum(ep.rewards) + reward
    assert total == pytest.approx(u.initial_objective - sum(before.values()) - DIVERGED_J, rel=1e-12)
    with pytest.raises(RuntimeError):
        env.step(act(0.0))


# -- 5. actions and arguments ----------------------------------------------------------------------


@pytest.mark.parametrize(("outside", "inside"), [(5.0, 1.0), (-3.0, -1.0), (1.5, 1.0)])
def test_actions_outside_the_box_are_clipped(outside, inside):
    def run(a):
        env = gym.make("TetherReel-v1", n_beads=10)
        return rollout(env, constant(a), seed=0, max_steps=30)

    assert_episodes_equal(run(outside), run(inside))


def test_brake_coefficients_scale_actions_in_one_place():
    def force_lbf(u, a):
        return u.brake_coefficients(act(a))[B_COMMAND] / lbf_to_n(1.0)

    u = gym.make("TetherReel-v1", n_beads=10).unwrapped
    assert [force_lbf(u, a) for a in (-1.0, 1.0, 0.0, 5.0, -3.0)] == pytest.approx([0.0, 1000.0, 500.0, 1000.0, 0.0])
    u = gym.make("TetherReel-v1", n_beads=10, interface=BrakeForce(200.0)).unwrapped
    assert [force_lbf(u, a) for a in (1.0, 0.0)] == pytest.approx([200.0, 100.0])

    def rate_fps(u, a):
        return u.brake_coefficients(act(a))[B_RATE_CAP] / FOOT_M

    u = gym.make("TetherReelRate-v1", n_beads=10).unwrapped
    assert [rate_fps(u, a) for a in (-1.0, 1.0, 0.0)] == pytest.approx([0.0, 500.0, 250.0])
    u = gym.make("TetherReel-v1", n_beads=10, interface={"name": "rate_setpoint", "rate_max_fps": 300.0}).unwrapped
    assert [rate_fps(u, a) for a in (1.0, 0.0, -2.0)] == pytest.approx([300.0, 150.0, 0.0])


def test_each_interface_s_command_is_what_its_coefficients_carry():
    from tether_env.design import law_from_spec
    from tether_env.units import FOOT_M, lbf_to_n

    law = law_from_spec("taper:distribution")
    for a in (-1.0, -0.3, 0.0, 0.8, 1.0):
        action = act(a)
        assert BrakeForce(400.0).command(action) == pytest.approx(0.5 * (a + 1.0) * 400.0)
        assert BrakeForce(400.0).coefficients(action, law, 1000.0)[B_COMMAND] == pytest.approx(
            lbf_to_n(BrakeForce(400.0).command(action)))
        assert RateSetpoint(300.0).coefficients(action, law, 1000.0)[B_RATE_CAP] == pytest.approx(
            RateSetpoint(300.0).command(action) * FOOT_M)
        scaled = dataclasses.replace(law, r1=law.r1 * LawScale("r1", 4.0).command(action))
        assert LawScale("r1", 4.0).command(action) == pytest.approx(4.0**a)
        np.testing.assert_array_equal(LawScale("r1", 4.0).coefficients(action, law, 1000.0),
                                      scaled.coefficients(1000.0))


def test_interfaces_by_name_dict_and_object_are_the_same():
    for spec, obj in (("brake_force", BrakeForce()), ({"name": "rate_setpoint", "rate_max_fps": 200.0},
                                                       RateSetpoint(200.0)),
                      ({"name": "law_scale", "parameter": "r2", "factor": 2.0}, LawScale("r2", 2.0))):
        assert gym.make("TetherReel-v1", n_beads=10, interface=spec, passive_law="llm").unwrapped.interface == obj
    from tether_env.interfaces import interface_from_spec, interface_spec

    for obj in (BrakeForce(300.0), RateSetpoint(100.0, 50.0), LawScale("r1", 8.0)):
        assert interface_from_spec(interface_spec(obj)) == obj


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_nonfinite_action_raises_value_error(bad):
    env = gym.make("TetherReel-v1", n_beads=10)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.unwrapped.brake_coefficients(act(bad))
    with pytest.raises(ValueError, match="finite"):
        env.unwrapped.step(act(bad))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([bad], dtype=np.float64))


def test_unknown_constructor_argument_raises_value_error_naming_it():
    with pytest.raises(ValueError, match="bogus"):
        gym.make("TetherReel-v1", bogus=1)
    with pytest.raises(ValueError, match="unknown argument"):
        TetherReelEnv(bogus=1, other=2)


@pytest.mark.filterwarnings("ignore:.*render_mode='foo'.*:UserWarning")  # gym.make's own warning
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"control_interval_s": 0}, "control_interval_s"),
        ({"control_interval_s": -1}, "control_interval_s"),
        ({"control_interval_s": math.nan}, "control_interval_s"),
        ({"control_interval_s": 5.5}, "control_interval_s"),
        ({"n_beads": 1}, "n_beads"),
        ({"n_beads": 2.5}, "n_beads"),
        ({"n_beads": 2001}, "n_beads"),
        ({"interface": {"name": "brake_force", "force_max_lbf": 0}}, "force_max_lbf"),
        ({"interface": {"name": "rate_setpoint", "rate_max_fps": -1}}, "rate_max_fps"),
        ({"interface": {"name": "law_scale", "factor": 1.0}, "passive_law": "taper"}, "factor"),
        ({"interface": {"name": "law_scale", "parameter": "r9"}, "passive_law": "taper"}, "parameter"),
        ({"interface": {"name": "law_scale"}}, "parameter"),  # no brake has no r1 to scale
        ({"interface": {"name": "brake_force", "bogus": 1}}, "bogus"),
        ({"interface": "foo"}, "interface"),
        ({"interface": 3}, "interface"),
        ({"max_flight_time_s": 0}, "max_flight_time_s"),
        ({"passive_law": "foo"}, "passive_law"),
        ({"passive_law": "constant"}, "passive_law"),
        ({"observation": "foo"}, "observation"),
        ({"render_mode": "foo"}, "render_mode"),
        ({"ranges": "x"}, "ranges"),
        ({"scenario": "x"}, "scenario"),
        ({"objective": "x"}, "objective"),
        ({"randomize": "yes"}, "randomize"),
    ],
)
def test_invalid_constructor_value_raises_value_error_naming_it(kwargs, name):
    with pytest.raises(ValueError, match=re.escape(name)):
        gym.make("TetherReel-v1", **kwargs)
    with pytest.raises(ValueError, match=re.escape(name)):
        TetherReelEnv(**kwargs)


def test_invalid_scenario_ranges_raise_value_error_naming_the_field():
    with pytest.raises(ValueError, match="drop_speed_fps"):
        ScenarioRanges(drop_speed_fps=(900.0, 400.0))


def test_control_interval_below_the_physics_step_raises_value_error():
    env = gym.make("TetherReel-v1", n_beads=10, control_interval_s=1e-7)
    with pytest.raises(ValueError, match="control_interval_s"):
        env.reset(seed=0)


@pytest.mark.parametrize("interval", [0.1, 0.25])
def test_a_step_holds_the_command_for_the_control_interval(interval):
    env = gym.make("TetherReel-v1", n_beads=10, control_interval_s=interval)
    ep = rollout(env, constant(0.5), seed=0, max_steps=4)
    dt = env.unwrapped.sim.dt
    for i, info in enumerate(ep.infos[1:], start=1):
        assert abs(info["time_s"] - i * interval) <= 0.5 * dt * i + 1e-9
        assert info["brake_force_lbf"] <= 750.0 * (1 + 1e-9)


# -- 6. random policy ----------------------------------------------------------------------------


@pytest.mark.slow
def test_random_policy_200_episodes_at_10_beads_no_nan_no_divergence():
    """200 random-policy episodes of the randomised env on a coarse line (``n_beads=10``, to keep it cheap)."""
    env = gym.make("TetherReelRandom-v1", n_beads=10)
    env.action_space.seed(0)
    for seed in range(200):
        ep = rollout(env, lambda _i: env.action_space.sample(), seed=seed)
        assert ep.done and ep.terminated[-1], seed
        assert not any(ep.truncated)
        assert all(np.all(np.isfinite(o)) for o in ep.obs)
        assert all(math.isfinite(r) for r in ep.rewards)
        assert not any(info["diverged"] for info in ep.infos[1:]), (seed, env.unwrapped.scenario)
        assert set(ep.final_info["metrics"]) == set(METRIC_KEYS)


def test_random_policy_5_episodes_at_100_beads_no_nan_no_divergence():
    env = gym.make("TetherReelRandom-v1")
    env.action_space.seed(1)
    for seed in range(5):
        ep = rollout(env, lambda _i: env.action_space.sample(), seed=1000 + seed)
        assert ep.done and ep.terminated[-1]
        assert not any(ep.truncated)
        assert all(np.all(np.isfinite(o)) for o in ep.obs)
        assert all(math.isfinite(r) for r in ep.rewards)
        assert not any(info["diverged"] for info in ep.infos[1:])
        assert sum(ep.rewards) == pytest.approx(
            -ep.final_info["metrics"]["objective_J"] + env.unwrapped.initial_objective, rel=1e-6, abs=1e-12
        )


# -- 7. the rate mode --------------------------------------------------------------------------------

KEY_METRICS = (
    "objective_J",
    "max_tension_lbf",
    "max_follower_accel_g",
    "t_steady_s",
    "snatch_time_s",
    "impact_time_s",
    "impact_range_ft",
    "max_payout_rate_fps",
)


def test_rate_mode_at_the_taper_cap_reproduces_the_passive_taper():
    env = gym.make("TetherReel-v1", n_beads=20, passive_law="taper", interface="rate_setpoint")
    cap = tether_env.TaperedRateLimit().r2
    ep = rollout(env, constant(2.0 * cap / 500.0 - 1.0), seed=0)
    want = simulate("taper", Scenario(n_beads=20)).metrics
    for k in KEY_METRICS:
        assert ep.final_info["metrics"][k] == pytest.approx(want[k], rel=0.02), k
    assert ep.final_info["metrics"]["miss_distance_ft"] == pytest.approx(want["miss_distance_ft"], rel=0.02, abs=5.0)


@pytest.mark.parametrize("passive", ["none", "lrm"])
def test_rate_mode_at_r2_reproduces_the_passive_lrm(passive):
    """With no passive law the rate set-point's clutch is the LRM's (its gain R1) less the 1 lbf base force."""
    env = gym.make("TetherReel-v1", n_beads=20, passive_law=passive, interface="rate_setpoint")
    a = 2.0 * LRM_R2_FPS / 500.0 - 1.0
    assert env.unwrapped.brake_coefficients(act(a))[B_RATE_CAP] / FOOT_M == pytest.approx(LRM_R2_FPS, rel=1e-6)
    ep = rollout(env, constant(a), seed=0)
    want = simulate("lrm", Scenario(n_beads=20)).metrics
    for k in KEY_METRICS:
        assert ep.final_info["metrics"][k] == pytest.approx(want[k], rel=0.03), k
    assert ep.final_info["metrics"]["miss_distance_ft"] == pytest.approx(want["miss_distance_ft"], rel=0.03, abs=5.0)


def test_rate_command_zero_holds_the_reel_nearly_shut():
    free = rollout(gym.make("TetherReel-v1", n_beads=10), constant(-1.0), seed=0, max_steps=10)
    shut = rollout(gym.make("TetherReelRate-v1", n_beads=10), constant(-1.0), seed=0, max_steps=10)
    assert free.infos[-1]["payout_ft"] > 40.0  # a free reel pays out ~55 ft in the first second
    assert shut.infos[-1]["payout_ft"] < 1.0  # the shut clutch creeps at a fraction of a ft/s
    assert all(info["payout_rate_fps"] < 1.0 for info in shut.infos[1:])
    assert shut.infos[-1]["payout_ft"] < 0.02 * free.infos[-1]["payout_ft"]


def test_undeployed_J_steady_grows_with_the_line_left_on_the_reel():
    q = ObjectiveParams()
    finals = []
    for rate in (0.0, 5.0, 10.0):
        env = gym.make("TetherReelRate-v1", n_beads=10)
        ep = rollout(env, constant(2.0 * rate / 500.0 - 1.0), seed=0)
        m, info = ep.final_info["metrics"], ep.final_info
        assert m["deployed"] == 0.0
        assert not ep.env.unwrapped.sim.locked
        remaining = 1000.0 - info["payout_ft"]
        assert m["t_steady_s"] == pytest.approx(m["impact_time_s"] + remaining / q.undeployed_rate_fps, abs=0.02)
        assert m["J_steady"] == pytest.approx(
            math.exp(q.sharpness * (m["t_steady_s"] / q.steady_time_limit_s - 1.0)), rel=1e-9
        )
        # the running J_steady follows the same definition during the flight
        for mid in ep.infos[1:-1:50]:
            t_ss = mid["time_s"] + (1000.0 - mid["payout_ft"]) / q.undeployed_rate_fps
            assert mid["J_steady"] == pytest.approx(
                math.exp(q.sharpness * (t_ss / q.steady_time_limit_s - 1.0)), rel=1e-9
            )
        # a line that never comes fully out flies at the control interval until impact
        assert len(ep.rewards) == math.ceil(m["impact_time_s"] / 0.1 - 1e-6)
        assert not any(info["locked"] for info in ep.infos)
        finals.append((remaining, m["J_steady"]))
    remaining = [f[0] for f in finals]
    j_steady = [f[1] for f in finals]
    assert remaining == sorted(remaining, reverse=True)
    assert j_steady == sorted(j_steady, reverse=True)
    assert len(set(j_steady)) == 3


# -- 8. observations ---------------------------------------------------------------------------------


def test_privileged_observation_adds_the_scaled_scenario():
    sensor = gym.make("TetherReelRandom-v1", n_beads=10)
    privileged = gym.make("TetherReelRandom-v1", n_beads=10, observation="privileged")
    assert sensor.observation_space.shape == (6,)
    assert privileged.observation_space.shape == (10,)
    assert sensor.observation_space.dtype == np.float32
    assert privileged.observation_space.dtype == np.float32
    a = rollout(sensor, constant(0.2), seed=4, max_steps=5)
    b = rollout(privileged, constant(0.2), seed=4, max_steps=5)
    s = privileged.unwrapped.scenario
    expected = np.array(
        [
            s.drop_speed_fps / PRIVILEGED_SCALES["drop_speed"],
            s.mass_ratio / PRIVILEGED_SCALES["mass_ratio"],
            s.drag_ratio / PRIVILEGED_SCALES["drag_ratio"],
            s.tether_stiffness_lbf / PRIVILEGED_SCALES["tether_stiffness"],
        ]
    )
    # the documented scales
    np.testing.assert_allclose(
        expected,
        [s.drop_speed_fps / 1000.0, s.mass_ratio / 0.05, s.drag_ratio / 5.0, s.tether_stiffness_lbf / 62_500.0],
        rtol=1e-15,
    )
    for x, y in zip(a.obs, b.obs, strict=True):
        assert y.dtype == np.float32
        np.testing.assert_array_equal(y[:6], x)
        np.testing.assert_allclose(y[6:], expected, rtol=1e-6)


def test_sensor_observation_at_release():
    env = gym.make("TetherReel-v1", n_beads=10)
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(obs, [0.0, 0.0, 0.0, 0.5, 1.0, 0.0], atol=1e-7)


# -- 10. vector envs ---------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_gym_vector_env_resets_and_steps(mode):
    envs = gym.make_vec("TetherReel-v1", num_envs=2, vectorization_mode=mode, n_beads=10)
    try:
        obs, _ = envs.reset(seed=0)
        assert obs.shape == (2, 6)
        assert obs.dtype == np.float32
        for _ in range(3):
            obs, reward, terminated, truncated, _ = envs.step(envs.action_space.sample())
            assert obs.shape == (2, 6)
            assert reward.shape == (2,)
            assert all(envs.single_observation_space.contains(o) for o in obs)
            assert np.all(np.isfinite(reward))
            assert not np.any(terminated) and not np.any(truncated)
    finally:
        envs.close()


@pytest.mark.parametrize(
    ("env_id", "start_method"),
    [
        # SB3's default start method (forkserver) starts fresh workers that have not imported
        # tether_env, so the bare id is unknown there unless the parent's __main__ imports
        # tether_env: the "module:id" form imports the package in the worker.
        ("tether_env:TetherReel-v1", None),
        # forked workers inherit the parent's registry: the bare id works
        ("TetherReel-v1", "fork"),
    ],
)
def test_sb3_subproc_vec_env_resets_and_steps(env_id, start_method):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    envs = make_vec_env(
        env_id,
        n_envs=2,
        vec_env_cls=SubprocVecEnv,
        env_kwargs={"n_beads": 10},
        vec_env_kwargs={"start_method": start_method},
        seed=0,
    )
    try:
        obs = envs.reset()
        assert obs.shape == (2, 6)
        for _ in range(3):
            obs, reward, done, _ = envs.step(np.zeros((2, 1), dtype=np.float32))
            assert obs.shape == (2, 6)
            assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))
            assert not np.any(done)
    finally:
        envs.close()


# -- 11. registration ------------------------------------------------------------------------------


def test_registration():
    from tether_env.registration import ENV_KWARGS

    assert ENV_IDS == ("TetherReel-v1", "TetherReelRandom-v1", "TetherReelRate-v1", "TetherReelRateRandom-v1",
                       "TetherReelResidual-v1", "TetherReelResidualRandom-v1")
    env = gym.make("tether_env:TetherReel-v1", n_beads=10)
    assert isinstance(env.unwrapped, TetherReelEnv)
    assert env.unwrapped.randomize is False
    assert env.unwrapped.interface == BrakeForce()
    assert gym.make("TetherReelRandom-v1", n_beads=10).unwrapped.randomize is True
    assert gym.make("TetherReelRateRandom-v1", n_beads=10).unwrapped.interface == RateSetpoint()
    residual = gym.make("TetherReelResidualRandom-v1", n_beads=10).unwrapped
    assert residual.interface == LawScale("r1", 4.0)
    assert residual.passive_law == load_design("taper", "distribution")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tether_env.register_envs()
        tether_env.register_envs()
    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.max_episode_steps is None  # the env truncates by flight time
        assert spec.entry_point == "tether_env.vector:batchable_env"  # batchable by any tool that makes it
        assert isinstance(gym.make(env_id, n_beads=10).unwrapped, tether_env.env.TetherReelEnv)
        assert spec.kwargs == ENV_KWARGS[env_id]
        assert gym.envs.registration.EnvSpec.from_json(spec.to_json()) == spec  # every spec serialises


def test_truncation_by_flight_time_not_by_step_count():
    env = gym.make("TetherReel-v1", n_beads=10, max_flight_time_s=0.35)
    ep = rollout(env, constant(-1.0), seed=0)
    assert ep.truncated == [False, False, False, True]  # 0.1, 0.2, 0.3, then the last 0.05 s
    assert ep.terminated == [False] * 4
    assert ep.final_info["time_s"] == pytest.approx(0.35, abs=1e-9)
    assert ep.final_info["metrics"] is None  # said, not missing
    # the reel locks before the limit: the flight to impact stops at the limit too
    ep = rollout(gym.make("TetherReel-v1", n_beads=10, max_flight_time_s=20.0), constant(-1.0), seed=0)
    assert ep.truncated[-1] and not ep.terminated[-1]
    assert ep.final_info["locked"] and ep.final_info["time_s"] == pytest.approx(20.0, abs=1e-6)
    # a TimeLimit wrapper still truncates by steps if a user asks for one
    ep = rollout(gym.make("TetherReel-v1", n_beads=10, max_episode_steps=3), constant(-1.0), seed=0)
    assert ep.truncated == [False, False, True]


def test_brake_force_episodes_at_a_2_ms_control_interval_fly_to_impact_with_metrics():
    env = gym.make("TetherReelRandom-v1", n_beads=25, control_interval_s=0.002)
    for seed in (0, 1):
        ep = rollout(env, constant(-0.9), seed=seed)
        m = ep.final_info["metrics"]
        assert ep.terminated[-1] and not any(ep.truncated)
        assert set(m) == set(METRIC_KEYS) and all(math.isfinite(v) for v in m.values())
        assert m["deployed"] == 1.0 and ep.final_info["time_s"] > 30.0
        assert len(ep.rewards) > 2000  # the old 2000-step limit would have cut it at 4 s
        assert sum(ep.rewards) == pytest.approx(env.unwrapped.initial_objective - m["objective_J"], rel=1e-6, abs=1e-9)


def test_step_before_reset_raises_runtime_error():
    with pytest.raises(RuntimeError, match="reset"):
        TetherReelEnv(n_beads=10).step(act(0.0))


def test_law_scale_at_action_zero_flies_the_passive_taper_and_scales_its_deceleration():
    law = tether_env.load_design("taper", "distribution")
    env = gym.make("TetherReelResidual-v1", n_beads=20)
    base = env.unwrapped
    assert base.neutral_action.tolist() == [0.0]

    def decel(a):
        return base.brake_coefficients(np.array([a]))[B_RATE_DECEL] / FOOT_M

    assert [decel(0.0), decel(1.0), decel(-7.0)] == pytest.approx([law.r1, 4.0 * law.r1, law.r1 / 4.0])  # clipped
    direct = tether_env.simulate(law, Scenario(n_beads=20)).metrics
    assert_metrics_close(_fly_constant(env, [0.0], Scenario(n_beads=20)), direct, rel=1e-9)
    stronger = tether_env.simulate(dataclasses.replace(law, r1=2.0 * law.r1), Scenario(n_beads=20)).metrics
    half = math.log(2.0) / math.log(4.0)
    assert _fly_constant(env, [half], Scenario(n_beads=20))["objective_J"] == pytest.approx(
        stronger["objective_J"], rel=1e-9)


@pytest.mark.parametrize(("law", "parameter"), [("llm", "r1"), ("llm", "r2"), ("lrm", "r1"), ("taper", "r2")])
def test_law_scale_scales_any_number_field_of_the_passive_law(law, parameter):
    env = gym.make("TetherReel-v1", n_beads=10, passive_law=law, interface=LawScale(parameter, 2.0))
    passive = env.unwrapped.passive_law
    want = dataclasses.replace(passive, **{parameter: 2.0 * getattr(passive, parameter)}).coefficients(1000.0)
    np.testing.assert_array_equal(env.unwrapped.brake_coefficients(act(1.0)), want)
    np.testing.assert_array_equal(env.unwrapped.brake_coefficients(act(0.0)), passive.coefficients(1000.0))


def test_the_argument_list_is_the_constructor_signature():
    import inspect

    from tether_env.env import ARGUMENTS

    names = [p for p in inspect.signature(TetherReelEnv.__init__).parameters if p not in ("self", "unknown")]
    assert tuple(names) == ARGUMENTS


def test_design_point_fraction_mixes_the_base_scenario_into_random_resets():
    mixed = gym.make("TetherReelRandom-v1", n_beads=10, design_point_fraction=0.5)
    pinned = sum(mixed.reset(seed=i)[0] is not None and mixed.unwrapped.scenario == Scenario(n_beads=10)
                 for i in range(60))
    assert 15 < pinned < 45
    plain, zero = gym.make("TetherReelRandom-v1", n_beads=10), gym.make("TetherReelRandom-v1", n_beads=10,
                                                                        design_point_fraction=0.0)
    for i in range(5):  # no draw is spent at 0: the same scenarios as without the argument
        plain.reset(seed=i)
        zero.reset(seed=i)
        assert plain.unwrapped.scenario == zero.unwrapped.scenario
    with pytest.raises(ValueError, match="design_point_fraction"):
        gym.make("TetherReelRandom-v1", n_beads=10, design_point_fraction=1.5)


def _fly_constant(env: gym.Env, action: list[float], scenario: Scenario) -> dict:
    env.reset(options={"scenario": scenario})
    while True:
        _, _, terminated, truncated, info = env.step(np.array(action, dtype=np.float32))
        if terminated or truncated:
            return info["metrics"]


