"""train.py through the RL Zoo: smoke tests per algorithm, resume, stops, Optuna studies, the evaluation env."""

import json
import math
import os
import re
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import tether_env
from tether_env.wrappers import LogObjectiveReward

pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")

ROOT = Path(__file__).resolve().parent.parent
SMALL_ENV = ["--env", "TetherReelResidual-v1", "--env-kwargs", "n_beads:10"]  # over the YAML's env_kwargs
SMALL_KWARGS = {"n_beads": 10}
TINY = {
    "ppo": ["n_envs:1", "n_steps:64", "batch_size:32", "n_epochs:2"],
    "a2c": ["n_steps:16"],
    "ppo_lstm": ["n_steps:64", "batch_size:32", "n_epochs:2"],
    "sac": ["learning_starts:64", "buffer_size:2000", "batch_size:32"],
    "td3": ["learning_starts:64", "buffer_size:2000", "batch_size:32"],
    "tqc": ["learning_starts:64", "buffer_size:2000", "batch_size:32"],
}


def train(args, **kwargs):
    cmd = [sys.executable, str(ROOT / "train.py"), *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600, **kwargs)


RUN = "TetherReelResidual-v1_1"


def load_stats(path):
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    return VecNormalize.load(str(path), DummyVecEnv([lambda: gym.make("TetherReel-v1", **SMALL_KWARGS)]))


@pytest.mark.slow
@pytest.mark.parametrize("algo", sorted(TINY))
def test_smoke_each_algorithm_trains_saves_and_loads(algo, tmp_path):
    """Smoke test: a few hundred steps, then the saved model flies an episode through agents.evaluate."""
    out = train(["--algo", algo, "-n", "192", *SMALL_ENV, "--hyperparams", *TINY[algo],
                 "--eval-freq", "128", "--eval-episodes", "1", "-f", str(tmp_path)])
    assert out.returncode == 0, out.stderr[-3000:]
    run = tmp_path / algo / RUN
    for name in ("TetherReelResidual-v1.zip", "best_model.zip", "evaluations.json", "evaluations.npz",
                 "TetherReelResidual-v1/vecnormalize.pkl", "TetherReelResidual-v1/config.yml",
                 "TetherReelResidual-v1/args.yml"):
        assert (run / name).is_file(), name
    (last,) = run.glob("rl_model_*_steps.zip")  # the end of the run: at least 192 steps, whole rollouts
    assert int(last.name.split("_")[2]) >= 192
    assert (run / last.name.replace("rl_model_", "rl_model_vecnormalize_").replace(".zip", ".pkl")).is_file()
    evaluations = json.loads((run / "evaluations.json").read_text())
    assert set(evaluations["baselines"]) == {"llm:distribution", "lrm:distribution", "taper:distribution"}
    # the Zoo's evaluation record is minus the mean J of ours (to float32, as SB3's VecEnv holds rewards)
    zoo = np.load(run / "evaluations.npz")
    assert -zoo["results"][0].mean() == pytest.approx(evaluations["evaluations"][0]["objective_J_mean"], rel=1e-6)
    from agents.evaluate import evaluate

    for model in ("TetherReelResidual-v1.zip", "best_model.zip", last.name):
        result = evaluate(str(run / model), "design_point")
        assert result["env_kwargs"] == SMALL_KWARGS and result["env_id"] == "TetherReelResidual-v1"  # the saved env
        assert math.isfinite(result["summary"]["objective_J"]["mean"])


def test_a_model_trained_under_a_slew_limit_flies_with_it_and_gives_its_evaluations_back(tmp_path):
    """The limit in the loop (agents.slew_env) reaches the evaluations, the saved config and every later flight."""
    from agents.evaluate import evaluate, make_policy
    from agents.slew import SlewLimitedPolicy

    wrapper = "vec_env_wrapper:{'agents.slew_env.SlewLimitVecEnv': {'max_change': 0.02}}"
    out = train(["--algo", "ppo", "-n", "128", "--env", "TetherReelResidualRandom-v1", "--env-kwargs", "n_beads:10",
                 "--eval-env-kwargs", "n_beads:10", "--hyperparams", *TINY["ppo"], wrapper, "--eval-freq", "128",
                 "--eval-episodes", "2", "-f", str(tmp_path)])
    assert out.returncode == 0, out.stderr[-3000:]
    run = tmp_path / "ppo" / "TetherReelResidualRandom-v1_1"
    spec = make_policy(str(run / "best_model.zip"))
    assert isinstance(spec.policy, SlewLimitedPolicy) and spec.policy.max_change == 0.02
    recorded = json.loads((run / "evaluations.json").read_text())["evaluations"][-1]["objective_J"]
    flown = evaluate(str(run / "best_model.zip"), "validation", first=2)["episodes"]
    assert [e["metrics"]["objective_J"] for e in flown] == recorded


