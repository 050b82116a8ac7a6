"""The slew-rate limit on a trained policy's action (agents.slew) and its specification."""

from __future__ import annotations

import numpy as np
import pytest

from agents.evaluate import evaluate, make_policy, run_episode
from agents.scenarios import scenario_set
from agents.slew import WRAPPER_NAME, SlewLimitedPolicy, parse_slew, training_slew_limit

MODEL = "models/residual.zip"


class Alternating:
    """A policy that commands +1 and -1 in turn, whatever it observes."""

    def __init__(self) -> None:
        self.sign = 1.0

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        self.sign = -self.sign
        return np.array([self.sign], dtype=np.float32), None


def test_parse_slew_reads_the_limit_and_the_model_and_leaves_other_specs():
    assert parse_slew("slew:0.1:runs/a.zip") == (0.1, "runs/a.zip")
    assert parse_slew("runs/a.zip") is None
    assert parse_slew("taper:scheduled") is None


@pytest.mark.parametrize("spec", ["slew:0:m.zip", "slew:2.5:m.zip", "slew:x:m.zip", "slew:nan:m.zip"])
def test_a_limit_out_of_range_is_a_value_error_naming_it(spec):
    with pytest.raises(ValueError, match=r"max_change.*\(0, 2\]"):
        parse_slew(spec)


def test_a_slew_spec_without_a_model_or_on_a_law_is_refused():
    with pytest.raises(ValueError, match="slew:D:MODEL"):
        parse_slew("slew:0.1")
    with pytest.raises(ValueError, match="trained model"):
        make_policy("slew:0.1:taper:distribution")


def test_each_action_moves_at_most_the_limit_from_the_last_and_an_episode_starts_again():
    policy = SlewLimitedPolicy(Alternating(), 0.25, np.zeros(1, dtype=np.float32))
    state, applied = None, []
    for step in range(8):
        start = np.array([step in (0, 4)])
        action, state = policy.predict(np.zeros(6), state=state, episode_start=start)
        applied.append(float(action[0]))
    assert applied[0] == pytest.approx(-0.25) and applied[4] == pytest.approx(-0.25)  # from the start action
    assert np.all(np.abs(np.diff(applied[:4])) <= 0.25 + 1e-7)
    assert np.all(np.abs(np.diff(applied[4:])) <= 0.25 + 1e-7)
    assert applied[:4] == pytest.approx([-0.25, 0.0, -0.25, 0.0])


def test_a_limit_wider_than_the_action_range_flies_the_model_as_it_is():
    scenario = scenario_set("validation", first=1, n_beads=25)
    plain = evaluate(MODEL, scenario, env_kwargs={"n_beads": 25})["episodes"][0]
    wide = evaluate(f"slew:2:{MODEL}", scenario, env_kwargs={"n_beads": 25})["episodes"][0]
    assert wide["metrics"] == plain["metrics"]


def test_a_tight_limit_changes_what_the_model_commands():
    import gymnasium as gym

    spec = make_policy(f"slew:0.01:{MODEL}")
    env = gym.make(spec.env_id, **{**spec.env_kwargs, "n_beads": 25})
    scenario = scenario_set("validation", first=1, n_beads=25)[0]
    tight = run_episode(env, spec.policy.starting_at(env.unwrapped.neutral_action), scenario=scenario)
    plain = run_episode(env, make_policy(MODEL).policy, scenario=scenario)
    assert tight["metrics"]["objective_J"] != plain["metrics"]["objective_J"]


def test_the_training_limit_is_read_from_the_zoo_s_vec_env_wrapper_alone_or_in_a_list():
    entry = {WRAPPER_NAME: {"max_change": 0.02}}
    assert training_slew_limit({"vec_env_wrapper": entry}) == 0.02
    assert training_slew_limit({"vec_env_wrapper": ["some.Other", entry]}) == 0.02
    assert training_slew_limit({"env_wrapper": "tether_env.wrappers.LogObjectiveReward"}) is None
    assert training_slew_limit({"vec_env_wrapper": None}) is None
    with pytest.raises(ValueError, match="needs its max_change"):
        training_slew_limit({"vec_env_wrapper": WRAPPER_NAME})
    with pytest.raises(ValueError, match=r"max_change.*\(0, 2\]"):
        training_slew_limit({"vec_env_wrapper": {WRAPPER_NAME: {"max_change": 3.0}}})


def _fly_vec(venv, episodes):
    """Fly ``episodes`` episodes of sub-env 0 with actions alternating +1 and -1; their metrics and applied actions."""
    from agents.slew_env import SlewLimitVecEnv

    limited = SlewLimitVecEnv(venv, 0.25)
    limited.reset()
    metrics, sign = [], 1.0
    while len(metrics) < episodes:
        sign = -sign
        _, _, dones, infos = limited.step(np.full((venv.num_envs, 1), sign, dtype=np.float32))
        if dones[0]:
            metrics.append(infos[0]["metrics"])
    return metrics


@pytest.mark.parametrize("batched", [False, True])
def test_the_limit_in_the_training_loop_flies_as_the_limit_on_the_policy(batched):
    """Two episodes through the vector env wrapper (SB3's own and the batch) give the metrics of the policy limit."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    from tether_env.sb3 import TetherReelVecEnv
    from tether_env.vector import batchable_env
    from tether_env.wrappers import PinnedScenarios

    scenarios = scenario_set("validation", first=2, n_beads=10)
    env_id = "TetherReelResidualRandom-v1"

    def make():
        base = batchable_env(**gym.spec(env_id).kwargs, n_beads=10) if batched else gym.make(env_id, n_beads=10)
        return PinnedScenarios(base, scenarios)

    venv = TetherReelVecEnv([make, make]) if batched else DummyVecEnv([make])
    flown = _fly_vec(venv, episodes=2)
    env = gym.make(env_id, n_beads=10)
    policy = SlewLimitedPolicy(Alternating(), 0.25).starting_at(env.unwrapped.neutral_action)
    for scenario, metrics in zip(scenarios, flown, strict=True):
        assert run_episode(env, policy, scenario=scenario)["metrics"] == metrics
    unlimited = run_episode(env, Alternating(), scenario=scenarios[0])["metrics"]
    assert unlimited["objective_J"] != flown[0]["objective_J"]  # the limit bites
