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


def test_the_enqueued_entry_is_the_hand_tuned_entry_of_ppo_yml():
    import yaml
    from rl_zoo3.hyperparams_opt import convert_onpolicy_params

    hand_tuned = dict(load_script("enqueue_trial").HAND_TUNED)
    log_std_init, use_sde = hand_tuned.pop("log_std_init"), hand_tuned.pop("use_sde")
    sampled = convert_onpolicy_params(hand_tuned)
    entry = yaml.safe_load((SCRIPTS.parent / "agents" / "hyperparams" / "ppo.yml").read_text())
    entry = entry["hand-tuned"]
    for name in ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "learning_rate", "clip_range"):
        assert sampled[name] == pytest.approx(entry[name]), name
    assert sampled["ent_coef"] == pytest.approx(entry["ent_coef"], abs=1e-8)
    assert sampled["max_grad_norm"] == entry.get("max_grad_norm", 0.5)  # SB3's default
    assert sampled["policy_kwargs"]["net_arch"]["pi"] == entry["policy_kwargs"]["net_arch"]
    assert log_std_init == entry["policy_kwargs"]["log_std_init"] and use_sde is entry.get("use_sde", False)


def test_the_hyperparameter_entries_that_cite_a_study_trial_hold_its_parameters():
    import re

    import optuna
    import yaml
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend
    from rl_zoo3.hyperparams_opt import convert_onpolicy_params
    from torch import nn

    text = (SCRIPTS.parent / "agents" / "hyperparams" / "ppo.yml").read_text()
    entries = yaml.safe_load(text)
    cited = re.findall(r"^(\S+):.*# trial (\d+) of the (\w+) study", text, re.MULTILINE)
    assert {env_id for env_id, _, _ in cited} >= {"TetherReelResidualRandom-v1", "TetherReelRateRandom-v1"}
    for env_id, number, study_name in cited:
        storage = JournalStorage(JournalFileBackend(str(SCRIPTS.parent / "docs" / "studies" / f"{study_name}.log")))
        params = dict(optuna.load_study(study_name=study_name, storage=storage).trials[int(number)].params)
        log_std_init, use_sde = params.pop("log_std_init"), params.pop("use_sde")
        params.pop("sde_sample_freq", None)
        expected, entry = convert_onpolicy_params(params), entries[env_id]
        for name in ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "learning_rate", "ent_coef",
                     "clip_range", "max_grad_norm"):
            assert entry[name] == pytest.approx(expected[name], rel=1e-12), (env_id, name)
        policy_kwargs = entry["policy_kwargs"]
        if isinstance(policy_kwargs, str):  # the Zoo's string form, evaluated with torch's nn as the Zoo does
            policy_kwargs = eval(policy_kwargs, {"nn": nn})
        net_arch = policy_kwargs["net_arch"]
        policy_layers = net_arch["pi"] if isinstance(net_arch, dict) else net_arch
        assert policy_layers == expected["policy_kwargs"]["net_arch"]["pi"], env_id
        activation = policy_kwargs.get("activation_fn", nn.Tanh)  # SB3's default
        assert activation is expected["policy_kwargs"]["activation_fn"], env_id
        assert policy_kwargs["log_std_init"] == log_std_init and entry.get("use_sde", False) is use_sde, env_id


def test_selection_check_flies_each_kept_model_past_the_scenarios_its_runs_were_chosen_on(tmp_path, capsys):
    import json

    study = SCRIPTS.parent / "runs" / "residual_study14"
    module = load_script("selection_check")
    assert module.evaluated_scenarios(study) == 20  # the default --skip: the study's --eval-episodes
    out = tmp_path / "J.json"
    assert module.main([str(study), "--skip", "199", "--jobs", "1", "--json", str(out)]) == 0
    record = json.loads(out.read_text())
    seeds = [k for k in record["J"] if k.startswith(f"{study}/seed_")]
    assert record["skip"] == 199 and len(seeds) == 5 and all(len(v) == 1 for v in record["J"].values())
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("validation scenarios 200-200 (1)")
    mean = sum(record["J"][k][0] for k in seeds) / 5
    assert f"mean J {mean:.4g} (" in printed[1]
    assert printed[2] == ("  48 of 75 evaluations below taper:distribution on their scenarios; "
                          "highest mean J 1.029 (seed_1 at 60000 steps)")
    with pytest.raises(SystemExit, match="leaves no validation scenario"):
        module.main([str(study), "--skip", "200"])