@pytest.mark.slow
def test_the_zoo_s_own_script_trains_the_env():
    """``python -m rl_zoo3.train --gym-packages tether_env`` with the Zoo's default hyperparameters."""
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "TetherReelRandom-v1", "--gym-packages",
           "tether_env", "-n", "64", "--env-kwargs", "n_beads:10", "--hyperparams", "n_steps:64", "--eval-freq", "-1"]
    with tempfile.TemporaryDirectory() as folder:
        out = subprocess.run([*cmd, "-f", folder], cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert out.returncode == 0, out.stderr[-3000:]
        assert (Path(folder) / "ppo" / "TetherReelRandom-v1_1" / "TetherReelRandom-v1.zip").is_file()


@pytest.mark.slow
def test_interrupted_run_keeps_a_checkpoint_and_resumes_to_the_requested_steps(tmp_path):
    args = ["--algo", "ppo", *SMALL_ENV, "--hyperparams", *TINY["ppo"], "--eval-freq", "64", "--eval-episodes", "1",
            "--save-freq", "64", "-f", str(tmp_path)]
    proc = subprocess.Popen([sys.executable, str(ROOT / "train.py"), "-n", "100000", *args],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    run = tmp_path / "ppo" / RUN
    deadline = time.time() + 300
    while time.time() < deadline and len(list(run.glob("rl_model_*_steps.zip"))) < 3:
        time.sleep(0.5)
    os.kill(proc.pid, signal.SIGINT)  # Ctrl-C
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-3000:]
    steps = sorted(int(p.name.split("_")[2]) for p in run.glob("rl_model_*_steps.zip"))
    stopped = steps[-1]
    assert 0 < stopped < 100_000 and f"stopped at {stopped} steps" in out
    middle = run / f"rl_model_{steps[1]}_steps.zip"  # resume from an earlier checkpoint than the last
    assert (run / f"rl_model_vecnormalize_{steps[1]}_steps.pkl").is_file()
    before = load_stats(run / f"rl_model_vecnormalize_{steps[1]}_steps.pkl")
    target = steps[1] + 128
    out = train(["-n", str(target), "--resume", str(middle)])
    assert out.returncode == 0, out.stderr[-3000:]
    assert f"finished at {target} steps" in out.stdout
    after = load_stats(run / f"rl_model_vecnormalize_{target}_steps.pkl")
    assert after.obs_rms.count > before.obs_rms.count + 100  # the statistics went on from the checkpoint's
    assert not (tmp_path / "ppo" / "TetherReelResidual-v1_2").exists()  # resumed in place
    history = [e["timesteps"] for e in json.loads((run / "evaluations.json").read_text())["evaluations"]]
    assert history == sorted(set(history)) and history[-1] == target  # the evaluations after the checkpoint dropped
    assert set(history) >= {steps[0], steps[1]}
    both = train(["--resume", str(middle), "-i", str(middle)])
    assert both.returncode != 0 and "exclude each other" in both.stderr


def test_the_log_objective_reward_returns_log_j0_minus_log_j():
    env = LogObjectiveReward(gym.make("TetherReel-v1", n_beads=10, passive_law="lrm"))
    env.reset(seed=0)
    total, objective_total = 0.0, 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(np.array([-1.0], dtype=np.float32))
        total += reward
        objective_total += info["reward_objective"]
        if terminated or truncated:
            break
    j = info["metrics"]["objective_J"]
    j0 = env.unwrapped.initial_objective
    assert total == pytest.approx(math.log(j0) - math.log(j), rel=1e-9)
    assert objective_total == pytest.approx(j0 - j, rel=1e-9)
    with pytest.raises(ValueError, match="scale"):
        LogObjectiveReward(gym.make("TetherReel-v1", n_beads=10), scale=0.0)


def test_hyperparameters_exist_for_every_algorithm_and_env_and_the_zoo_reads_them(tmp_path):
    from agents.train import HYPERPARAMS_DIR, experiment
    from agents.trained import ALGORITHMS

    for algo in ALGORITHMS:
        assert (HYPERPARAMS_DIR / f"{algo}.yml").is_file()
        for env_id in tether_env.ENV_IDS:
            manager = experiment(algo, env_id, log_folder=tmp_path)
            params, _ = manager.read_hyperparameters()
            params, wrapper, _, _ = manager._preprocess_hyperparams(params)
            assert manager.n_timesteps > 0 and "policy" in params
            assert wrapper is not None and wrapper(gym.make(env_id, n_beads=10)).__class__ is LogObjectiveReward
            assert manager.normalize and manager.normalize_kwargs["norm_reward"] is False


def test_every_file_trains_at_25_beads_and_evaluates_at_100_unless_the_command_line_says(tmp_path):
    from agents.train import experiment
    from agents.trained import ALGORITHMS

    for algo in ALGORITHMS:
        manager = experiment(algo, log_folder=tmp_path)
        params, saved = manager.read_hyperparameters()
        assert params["env_kwargs"] == {"n_beads": 25} and "eval_env_kwargs" not in params
        assert manager.eval_env_kwargs == saved["eval_env_kwargs"] == {"n_beads": 100}
        assert manager.args.eval_env_kwargs == {"n_beads": 100}  # args.yml says what the evaluations flew
    manager = experiment("ppo", log_folder=tmp_path, env_kwargs={"n_beads": 10})  # --env-kwargs replaces the pair
    manager.read_hyperparameters()
    assert manager.eval_env_kwargs == {"n_beads": 10}
    manager = experiment("ppo", log_folder=tmp_path, eval_env_kwargs={"n_beads": 12})
    params, _ = manager.read_hyperparameters()
    assert manager.eval_env_kwargs == {"n_beads": 12} and params["env_kwargs"] == {"n_beads": 25}


def test_bad_command_lines_are_refused(tmp_path):
    for args in (["--algo", "dqn_typo"], ["--resume", str(tmp_path / "missing.zip")]):
        out = train([*args, "-f", str(tmp_path)])
        assert out.returncode != 0
    assert "not a checkpoint" in out.stderr
    assert "--resume" in train(["--help"]).stdout


def test_the_same_seed_gives_the_same_training_run(tmp_path):
    import torch
    from stable_baselines3 import PPO

    from agents.train import main

    args = ["--algo", "ppo", "-n", "128", "--seed", "3", *SMALL_ENV, "--hyperparams", *TINY["ppo"],
            "--eval-freq", "0"]
    for name in ("a", "b"):
        assert main([*args, "-f", str(tmp_path / name)]) == 0
    params = [PPO.load(tmp_path / name / "ppo" / RUN / "TetherReelResidual-v1.zip").policy.state_dict()
              for name in ("a", "b")]
    assert params[0].keys() == params[1].keys()
    for key in params[0]:
        assert torch.equal(params[0][key], params[1][key]), key


@pytest.mark.slow
@pytest.mark.parametrize("stop", ["sigterm", "sigint_from_a_background_job"])
def test_a_stopped_run_saves_a_checkpoint(tmp_path, stop):
    """SIGTERM (a scheduler) and Ctrl-C in a run started with SIGINT ignored (a shell's background job) both stop
    the run with a checkpoint."""
    sig = signal.SIGTERM if stop == "sigterm" else signal.SIGINT

    def ignore_sigint():
        signal.signal(signal.SIGINT, signal.SIG_IGN)

    args = ["--algo", "ppo", *SMALL_ENV, "--hyperparams", *TINY["ppo"], "--eval-freq", "0", "--save-freq", "64",
            "-n", "100000", "-f", str(tmp_path)]
    proc = subprocess.Popen([sys.executable, str(ROOT / "train.py"), *args], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=ignore_sigint)
    run = tmp_path / "ppo" / RUN
    deadline = time.time() + 300
    while time.time() < deadline and not list(run.glob("rl_model_*_steps.zip")):
        time.sleep(0.5)
    os.kill(proc.pid, sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-3000:]
    stopped = int(out.split("stopped at ")[1].split()[0])
    assert (run / f"rl_model_{stopped}_steps.zip").is_file()
    assert (run / f"rl_model_vecnormalize_{stopped}_steps.pkl").is_file()


def test_a_resumed_record_keeps_the_evaluations_up_to_the_checkpoint(tmp_path):
    from stable_baselines3.common.callbacks import EvalCallback

    from agents.callbacks import ObjectiveRecord
    from agents.train import keep_evaluations

    earlier = [{"timesteps": t, "objective_J_mean": j} for t, j in ((100, 0.5), (200, 0.3), (300, 0.1))]
    (tmp_path / "evaluations.json").write_text(json.dumps({"baselines": {}, "evaluations": earlier}))
    resumed = ObjectiveRecord(tmp_path, "TetherReelResidual-v1", SMALL_KWARGS, (), resume_steps=200)
    assert resumed.history == earlier[:2]
    assert ObjectiveRecord(tmp_path, "TetherReelResidual-v1", SMALL_KWARGS, ()).history == []  # a new run
    np.savez(tmp_path / "evaluations.npz", timesteps=np.array([100, 200, 300]),
             results=-np.array([[0.5], [0.3], [0.1]]), ep_lengths=np.array([[5], [5], [5]]))
    callback = EvalCallback(gym.make("TetherReel-v1", n_beads=10))
    keep_evaluations(callback, tmp_path / "evaluations.npz", 200)
    assert callback.evaluations_timesteps == [100, 200] and callback.best_mean_reward == pytest.approx(-0.3)


def test_the_evaluation_env_flies_the_first_validation_scenarios_in_order_every_time(tmp_path):
    from stable_baselines3 import PPO
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.callbacks import ValidationVecEnv, validation_scenarios
    from agents.evaluate import evaluate

    env_id, kwargs = "TetherReelResidualRandom-v1", {"n_beads": 10, "design_point_fraction": 0.5}
    model = PPO("MlpPolicy", DummyVecEnv([lambda: gym.make(env_id, **kwargs)]), n_steps=64, seed=0)
    scenarios = validation_scenarios(env_id, kwargs, 3)
    direct = evaluate(model, "validation", first=3, env_id=env_id, env_kwargs=kwargs)
    js = [e["metrics"]["objective_J"] for e in direct["episodes"]]
    for num_envs in (1, 2):
        venv = ValidationVecEnv(env_id, kwargs, scenarios, num_envs, LogObjectiveReward)
        for _ in range(2):  # every evaluation the same scenarios, each once
            returns, _ = evaluate_policy(model, venv, n_eval_episodes=3, return_episode_rewards=True, warn=False)
            assert sorted(-np.array(returns)) == pytest.approx(sorted(js), rel=1e-6)  # float32 rewards
            # in order; the network run on a batch of observations rounds its actions differently
            assert [m["objective_J"] for m in venv.finished_metrics()] == pytest.approx(js, rel=1e-8)
    assert validation_scenarios("TetherReelResidual-v1", SMALL_KWARGS, 5) == [gym.make(
        "TetherReelResidual-v1", **SMALL_KWARGS).unwrapped.base_scenario]


@pytest.mark.slow
def test_a_trained_agent_trains_on_in_a_new_run_with_its_statistics(tmp_path):
    """The Zoo's ``-i/--trained-agent``: a new run folder, the model's weights and statistics."""
    args = ["--algo", "ppo", *SMALL_ENV, "--eval-freq", "0", "-f", str(tmp_path)]
    out = train([*args, "-n", "128", "--hyperparams", *TINY["ppo"]])
    assert out.returncode == 0, out.stderr[-3000:]
    first = tmp_path / "ppo" / RUN
    out = train([*args, "-n", "128", "-i", str(first / "TetherReelResidual-v1.zip"), "--hyperparams", *TINY["ppo"],
                 "learning_rate:0.0"])
    assert out.returncode == 0, out.stderr[-3000:]
    second = tmp_path / "ppo" / "TetherReelResidual-v1_2"
    before = load_stats(first / "TetherReelResidual-v1" / "vecnormalize.pkl")
    after = load_stats(second / "TetherReelResidual-v1" / "vecnormalize.pkl")
    # went on from the model's statistics (128 steps, and the observation of each reset)
    assert before.obs_rms.count + 128 <= after.obs_rms.count <= before.obs_rms.count + 128 + 4
    from stable_baselines3 import PPO

    old, new = PPO.load(first / "TetherReelResidual-v1.zip"), PPO.load(second / "TetherReelResidual-v1.zip")
    for name, value in old.policy.state_dict().items():  # the weights are the model's (a zero learning rate)
        assert np.array_equal(value.numpy(), new.policy.state_dict()[name].numpy()), name


@pytest.mark.slow
def test_an_optuna_study_from_two_processes_shares_one_journal(tmp_path):
    """``--optimize --storage JOURNAL --study-name S`` from two processes at once: one study, trials from both."""
    import optuna

    journal = tmp_path / "study.log"
    args = ["--algo", "ppo", "--optimize", "--n-trials", "2", "-n", "64", *SMALL_ENV, "--hyperparams",
            "n_envs:1", "n_steps:64", "batch_size:32", "n_epochs:1", "--eval-episodes", "1", "--n-evaluations", "1",
            "--sampler", "random", "--pruner", "none", "--no-optim-plots", "--storage", str(journal),
            "--study-name", "shared"]
    procs = [subprocess.Popen([sys.executable, str(ROOT / "train.py"), *args, "-f", str(tmp_path / name),
                               "--seed", str(seed)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for seed, name in enumerate(("a", "b"))]
    for proc in procs:
        _, err = proc.communicate(timeout=600)
        assert proc.returncode == 0, err[-3000:]
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(journal)))
    study = optuna.load_study(study_name="shared", storage=storage)
    trials = study.get_trials(states=[optuna.trial.TrialState.COMPLETE])
    assert len(trials) == 4
    workers = {json.loads(line)["worker_id"].rsplit("-", 1)[0] for line in journal.read_text().splitlines()
               if json.loads(line)["op_code"] == 4}  # 4: a trial created
    assert len(workers) == 2  # both processes wrote trials
    # the objective is minus the mean J on the validation scenarios (here the design point), each trial's own
    assert all(-1.0 < t.value < 0.0 for t in trials)
    # the trials drew from the package's space (agents.samplers): the initial action spread is one of its parameters
    assert all(-5.0 <= t.params["log_std_init"] <= -1.0 for t in trials)


def test_the_ppo_search_space_adds_the_action_spread_and_gsde_to_the_zoo_s():
    import optuna
    from rl_zoo3 import hyperparams_opt

    from agents.samplers import sample_ppo_params
    from agents.train import _manager_class

    zoo_table = dict(hyperparams_opt.HYPERPARAMS_SAMPLER)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=3))
    drawn = [sample_ppo_params(study.ask(), 1, 1, {}) for _ in range(40)]
    assert all(-5.0 <= h["policy_kwargs"]["log_std_init"] <= -1.0 for h in drawn)
    assert {h["use_sde"] for h in drawn} == {False, True}
    assert all(("sde_sample_freq" in h) == h["use_sde"] for h in drawn)
    assert all(32 <= h["batch_size"] <= 512 and 256 <= h["n_steps"] <= 4096 for h in drawn)
    assert all(0.97 <= h["gamma"] < 1.0 and "net_arch" in h["policy_kwargs"] for h in drawn)
    # at 5 ms the discount looks as many seconds ahead as at 0.1 s: 1 - gamma twenty times smaller
    fine = [sample_ppo_params(optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=3)).ask(), 1, 1, {},
                              control_interval_s=0.005)]
    coarse = drawn[0]
    assert 1.0 - fine[0]["gamma"] == pytest.approx((1.0 - coarse["gamma"]) / 20.0)
    assert 1.0 - fine[0]["gae_lambda"] == pytest.approx((1.0 - coarse["gae_lambda"]) / 20.0)
    manager_class = _manager_class()
    assert hyperparams_opt.HYPERPARAMS_SAMPLER == zoo_table  # the Zoo's table is swapped only during a trial
    manager = manager_class.__new__(manager_class)  # the interval the manager hands the sampler
    manager.env_name, manager.env_kwargs = type("Name", (), {"gym_id": "TetherReelRandom-v1"})(), {}
    assert manager.control_interval_s == 0.1  # the env's default
    manager.env_kwargs = {"control_interval_s": 0.005}
    assert manager.control_interval_s == 0.005


