"""The shipped models: each loads with its statistics and configuration and flies as it was evaluated in training."""

import json
from pathlib import Path

import numpy as np
import pytest

import tether_env  # noqa: F401  (registers the envs)
from agents.evaluate import episode_J, evaluate
from agents.train import EVAL_SEED
from tether_env.params import Scenario, ScenarioRanges

pytest.importorskip("stable_baselines3")

MODELS = Path(__file__).resolve().parent.parent / "models"


@pytest.mark.parametrize("name", ["ppo", "ppo_base", "ppo_sensor"])
def test_a_shipped_model_repeats_its_best_training_evaluation(name):
    """Loading the zip with its statistics gives the J its run recorded for the kept model, scenario by scenario."""
    config = json.loads((MODELS / f"{name}.config.json").read_text())
    record = json.loads((MODELS / f"{name}.evaluations.json").read_text())["evaluations"]
    best = min(record, key=lambda e: e["objective_J_mean"])
    base = Scenario().replace(n_beads=config["env_kwargs"]["n_beads"])
    n = 5  # the first scenarios of the evaluation set (seeds EVAL_SEED + i), enough to catch a wrong statistic
    scenarios = [ScenarioRanges().sample(np.random.default_rng(EVAL_SEED + i), base) for i in range(n)]
    out = evaluate(str(MODELS / f"{name}.zip"), config["env"], scenarios=scenarios, seed=EVAL_SEED)
    assert out["env_kwargs"]["n_beads"] == config["env_kwargs"]["n_beads"]
    flown = [episode_J(e) for e in out["episodes"]]
    np.testing.assert_allclose(flown, best["objective_J"][:n], rtol=1e-6)


def test_the_shipped_ppo_is_no_worse_than_the_llm_designed_at_the_design_point():
    """The acceptance line at the paper's design point (100 beads), both flown through the env."""
    ppo = evaluate(str(MODELS / "ppo.zip"), "TetherReel-v0", episodes=1)
    llm = evaluate("llm:design_point", "TetherReel-v0", episodes=1, env_kwargs={"n_beads": 100}, passive=True)
    assert ppo["env_kwargs"]["n_beads"] == 100
    # the agent flies the LLM's spring with a taper that never binds there: equal J, up to rounding
    assert ppo["summary"]["objective_J"]["mean"] <= llm["summary"]["objective_J"]["mean"] * (1 + 1e-9)
