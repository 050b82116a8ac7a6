"""The shipped models: each loads with its statistics and configuration and flies as it was evaluated in training."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

import tether_env  # noqa: F401  (registers the envs)
from agents.evaluate import episode_J, evaluate

pytest.importorskip("stable_baselines3")

MODELS = Path(__file__).resolve().parent.parent / "models"
SHIPPED = sorted(p.stem for p in MODELS.glob("*.zip"))


def test_models_are_shipped_and_each_has_its_command_in_the_models_readme():
    assert SHIPPED, "no model in models/"
    readme = (MODELS / "README.md").read_text()
    for name in SHIPPED:
        config = json.loads((MODELS / f"{name}.config.json").read_text())
        assert config["git_revision"] and not config["git_revision"].endswith("-dirty"), name
        assert config["trained_agent"] is None and config["resumed_from"] is None, name  # made in one run
        row = next(line for line in readme.splitlines() if line.startswith(f"| `{name}.zip`"))
        assert f"`{config['command']}`" in row, name
        for suffix in (".vecnormalize.pkl", ".evaluations.json"):
            assert (MODELS / f"{name}{suffix}").is_file(), name + suffix


@pytest.mark.parametrize("name", SHIPPED)
def test_a_shipped_model_repeats_its_best_training_evaluation(name):
    """Loading the zip with its statistics gives the J its run recorded for the kept model, scenario by scenario."""
    config = json.loads((MODELS / f"{name}.config.json").read_text())
    record = json.loads((MODELS / f"{name}.evaluations.json").read_text())
    best = min(record["evaluations"], key=lambda e: e["objective_J_mean"])
    n = 5  # the first scenarios of the validation set, enough to catch a wrong statistic
    out = evaluate(str(MODELS / f"{name}.zip"), "validation", first=n)
    assert out["env_id"] == config["env"]
    evaluated = config.get("eval_env_kwargs") or config["env_kwargs"]  # the Zoo's --eval-env-kwargs replace them
    assert out["env_kwargs"]["n_beads"] == evaluated["n_beads"]
    assert [e["scenario"]["drop_speed_fps"] for e in out["episodes"]] == [
        s["drop_speed_fps"] for s in record["scenarios"][:n]]
    # torch's CPU kernels round differently on another processor, and the closed loop carries
    # that to about 1e-3 of J (7e-4 measured on an AMD EPYC); a wrong statistic or config
    # moves J by far more
    np.testing.assert_allclose([episode_J(e) for e in out["episodes"]], best["objective_J"][:n], rtol=5e-3)
    assert not re.search(r"action_bias|taper_spring", json.dumps(config))


SLEWED = [n for n in SHIPPED if "fly_as" in json.loads((MODELS / f"{n}.config.json").read_text())]


@pytest.mark.parametrize("name", SLEWED)
def test_a_model_shipped_with_a_slew_limit_names_it_and_flies_by_it(name):
    """Its ``fly_as`` is ``slew:D:models/NAME.zip``, the limit it was chosen with, and evaluate flies that."""
    config = json.loads((MODELS / f"{name}.config.json").read_text())
    assert config["fly_as"] == f"slew:{config['max_action_change']:g}:models/{name}.zip"
    assert f"`{config['fly_as']}`" in (MODELS / "README.md").read_text()
    spec = f"slew:{config['max_action_change']:g}:{MODELS / name}.zip"
    out = evaluate(spec, "validation", first=1)
    assert out["policy"] == spec and out["env_id"] == config["env"]
    assert np.isfinite(episode_J(out["episodes"][0]))