def test_an_interrupt_while_a_file_is_written_waits_until_it_is_complete():
    from agents.train import _interrupt, holding_interrupts

    with pytest.raises(KeyboardInterrupt):
        _interrupt(signal.SIGTERM, None)  # outside a write: at once
    written = []
    with pytest.raises(KeyboardInterrupt):
        with holding_interrupts():
            with holding_interrupts():  # nested: the checkpoint callback's save inside a save
                _interrupt(signal.SIGINT, None)
                written.append("model")
            written.append("statistics")  # the inner block does not raise: the outer write goes on
    assert written == ["model", "statistics"]
    with holding_interrupts():  # the interrupt was spent: the next write is not stopped
        written.append("next")
    assert written[-1] == "next"


@pytest.mark.slow
def test_several_seeds_train_and_aggregate_in_one_command(tmp_path):
    from agents.seeds import main

    flags = ["--algo", "ppo", "-n", "128", "--env", "TetherReelResidualRandom-v1", "--env-kwargs", "n_beads:10",
             "--hyperparams", *TINY["ppo"], "--eval-freq", "64", "--eval-episodes", "2"]
    assert main(["--seeds", "0", "1", "--out", str(tmp_path), "--name", "tiny", *flags]) == 0
    summary = json.loads((tmp_path / "tiny" / "seeds.json").read_text())
    assert summary["seeds"] == [0, 1] and summary["n_scenarios"] == 2
    from agents.seeds import kept_evaluation

    means = [np.mean(kept_evaluation(Path(r))["objective_J"]) for r in summary["runs"]]
    assert [p["objective_J_mean"] for p in summary["per_seed"]] == pytest.approx(means)
    assert summary["worst_seed_J_mean"] == pytest.approx(max(means))
    j = summary["objective_J"]["mean"]
    assert j["value"] == pytest.approx(np.mean(means)) and j["low"] <= j["value"] <= j["high"]
    assert set(summary["baselines_J_mean"]) == {"llm:distribution", "lrm:distribution", "taper:distribution"}
    from scipy.stats import trim_mean

    taper = np.array(kept_evaluation(Path(summary["runs"][0]))["baselines"]["taper:distribution"])
    assert summary["baselines_J_iqm"]["taper:distribution"] == pytest.approx(float(trim_mean(taper, 0.25)))
    # a second call trains nothing: the runs are there
    runs = sorted(tmp_path.glob("tiny/seed_*/ppo/*"))
    assert main(["--seeds", "0", "1", "--out", str(tmp_path), "--name", "tiny", "--aggregate-only"]) == 0
    assert sorted(tmp_path.glob("tiny/seed_*/ppo/*")) == runs
    with pytest.raises(SystemExit):
        main(["--seeds", "0", "0", "--out", str(tmp_path)])


