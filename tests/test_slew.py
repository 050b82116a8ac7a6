"""The slew-rate limit on a trained policy's action (agents.slew) and its specification."""

from __future__ import annotations

import numpy as np
import pytest

from agents.evaluate import evaluate, make_policy, run_episode
from agents.scenarios import scenario_set
from agents.slew import SlewLimitedPolicy, parse_slew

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