def test_checkpoint_choice_flies_checkpoints_as_their_records_say_and_judges_past_them(tmp_path, capsys):
    import json
    import shutil

    # runs/ keeps no checkpoint at an evaluation; seed 4 of the 1M rate study kept its last one,
    # 1,000,000 steps, so its kept model and statistics are that evaluation's checkpoint
    source = SCRIPTS.parent / "runs" / "rate_study30_1m" / "seed_4" / "ppo" / "TetherReelRateRandom-v1_1"
    study = tmp_path / "study"
    for seed in (0, 1):
        run = study / f"seed_{seed}" / "ppo" / source.name
        shutil.copytree(source, run)
        shutil.copy(run / "best_model.zip", run / "rl_model_1000000_steps.zip")
        shutil.copy(run / "best_model.vecnormalize.pkl", run / "rl_model_vecnormalize_1000000_steps.pkl")
    module = load_script("checkpoint_choice")
    out = tmp_path / "J.json"
    argv = [str(study), "--every", "50", "--from", "1000000", "--choose-on", "20", "--skip", "199", "--jobs", "1"]
    assert module.main([*argv, "--json", str(out)]) == 0  # each checkpoint's first 20 equal its record's
    record = json.loads(out.read_text())
    assert record["chosen"] == {name: {"0": 1000000, "1": 1000000} for name in ("first_20_record", "first_20")}
    assert sorted(record["candidates_J"]) == ["seed_0@1000000", "seed_1@1000000"]
    assert record["judged_J"]["seed_0@1000000"] == record["judged_J"]["seed_0@kept"]
    assert capsys.readouterr().out.splitlines()[0] == ("2 candidates flown on validation 1-20; judged on 200-200; "
                                                       "chosen by mean")
    assert module.main([*argv, "--by", "iqm", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["by"] == "iqm" and json.loads(out.read_text())["chosen"] == record["chosen"]
    snatch, steady = [0.1, 0.1, 0.1, 0.1, 50.0], [1.0] * 5  # one scenario's snatch sways the mean, not the IQM
    assert module.STATISTICS["mean"](snatch) > module.STATISTICS["mean"](steady)
    assert module.STATISTICS["iqm"](snatch) == pytest.approx(0.1)
    assert module.STATISTICS["iqm"](steady) == pytest.approx(1.0)
    other = SCRIPTS.parent / "runs" / "rate_study30_1m" / "seed_1" / "ppo" / source.name / "best_model.zip"
    shutil.copy(other, study / "seed_1" / "ppo" / source.name / "rl_model_1000000_steps.zip")
    with pytest.raises(SystemExit, match=r"seed_1@1000000: its checkpoint flies J"):  # not the model evaluated
        module.main(argv)
    with pytest.raises(SystemExit, match=r"no rl_model_1000000_steps\.zip"):
        module.main([str(SCRIPTS.parent / "runs" / "rate_study30_2m"), *argv[1:]])
    with pytest.raises(SystemExit, match="--skip at least --choose-on"):
        module.main([str(study), "--every", "5", "--choose-on", "50", "--skip", "20"])
    with pytest.raises(SystemExit, match="evaluated on the first 20"):
        module.main([*argv[:5], "--choose-on", "10", *argv[7:]])


def test_statistics_swap_flies_one_checkpoint_s_weights_with_another_s_statistics(tmp_path, capsys):
    import json
    import shutil

    import numpy as np

    # seed 4 of the 1M rate study kept its last evaluation (1,000,000 steps); seed 1's kept model is
    # another checkpoint, put in as one at a step its record lacks
    runs = SCRIPTS.parent / "runs" / "rate_study30_1m"
    source = runs / "seed_4" / "ppo" / "TetherReelRateRandom-v1_1"
    other = runs / "seed_1" / "ppo" / source.name
    run = tmp_path / source.name
    shutil.copytree(source, run)
    for steps, folder in ((1000000, source), (7, other)):
        shutil.copy(folder / "best_model.zip", run / f"rl_model_{steps}_steps.zip")
        shutil.copy(folder / "best_model.vecnormalize.pkl", run / f"rl_model_vecnormalize_{steps}_steps.pkl")
    module = load_script("statistics_swap")
    out = tmp_path / "J.json"
    assert module.main([str(run), "--steps", "1000000", "7", "--first", "2", "--jobs", "1", "--json", str(out)]) == 0
    J = json.loads(out.read_text())["J"]
    assert sorted(J) == ["1000000/1000000", "1000000/7", "7/1000000", "7/7"]
    kept = min(json.loads((other / "evaluations.json").read_text())["evaluations"], key=lambda e: e["objective_J_mean"])
    assert np.allclose(J["7/7"], kept["objective_J"][:2], rtol=1e-9, atol=0.0)  # seed 1's own flight
    assert J["1000000/7"] != J["1000000/1000000"] and J["7/1000000"] != J["7/7"]  # the statistics do act
    assert "| 1000000 |" in capsys.readouterr().out
    shutil.copy(other / "best_model.zip", run / "rl_model_1000000_steps.zip")
    with pytest.raises(SystemExit, match="checkpoint 1000000 flies J"):  # not the model its record evaluated
        module.main([str(run), "--steps", "1000000", "7", "--first", "2", "--jobs", "1"])
    with pytest.raises(SystemExit, match=r"no rl_model_5_steps\.zip"):
        module.main([str(run), "--steps", "5", "7"])
    shutil.copy(other / "best_model.zip", run / "rl_model_5_steps.zip")
    with pytest.raises(SystemExit, match=r"no rl_model_vecnormalize_5_steps\.pkl"):
        module.main([str(run), "--steps", "5", "7"])
    with pytest.raises(SystemExit, match="at least two different"):
        module.main([str(run), "--steps", "7", "7"])


def test_selection_check_flies_a_slew_limit_as_a_study_of_its_own(tmp_path):
    import json

    study = SCRIPTS.parent / "runs" / "residual_scheduled"
    module = load_script("selection_check")
    out = tmp_path / "J.json"
    argv = [str(study), "--skip", "10", "--count", "1", "--max-action-change", "2", "--jobs", "1", "--json", str(out)]
    assert module.main(argv) == 0
    record = json.loads(out.read_text())
    assert record["skip"] == 10 and record["count"] == 1
    for seed in range(5):  # a limit wider than the action range: each model as it is
        assert record["J"][f"slew:2:{study}/seed_{seed}"] == record["J"][f"{study}/seed_{seed}"]


def test_evaluating_on_more_scenarios_leaves_the_training_as_it_was():
    """``runs/residual_eval50``: ``runs/residual_study14`` evaluated on 50 scenarios, not 20 (docs/training.md)."""
    import json
    import zipfile

    runs = SCRIPTS.parent / "runs"
    for seed in range(5):
        run = f"seed_{seed}/ppo/TetherReelResidualRandom-v1_1"
        twenty, fifty = (json.loads((runs / study / run / "evaluations.json").read_text())["evaluations"]
                         for study in ("residual_study14", "residual_eval50"))
        assert [e["timesteps"] for e in twenty] == [e["timesteps"] for e in fifty]
        assert all(len(b["objective_J"]) == 50 and b["objective_J"][:20] == a["objective_J"]
                   for a, b in zip(twenty, fifty, strict=True))
        final = [zipfile.ZipFile(runs / study / run / "rl_model_301056_steps.zip").read("policy.pth")
                 for study in ("residual_study14", "residual_eval50")]
        assert final[0] == final[1]


def test_steady_time_sensitivity_flies_each_count_at_each_perturbation(capsys):
    import tether_env as te
    from agents import bead_count

    module = load_script("steady_time_sensitivity")
    module.main(["--case", "design_point", "--law", "none", "--beads", "10,12", "--perturbations", "0,1e-6",
                 "--jobs", "1"])
    out = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in out[2:6]]
    assert [(int(r[0]), float(r[1])) for r in rows] == [(10, 0.0), (10, 1e-6), (12, 0.0), (12, 1e-6)]
    scenario = bead_count.with_model(te.Scenario(), "material").replace(n_beads=10)
    nominal = te.simulate(te.make_law("none"), scenario).metrics
    assert float(rows[0][4]) == pytest.approx(nominal["t_steady_s"], abs=1e-3)
    assert float(rows[0][2]) == pytest.approx(nominal["max_tension_lbf"], rel=1e-10)
    load_10 = [float(r[2]) for r in rows[:2]]
    assert load_10[0] != load_10[1] and load_10[1] == pytest.approx(load_10[0], rel=1e-4)
    assert out[-2].startswith("10 beads, spread: load ") and out[-1].startswith("12 beads, spread: load ")


def test_command_range_reads_the_residuals_scale_before_the_snatch(capsys):
    module = load_script("command_range")
    module.main(["--policy", str(SCRIPTS.parent / "models" / "residual.zip"), "--first", "3", "--n-beads", "10"])
    out = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in out[2:5]]
    for row in rows:
        mean_a, low_a, high_a, mean_scale, low_scale, high_scale = (float(x) for x in row[5:11])
        assert -1.0 <= low_a <= mean_a <= high_a <= 1.0
        assert low_scale == pytest.approx(4.0**low_a, rel=1e-3) and high_scale == pytest.approx(4.0**high_a, rel=1e-3)
        assert low_scale <= mean_scale <= high_scale
    assert [line.split(":")[0] for line in out[5:]] == [
        f"correlation of the mean action with log {name}" for name in ("mass_ratio", "drop_speed_fps", "drag_ratio")]
    with pytest.raises(ValueError, match="must be a trained model"):
        module.main(["--policy", "taper:distribution"])