def test_evaluations_fly_the_full_flight_whatever_the_training_env_used(tmp_path):
    from agents.callbacks import ValidationVecEnv, validation_scenarios
    from agents.evaluate import evaluate

    kwargs = {"n_beads": 10, "tail_beads": 4, "design_point_fraction": 0.5}
    scenarios = validation_scenarios("TetherReelResidualRandom-v1", kwargs, 1)
    venv = ValidationVecEnv("TetherReelResidualRandom-v1", kwargs, scenarios)
    assert all(env.unwrapped.tail_beads is None for env in venv.pinned)
    out = evaluate("taper:distribution", scenarios, env_id="TetherReelResidualRandom-v1", env_kwargs=kwargs)
    assert out["env_kwargs"]["n_beads"] == 10 and not set(out["env_kwargs"]) & {"tail_beads", "design_point_fraction"}


@pytest.mark.slow
def test_a_run_trained_coarse_and_evaluated_fine_is_flown_fine_by_the_evaluation(tmp_path):
    """``--env-kwargs n_beads:6 --eval-env-kwargs n_beads:10``: agents.evaluate flies 10 beads, the run's J."""
    out = train(["--algo", "ppo", "-n", "128", "--env", "TetherReelResidual-v1", "--env-kwargs", "n_beads:6",
                 "--eval-env-kwargs", "n_beads:10", "--hyperparams", *TINY["ppo"], "--eval-freq", "128",
                 "--eval-episodes", "1", "-f", str(tmp_path)])
    assert out.returncode == 0, out.stderr[-3000:]
    from agents.evaluate import evaluate

    run = tmp_path / "ppo" / RUN
    record = json.loads((run / "evaluations.json").read_text())
    result = evaluate(str(run / "best_model.zip"), "design_point")
    assert result["env_kwargs"]["n_beads"] == 10 and record["scenarios"][0]["n_beads"] == 10
    assert result["summary"]["objective_J"]["mean"] == pytest.approx(
        record["evaluations"][0]["objective_J"][0], rel=1e-9)


