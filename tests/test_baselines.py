"""The paper's laws (and the tapered rate limit) as policies, and the one evaluation loop."""

import json

import gymnasium as gym
import numpy as np
import pytest

import tether_env as te
from agents.baselines import LawPolicy, LLMPolicy, LRMPolicy, NoBrakePolicy, NoCommandPolicy, TaperPolicy
from agents.evaluate import evaluate, main, make_policy
from tether_env.env import SENSOR_SCALES
from tether_env.metrics import METRIC_KEYS

SMALL = {"n_beads": 10}


def observation(payout_ft: float, rate_fps: float) -> np.ndarray:
    obs = np.zeros(6, dtype=np.float32)
    obs[0] = payout_ft / SENSOR_SCALES["payout"]
    obs[1] = rate_fps / SENSOR_SCALES["payout_rate"]
    return obs


def test_predict_has_sb3_signature_single_and_batched():
    policy = LRMPolicy()
    action, state = policy.predict(observation(500.0, 30.0), state=None, episode_start=None, deterministic=True)
    assert action.shape == (1,) and action.dtype == np.float32 and state is None
    batch = np.stack([observation(500.0, 30.0), observation(500.0, 60.0)])
    actions, _ = policy.predict(batch)
    assert actions.shape == (2, 1)
    assert actions[0, 0] == pytest.approx(action[0])
    assert NoCommandPolicy().predict(batch)[0].tolist() == [[-1.0], [-1.0]]


@pytest.mark.parametrize(
    ("policy", "payout", "rate", "force"),
    [
        (LRMPolicy(), 500.0, 30.0, 1.0),
        (LRMPolicy(), 500.0, 43.0, 1697.26 * 0.38**2 + 1.0),
        (LLMPolicy(), 600.0, 100.0, 0.2511 * (600.0 - 314.83) + 1.0),
        (LLMPolicy(), 200.0, 100.0, 1.0),
        (NoBrakePolicy(), 600.0, 100.0, 0.0),
        (TaperPolicy(r1=60.0, r2=250.0), 990.0, 60.0, 1697.26 * (60.0 - np.sqrt(1200.0 + 1.0)) ** 2 + 1.0),
    ],
)
def test_brake_mode_commands_the_law_force(policy, payout, rate, force):
    action, _ = policy.predict(observation(payout, rate))
    # the observation is float32: the rate is known to about 1e-5 ft/s
    assert action[0] == pytest.approx(np.clip(2.0 * force / 1000.0 - 1.0, -1.0, 1.0), abs=1e-4)


def test_rate_mode_commands_the_rate_limit():
    env = gym.make("TetherReel-v0", action="rate", **SMALL)
    assert LRMPolicy(env=env).predict(observation(300.0, 10.0))[0][0] == pytest.approx(2 * 42.62 / 500 - 1, rel=1e-6)
    taper = TaperPolicy(r1=60.0, r2=250.0, env=env)
    assert taper.predict(observation(100.0, 10.0))[0][0] == pytest.approx(2 * 250.0 / 500 - 1, rel=1e-6)
    v_ref = np.sqrt(2 * 60.0 * 50.0 + 1.0)
    assert taper.predict(observation(950.0, 10.0))[0][0] == pytest.approx(2 * v_ref / 500 - 1, rel=1e-5)
    assert NoBrakePolicy(env=env).predict(observation(100.0, 10.0))[0][0] == 1.0
    with pytest.raises(ValueError, match="rate"):
        LLMPolicy(env=env)


def test_designed_policies_load_saved_designs_by_name():
    policy = LLMPolicy.designed("design_point")
    assert policy.law == te.load_design("llm", "design_point")
    assert TaperPolicy.designed("design_point").law.name == "taper"
    with pytest.raises(ValueError, match="no saved designs"):
        NoBrakePolicy.designed("design_point")