def test_scheduled_taper_starts_from_the_taper_and_keeps_it_unless_the_search_beats_it(tmp_path, capsys):
    import json

    import numpy as np

    import tether_env as te
    from agents.scenarios import scenario_set
    from tether_env.params import Scenario
    from tether_env.schedule import condition_features

    module = load_script("scheduled_taper")
    centre = Scenario(drop_speed_fps=600.0, mass_ratio=math.sqrt(0.005 * 0.05), drag_ratio=2.5)
    assert condition_features(centre) == pytest.approx([1.0, 0.0, 0.0, 0.0, 0.0], abs=1e-12)
    taper = te.load_design("taper", "distribution")
    assert module.scheduled_law(np.zeros(10), centre) == taper
    light = centre.replace(mass_ratio=centre.mass_ratio / math.e)
    assert module.scheduled_law(np.array([0.0, -0.5, 0, 0, 0]), light).r1 == pytest.approx(taper.r1 * math.exp(0.5))
    out, design = tmp_path / "schedule.json", tmp_path / "design.json"
    given = ["--train-size", "2", "--n-beads", "10", "--evals", "8", "--popsize", "4", "--validation-first", "2",
             "--jobs", "1", "--json", str(out), "--design-json", str(design)]
    record = module.main(given)
    assert json.loads(out.read_text()) == json.loads(json.dumps(record))
    saved = json.loads(design.read_text())  # the package's form: a ScheduledLaw on the taper, remade by its command
    assert saved["base_design"] == "taper:distribution" and saved["weights"] == {"r1": record["weights"]}
    assert saved["command"] == "python scripts/scheduled_taper.py " + " ".join(given[:10] + given[14:])
    schedule = te.ScheduledLaw(taper, {"r1": tuple(saved["weights"]["r1"])})
    assert schedule.law_for(light) == module.scheduled_law(np.array(record["weights"]), light)
    assert record["search_mean_J"] <= record["taper_search_mean_J"]
    first = scenario_set("validation", first=1, n_beads=100)[0]
    assert record["taper_validation_J"][0] == te.simulate(taper, first).metrics["objective_J"]
    assert len(record["validation_J"]) == 2 and len(record["weights"]) == 5
    printed = capsys.readouterr().out
    assert "validation 1-2: scheduled" in printed and "of the validation scenarios" in printed