@pytest.mark.slow
def test_the_best_model_is_flown_with_the_statistics_it_was_evaluated_with(tmp_path):
    """``best_model.vecnormalize.pkl`` holds the statistics of the best evaluation's step, not the final ones."""
    import pickle

    from agents.evaluate import evaluate

    out = train(["--algo", "ppo", "-n", "320", *SMALL_ENV, "--hyperparams", *TINY["ppo"], "--eval-freq", "64",
                 "--eval-episodes", "1", "-f", str(tmp_path), "--seed", "2"])  # seed 2: the best is the first of five
    assert out.returncode == 0, out.stderr[-3000:]
    run = tmp_path / "ppo" / RUN
    record = json.loads((run / "evaluations.json").read_text())
    best = min(record["evaluations"], key=lambda e: e["objective_J_mean"])
    with (run / "best_model.vecnormalize.pkl").open("rb") as f:
        best_stats = pickle.load(f)
    with (run / "TetherReelResidual-v1" / "vecnormalize.pkl").open("rb") as f:
        final_stats = pickle.load(f)
    # the observations seen up to the best evaluation (and the first reset's), and up to the end
    assert best_stats.obs_rms.count == pytest.approx(best["timesteps"] + 1, abs=1e-3)
    assert final_stats.obs_rms.count == pytest.approx(record["evaluations"][-1]["timesteps"] + 1, abs=1e-3)
    result = evaluate(str(run / "best_model.zip"), "design_point")
    assert result["summary"]["objective_J"]["mean"] == pytest.approx(best["objective_J"][0], rel=1e-9)
    (run / "best_model.vecnormalize.pkl").unlink()  # a run from before they were kept: said, not silent
    with pytest.warns(UserWarning, match="final statistics"):
        evaluate(str(run / "best_model.zip"), "design_point")