def test_a_law_at_the_control_rate_differs_from_the_passive_law():
    """The LRM's very high gain acts inside the physics step; at 0.1 s it cannot."""
    passive = evaluate("lrm", episodes=1, passive=True, env_kwargs={"n_beads": 20})
    sampled = evaluate("lrm", episodes=1, env_kwargs={"n_beads": 20})
    j_passive = passive["summary"]["objective_J"]["mean"]
    j_sampled = sampled["summary"]["objective_J"]["mean"]
    assert j_sampled > 2.0 * j_passive
    direct = te.simulate("lrm", te.Scenario(n_beads=20)).metrics["objective_J"]
    assert j_passive == pytest.approx(direct, rel=1e-9)


def test_every_policy_meets_the_same_scenarios():
    a = evaluate("none", "TetherReelRandom-v0", episodes=3, seed=7, env_kwargs=SMALL)
    b = evaluate("llm:distribution", "TetherReelRandom-v0", episodes=3, seed=7, env_kwargs=SMALL)
    assert [e["scenario"] for e in a["episodes"]] == [e["scenario"] for e in b["episodes"]]
    assert len({e["scenario"]["drop_speed_fps"] for e in a["episodes"]}) == 3


def test_command_line_writes_episodes_and_summary(tmp_path, capsys):
    path = tmp_path / "eval.json"
    args = ["--policy", "taper:distribution", "--env", "TetherReelRandom-v0", "--episodes", "2", "--seed", "3",
            "--env-kwargs", json.dumps(SMALL), "--json", str(path)]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert "objective_J" in printed and "p90" in printed
    data = json.loads(path.read_text())
    assert len(data["episodes"]) == 2
    for episode in data["episodes"]:
        assert set(episode["metrics"]) == set(METRIC_KEYS)
        assert {"drop_speed_fps", "mass_ratio", "drag_ratio", "tether_stiffness_lbf"} <= set(episode["scenario"])
    summary = data["summary"]["objective_J"]
    values = [e["metrics"]["objective_J"] for e in data["episodes"]]
    assert summary["mean"] == pytest.approx(np.mean(values))
    assert summary["std"] == pytest.approx(np.std(values))
    assert summary["p90"] == pytest.approx(np.percentile(values, 90))
    assert data["summary"]["diverged"] == 0


def test_bad_policy_specifications_are_refused():
    env = gym.make("TetherReel-v0", **SMALL)
    for bad in ("bogus", "llm:nowhere", "missing_model.zip"):
        with pytest.raises(ValueError):
            make_policy(bad, env)
    with pytest.raises(ValueError, match="at least 1"):
        evaluate("none", episodes=0)


def test_a_trained_model_goes_through_the_same_loop(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    env = gym.make("TetherReel-v0", **SMALL)
    model = sb3.PPO("MlpPolicy", env, n_steps=16, batch_size=16, seed=0, device="cpu")
    path = tmp_path / "ppo.zip"
    model.save(path)
    (tmp_path / "ppo.config.json").write_text(json.dumps({"algo": "ppo", "env_kwargs": SMALL}))
    out = evaluate(str(path), episodes=1)
    assert out["env_kwargs"] == SMALL  # the saved env arguments are used
    assert set(out["episodes"][0]["metrics"]) == set(METRIC_KEYS)


def test_law_policy_rejects_bad_modes():
    with pytest.raises(ValueError, match="action"):
        LawPolicy(te.LRM(), action="torque")


def test_taper_mode_policies_command_the_deceleration_relative_to_the_env_taper():
    env = gym.make("TetherReel-v0", action="taper", passive_law="taper:distribution", **SMALL)
    reference = te.load_design("taper", "distribution")
    same = TaperPolicy(reference, env=env)
    assert same.predict(observation(100.0, 10.0))[0][0] == pytest.approx(0.0, abs=1e-7)
    doubled = TaperPolicy(r1=2.0 * reference.r1, r2=reference.r2, env=env)
    assert doubled.predict(observation(100.0, 10.0))[0][0] == pytest.approx(0.5, rel=1e-6)
    assert NoCommandPolicy(env).predict(observation(0.0, 0.0))[0][0] == 0.0
    with pytest.raises(ValueError, match="taper"):
        LRMPolicy(env=env)
