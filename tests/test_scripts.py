"""The helper scripts of ``scripts/`` that the docs' figures come from."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def load_script(name: str):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def test_flight_trace_prints_the_commanded_limit_in_ft_per_s(capsys):
    from tether_env.design import law_from_spec

    load_script("flight_trace").main(["--policy", "taper:distribution", "--held", "--env", "TetherReelRateRandom-v1",
                                      "--n-beads", "10", "--every", "1000"])
    out = capsys.readouterr().out.splitlines()
    first = out[2].split()  # t, paid out, rate, limit, tension at separation
    assert float(first[0]) == 0.0 and float(first[1]) == 0.0
    taper = law_from_spec("taper:distribution")
    assert float(first[3]) == pytest.approx(taper.rate_limit_fps(0.0), abs=0.1)
    assert out[-1].startswith("peak load") and math.isfinite(float(out[-1].split("J ")[-1]))


def test_enqueue_trial_adds_the_hand_tuned_entry_as_a_waiting_trial(tmp_path):
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    journal = tmp_path / "study.log"
    module = load_script("enqueue_trial")
    module.main([str(journal), "--study-name", "s"])
    study = optuna.load_study(study_name="s", storage=JournalStorage(JournalFileBackend(str(journal))))
    (trial,) = study.trials
    assert trial.state == optuna.trial.TrialState.WAITING
    assert trial.system_attrs["fixed_params"] == module.HAND_TUNED
    assert study.direction == optuna.study.StudyDirection.MAXIMIZE


def test_the_enqueued_entry_is_the_residuals_entry_of_ppo_yml():
    import yaml
    from rl_zoo3.hyperparams_opt import convert_onpolicy_params

    hand_tuned = dict(load_script("enqueue_trial").HAND_TUNED)
    log_std_init, use_sde = hand_tuned.pop("log_std_init"), hand_tuned.pop("use_sde")
    sampled = convert_onpolicy_params(hand_tuned)
    entry = yaml.safe_load((SCRIPTS.parent / "agents" / "hyperparams" / "ppo.yml").read_text())
    entry = entry["TetherReelResidualRandom-v1"]
    for name in ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "learning_rate", "clip_range"):
        assert sampled[name] == pytest.approx(entry[name]), name
    assert sampled["ent_coef"] == pytest.approx(entry["ent_coef"], abs=1e-8)
    assert sampled["max_grad_norm"] == entry.get("max_grad_norm", 0.5)  # SB3's default
    assert sampled["policy_kwargs"]["net_arch"]["pi"] == entry["policy_kwargs"]["net_arch"]
    assert log_std_init == entry["policy_kwargs"]["log_std_init"] and use_sde is entry.get("use_sde", False)