@pytest.mark.slow
def test_a_stopped_seed_goes_on_from_its_last_checkpoint_and_an_unstarted_one_starts_again(tmp_path):
    from agents.seeds import main, run_progress

    flags = ["--algo", "ppo", "-n", "192", "--env", "TetherReelResidual-v1", "--env-kwargs", "n_beads:10",
             "--eval-env-kwargs", "n_beads:12", "--hyperparams", *TINY["ppo"], "--eval-freq", "64",
             "--eval-episodes", "1", "--save-freq", "64"]
    assert main(["--seeds", "0", "1", "--out", str(tmp_path), "--name", "tiny", "--jobs", "1", *flags]) == 0
    runs = [tmp_path / "tiny" / f"seed_{s}" / "ppo" / RUN for s in (0, 1)]
    whole = (runs[0] / "evaluations.json").read_text()
    subprocess.run([sys.executable, str(ROOT / "scripts" / "keep_runs.py"), str(tmp_path / "tiny"),
                    str(tmp_path / "whole")], cwd=ROOT, check=True, capture_output=True)
    assert sorted(p.name for p in (tmp_path / "whole" / "seed_0" / "ppo" / RUN).glob("rl_model_*")) == [
        "rl_model_192_steps.zip", "rl_model_vecnormalize_192_steps.pkl"]  # a finished run keeps its last checkpoint
    for late in runs[0].glob("rl_model_*192_steps*"):  # seed 0 as if stopped after its 128-step checkpoint
        late.unlink()
    for checkpoint in runs[1].glob("rl_model_*"):  # seed 1 as if stopped before its first checkpoint
        checkpoint.unlink()
    assert run_progress(runs[0])[1:] == (128, runs[0] / "rl_model_128_steps.zip")
    # it goes on from the copy scripts/keep_runs.py makes (as in another clone), which keeps the last checkpoint
    subprocess.run([sys.executable, str(ROOT / "scripts" / "keep_runs.py"), str(tmp_path / "tiny"),
                    str(tmp_path / "kept" / "tiny")], cwd=ROOT, check=True, capture_output=True)
    kept = [tmp_path / "kept" / "tiny" / f"seed_{s}" / "ppo" / RUN for s in (0, 1)]
    assert sorted(p.name for p in kept[0].glob("rl_model_*")) == ["rl_model_128_steps.zip",
                                                                  "rl_model_vecnormalize_128_steps.pkl"]
    assert not list(kept[1].glob("rl_model_*")) and (kept[1] / "best_model.zip").is_file()
    assert (kept[0] / "evaluations.npz").is_file()  # the Zoo's record: a resumed run knows its best so far
    runs = kept
    assert main(["--seeds", "0", "1", "--out", str(tmp_path / "kept"), "--name", "tiny", "--jobs", "1", *flags]) == 0
    assert [run_progress(run)[:2] for run in runs] == [(192, 192), (192, 192)]
    record = json.loads((runs[0] / "evaluations.json").read_text())
    assert [e["timesteps"] for e in record["evaluations"]] == [64, 128, 192]  # the first two kept, the last again
    assert record["evaluations"][:2] == json.loads(whole)["evaluations"][:2]
    import yaml

    resumed = yaml.unsafe_load((runs[0] / "TetherReelResidual-v1" / "args.yml").read_text())
    assert resumed["eval_env_kwargs"] == {"n_beads": 12} and resumed["env_kwargs"] == {"n_beads": 10}
    assert kept[1].is_dir() and not kept[1].with_name("TetherReelResidual-v1_2").exists()
    # the better seed on the validation scenarios ships, flown as it was evaluated
    ship = [sys.executable, str(ROOT / "scripts" / "ship_model.py"), str(tmp_path / "kept" / "tiny"),
            str(tmp_path / "models" / "tiny"), "--first", "2", "--jobs", "1"]
    assert subprocess.run([*ship, "--scenarios", "test"], cwd=ROOT, capture_output=True).returncode != 0
    subprocess.run(ship, cwd=ROOT, check=True, capture_output=True)
    config = json.loads((tmp_path / "models" / "tiny.config.json").read_text())
    means = {int(s): v for s, v in config["chosen_on"]["objective_J_mean"].items()}
    assert set(means) == {0, 1} and config["seed"] == min(means, key=means.get)
    assert config["eval_env_kwargs"] == {"n_beads": 12} and config["env_kwargs"] == {"n_beads": 10}
    from agents.train import git_revision

    assert config["git_revision"] == git_revision() and config["trained_agent"] is None
    assert config["command"].startswith("python train.py --algo ppo -n 192 ")
    assert f" --seed {config['seed']} -f {tmp_path}" in config["command"]
    # seed 0 went on from its checkpoint; seed 1, stopped before its first, started again
    assert config["resumed_from"] == {0: "rl_model_128_steps.zip", 1: None}[config["seed"]]
    resumes = {0: ["rl_model_128_steps.zip"], 1: []}[config["seed"]]  # each with its own command
    assert [r["checkpoint"] for r in config["resumes"]] == resumes
    assert all(r["command"].startswith("python train.py --resume ") for r in config["resumes"])
    from agents.evaluate import evaluate

    shipped = evaluate(str(tmp_path / "models" / "tiny.zip"), "validation", first=2)
    assert shipped["env_kwargs"]["n_beads"] == 12
    assert shipped["summary"]["objective_J"]["mean"] == pytest.approx(means[config["seed"]], rel=1e-12)