def test_same_run_tells_a_run_from_a_copy_with_one_number_moved_one_ulp(tmp_path, capsys):
    import pickle
    import shutil

    import numpy as np

    module = load_script("same_run")
    runs = SCRIPTS.parent / "runs" / "residual_600k"
    run = runs / "seed_4" / "ppo" / "TetherReelResidualRandom-v1_1"
    assert module.main([str(run), str(run)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "6 of 6 compared files the same"
    copy = tmp_path / "copy"
    shutil.copytree(run, copy)
    with (copy / "best_model.vecnormalize.pkl").open("rb") as file:
        normalize = pickle.load(file)
    normalize.obs_rms.var[3] = np.nextafter(normalize.obs_rms.var[3], np.inf)
    normalize.__dict__.update(venv=None, class_attributes={}, returns=None)  # what VecNormalize's pickling drops
    with (copy / "best_model.vecnormalize.pkl").open("wb") as file:
        pickle.dump(normalize, file)
    shutil.copy(runs / "seed_3" / "ppo" / "TetherReelResidualRandom-v1_1" / "best_model.zip", copy)
    evaluations = dict(np.load(copy / "evaluations.npz"))
    evaluations["results"][-1, 0] = np.nextafter(evaluations["results"][-1, 0], 0.0)
    np.savez(copy / "evaluations.npz", **evaluations)
    (copy / "rl_model_600064_steps.zip").unlink()
    assert module.compare(run, copy) == {
        "best_model.vecnormalize.pkl": "differs", "best_model.zip": "differs", "evaluations.json": "same",
        "evaluations.npz": "differs", "rl_model_600064_steps.zip": "only in A",
        "rl_model_vecnormalize_600064_steps.pkl": "same"}
    assert module.main([str(run), str(copy)]) == 1
    (tmp_path / "empty").mkdir()
    assert module.main([str(tmp_path / "empty"), str(tmp_path / "empty")]) == 1  # nothing compared is no verdict
    with pytest.raises(ValueError, match=r"run folder .* is not a folder"):
        module.compare(run, tmp_path / "missing")


def test_action_saturation_finds_the_collapsed_seed_past_the_box_and_the_good_one_inside():
    module = load_script("action_saturation")
    run = SCRIPTS.parent / "runs" / "force_100b" / "seed_{}" / "ppo" / "TetherReelRandom-v1_1"
    run = run / "rl_model_1000448_steps.zip"
    (collapsed, spread_collapsed), = module.mean_actions(str(run).format(1), first=1)
    (good, spread_good), = module.mean_actions(str(run).format(0), first=1)
    assert 0.4 < (collapsed > 1).mean() < 0.6  # training.md: above 1 at 51 % of its steps on scenario 1
    assert (good > 1).mean() == 0.0 and spread_good < spread_collapsed


def test_initial_spread_starts_squashed_gsde_where_the_gaussian_starts():
    import gymnasium as gym

    import tether_env  # noqa: F401

    module = load_script("initial_spread")
    env = gym.make("TetherReelRandom-v1", n_beads=10)
    gaussian = module.action_spread(env, -1.5, sde=False, seeds=2, draws=100)
    squashed = module.action_spread(env, -2.6, sde=True, seeds=2, draws=100)
    assert gaussian == pytest.approx(0.22, abs=0.02)  # exp(-1.5), a few samples clipped
    assert squashed == pytest.approx(gaussian, rel=0.15)
    assert module.action_spread(env, -1.5, sde=True, seeds=2, draws=100) > 2 * gaussian