def test_a_run_records_its_command_and_revision_and_a_resume_adds_to_the_record(tmp_path):
    from agents.train import PROVENANCE, git_revision, write_provenance

    (tmp_path / "command.txt").write_text("python train.py --algo ppo -i old.zip\n")
    write_provenance(tmp_path, None, "old.zip")
    first = json.loads((tmp_path / PROVENANCE).read_text())
    assert first == {"command": "python train.py --algo ppo -i old.zip", "git_revision": git_revision(),
                     "trained_agent": "old.zip", "resumed_from": None}
    assert re.fullmatch(r"[0-9a-f]{40}(-dirty)?", first["git_revision"])
    for steps in (64, 128):
        (tmp_path / "command.txt").write_text(f"python train.py --resume rl_model_{steps}_steps.zip\n")
        write_provenance(tmp_path, tmp_path / f"rl_model_{steps}_steps.zip", None)
    record = json.loads((tmp_path / PROVENANCE).read_text())
    assert record["command"] == first["command"] and record["resumed_from"] == "rl_model_64_steps.zip"
    assert [r["checkpoint"] for r in record["resumes"]] == ["rl_model_64_steps.zip", "rl_model_128_steps.zip"]


def test_a_run_records_its_command_quoted_as_the_shell_needs(tmp_path, monkeypatch):
    from agents.train import PROVENANCE, experiment

    manager = experiment("ppo", log_folder=tmp_path)
    argv = ["python", "train.py", "--env-kwargs", "observation:'privileged'", "-f", str(tmp_path)]
    monkeypatch.setattr(sys, "orig_argv", argv)
    folder = Path(manager.params_path)
    folder.mkdir(parents=True)
    manager._save_config({})
    command = (folder / "command.txt").read_text()
    assert shlex.split(command) == argv  # the Zoo's own joined them with spaces, and the quotes were lost
    assert json.loads((folder / PROVENANCE).read_text())["command"] == command


def test_a_shipped_command_reads_as_typed_in_the_repository(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "scripts"))
    from ship_model import portable_command

    typed = portable_command(f"/usr/bin/python3 {ROOT}/train.py --algo ppo --seed 3 -f {ROOT}/logs/seeds/s/seed_3",
                             root=ROOT)
    assert typed == "python train.py --algo ppo --seed 3 -f logs/seeds/s/seed_3"
    # a Zoo string value keeps the quotes the shell would otherwise strip
    argv = [sys.executable, f"{ROOT}/train.py", "--env-kwargs", "observation:'privileged'", "-f", f"{ROOT}/logs"]
    typed = portable_command(shlex.join(argv), root=ROOT)
    assert shlex.split(typed) == ["python", "train.py", "--env-kwargs", "observation:'privileged'", "-f", "logs"]


def test_a_seed_stopped_by_a_signal_ends_the_command_with_status_130_and_says_it_resumes(tmp_path, monkeypatch,
                                                                                         capsys):
    from agents import seeds

    def stopped_run(cmd, **kwargs):  # train.py's exit after Ctrl-C or SIGTERM, its checkpoint written
        return subprocess.CompletedProcess(cmd, 130, stdout="", stderr="stopped at 64 steps; checkpoint ...\n")

    monkeypatch.setattr(seeds.subprocess, "run", stopped_run)
    (tmp_path / "seed_0").mkdir()
    with pytest.raises(seeds.SeedStopped, match="the same command goes on from it"):
        seeds.train_seed(["--algo", "ppo"], 0, str(tmp_path / "seed_0"))
    assert seeds.main(["--seeds", "0", "--out", str(tmp_path), "--name", "s", "--jobs", "1", "--algo", "ppo"]) == 130
    assert "seed 0 stopped with a checkpoint" in capsys.readouterr().err
    assert not (tmp_path / "s" / "seeds.json").exists()  # nothing aggregated from a stopped seed


def test_each_run_is_given_its_threads_on_a_first_start_and_on_a_resume(tmp_path, monkeypatch):
    from agents import seeds

    calls = []

    def stopped_run(cmd, **kwargs):
        calls.append((cmd, kwargs["env"]["NUMBA_NUM_THREADS"]))
        return subprocess.CompletedProcess(cmd, 130, stdout="", stderr="")

    monkeypatch.setattr(seeds.subprocess, "run", stopped_run)
    folder = tmp_path / "seed_0"
    folder.mkdir()
    with pytest.raises(seeds.SeedStopped):
        seeds.train_seed(["--algo", "ppo"], 0, str(folder), threads=3)
    (folder / "ppo" / "E_1" / "E").mkdir(parents=True)
    (folder / "ppo" / "E_1" / "E" / "config.yml").write_text("")
    monkeypatch.setattr(seeds, "run_progress", lambda run: (192, 64, run / "rl_model_64_steps.zip"))
    with pytest.raises(seeds.SeedStopped):
        seeds.train_seed(["--algo", "ppo"], 0, str(folder), threads=3)
    assert "--resume" in calls[1][0]
    for cmd, numba_threads in calls:
        assert cmd[cmd.index("--num-threads") + 1] == "3" and numba_threads == "3"
    for bad in (["--threads", "0"], ["--num-threads", "2"]):
        with pytest.raises(SystemExit, match="threads"):
            seeds.main(["--seeds", "0", "--out", str(tmp_path), *bad, "--algo", "ppo"])


def test_a_run_s_steps_are_its_command_line_s_before_its_hyperparameters(tmp_path):
    import yaml

    from agents.train import run_steps

    (tmp_path / "config.yml").write_text(yaml.dump({"n_timesteps": 50000}))
    (tmp_path / "args.yml").write_text(yaml.dump({"n_timesteps": 192}))
    assert run_steps(tmp_path) == 192  # -n 192 over the file's 50000: what --resume without -n goes on to
    (tmp_path / "args.yml").write_text(yaml.dump({"n_timesteps": -1}))
    assert run_steps(tmp_path) == 50000


def test_a_resume_goes_on_without_an_evaluation_record_cut_to_nothing_by_a_stop(tmp_path):
    """A stop while the Zoo writes ``evaluations.npz`` can leave it empty; the resume starts the record afresh."""
    from types import SimpleNamespace

    from agents.train import keep_evaluations

    record = tmp_path / "evaluations.npz"
    record.write_bytes(b"")
    callback = SimpleNamespace(evaluations_timesteps=[], evaluations_results=[], evaluations_length=[])
    keep_evaluations(callback, record, 1000)
    assert callback.evaluations_timesteps == [] and callback.evaluations_results == []
