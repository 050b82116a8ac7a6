"""The batched envs (tether_env.vector, tether_env.sb3) against the libraries' own vector envs on the same envs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tether_env as te
from tether_env.registration import ENV_IDS
from tether_env.simulate import Deployment, advance_many
from tether_env.vector import TetherReelVectorEnv


def policy(obs: np.ndarray) -> np.ndarray:
    """A fixed deterministic policy of the observation, so that both vector envs see the same actions."""
    return np.tanh(3.0 * obs[:, :1] - 4.0 * obs[:, 1:2] + 0.5 * obs[:, 2:3]).astype(np.float32)


def assert_same_info(batched: dict, reference: dict) -> None:
    assert batched.keys() == reference.keys()
    for key, value in reference.items():
        if isinstance(value, dict):
            assert_same_info(batched[key], value)
        elif isinstance(value, np.ndarray) and value.dtype == object:  # final observations: arrays or None
            assert len(batched[key]) == len(value)
            for got, want in zip(batched[key], value, strict=True):
                np.testing.assert_array_equal(got, want, err_msg=key)
        else:
            np.testing.assert_array_equal(batched[key], value, err_msg=key)


def fly_both(env_id: str, num_envs: int, episodes: int, autoreset_mode=gym.vector.AutoresetMode.NEXT_STEP, **kwargs):
    """Step the batch and SyncVectorEnv side by side until ``episodes`` have ended; the metrics of each."""
    batch = gym.make_vec(env_id, num_envs=num_envs, autoreset_mode=autoreset_mode, **kwargs)
    assert isinstance(batch.unwrapped, TetherReelVectorEnv)
    sync = gym.vector.SyncVectorEnv(
        [lambda: gym.make(env_id, **kwargs) for _ in range(num_envs)], autoreset_mode=autoreset_mode
    )
    obs, info = batch.reset(seed=11)
    obs_ref, info_ref = sync.reset(seed=11)
    np.testing.assert_array_equal(obs, obs_ref)
    assert_same_info(info, info_ref)
    metrics = []
    while len(metrics) < episodes:
        action = policy(obs)
        obs, reward, terminated, truncated, info = batch.step(action)
        obs_ref, reward_ref, terminated_ref, truncated_ref, info_ref = sync.step(action)
        pairs = ((obs, obs_ref), (reward, reward_ref), (terminated, terminated_ref), (truncated, truncated_ref))
        for got, want in pairs:
            np.testing.assert_array_equal(got, want)
        assert_same_info(info, info_ref)
        if not (terminated | truncated).any():
            continue
        ended = info.get("final_info", info)["metrics"]  # a dict of arrays over the sub-envs
        for i in np.flatnonzero(terminated | truncated):
            metrics.append({key: values[i] for key, values in ended.items()})
    batch.close()
    sync.close()
    return metrics


@pytest.mark.slow
def test_200_random_scenarios_fly_the_same_to_the_last_bit_in_the_batch_and_alone():
    metrics = fly_both("TetherReelRandom-v1", 8, 200, n_beads=25)
    assert len(metrics) >= 200
    assert all(np.isfinite(m["objective_J"]) for m in metrics)
    assert len({m["max_tension_lbf"] for m in metrics}) > 150  # 200 different scenarios, not one


@pytest.mark.parametrize("env_id", ["TetherReelResidualRandom-v1", "TetherReelRate-v1"])
def test_each_interface_steps_the_same_in_the_batch(env_id):
    assert len(fly_both(env_id, 3, 4, n_beads=25)) >= 4


def test_the_same_step_autoreset_mode_matches_the_library():
    assert len(fly_both("TetherReelRandom-v1", 3, 4, gym.vector.AutoresetMode.SAME_STEP, n_beads=25)) >= 4


def test_every_id_makes_a_batch_with_the_single_env_spaces():
    for env_id in ENV_IDS:
        batch = gym.make_vec(env_id, num_envs=2, n_beads=25)
        single = gym.make(env_id, n_beads=25)
        assert batch.single_observation_space == single.observation_space
        assert batch.single_action_space == single.action_space
        assert batch.observation_space.shape == (2, *single.observation_space.shape)
        batch.close()


@pytest.mark.parametrize("num_envs", [0, -1, 2.5, True, "4"])
def test_a_bad_number_of_envs_is_a_clear_error(num_envs):
    with pytest.raises(ValueError, match="num_envs"):
        TetherReelVectorEnv(num_envs)


def test_actions_of_the_wrong_shape_are_a_clear_error():
    batch = TetherReelVectorEnv(3, n_beads=25)
    batch.reset(seed=0)
    with pytest.raises(ValueError, match="actions"):
        batch.step(np.zeros((2, 1), dtype=np.float32))


def test_deployments_advanced_together_match_each_advanced_alone():
    scenarios = te.ScenarioRanges().draw(5, 7, te.Scenario(n_beads=12))
    durations = [0.05, 3.0, 7.5, 12.0, 300.0]  # records fill and grow past 1024 rows (5.12 s)
    alone = [Deployment(s, "lrm") for s in scenarios]
    statuses = [d.advance(t, stop_at_lock=True) for d, t in zip(alone, durations, strict=True)]
    together = [Deployment(s, "lrm") for s in scenarios]
    assert advance_many(together, durations, stop_at_lock=True) == statuses
    for a, b in zip(alone, together, strict=True):
        np.testing.assert_array_equal(a.pos, b.pos)
        np.testing.assert_array_equal(a.sc, b.sc)
        np.testing.assert_array_equal(a.result().element_tension_lbf, b.result().element_tension_lbf)


def step_both(batch, dummy, episodes: int) -> tuple[list, np.ndarray]:
    """Step an SB3 batch and DummyVecEnv side by side until ``episodes`` have ended; the last infos and dones."""
    obs, obs_ref = batch.reset(), dummy.reset()
    np.testing.assert_array_equal(obs, obs_ref)
    ended = 0
    while ended < episodes:
        action = policy(obs)
        obs, reward, done, info = batch.step(action)
        obs_ref, reward_ref, done_ref, info_ref = dummy.step(action)
        np.testing.assert_array_equal(obs, obs_ref)
        np.testing.assert_array_equal(reward, reward_ref)
        np.testing.assert_array_equal(done, done_ref)
        for got, want in zip(info, info_ref, strict=True):
            assert got.keys() == want.keys()
            if "terminal_observation" in want:
                np.testing.assert_array_equal(got["terminal_observation"], want["terminal_observation"])
                assert got["metrics"] == want["metrics"]
        ended += int(done.sum())
    return info, done


def test_the_sb3_batch_matches_dummy_vec_env():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import DummyVecEnv

    from tether_env.sb3 import TetherReelVecEnv

    batch = TetherReelVecEnv.from_id("TetherReelResidualRandom-v1", 3, n_beads=25)
    dummy = DummyVecEnv([lambda: gym.make("TetherReelResidualRandom-v1", n_beads=25) for _ in range(3)])
    batch.seed(5)
    dummy.seed(5)
    step_both(batch, dummy, episodes=6)
    with pytest.raises(ValueError, match="env_id"):
        TetherReelVecEnv.from_id("CartPole-v1")


def test_a_nominal_flight_flown_in_pieces_lands_where_it_lands_whole():
    from tether_env.simulate import clear_nominal_cache, nominal_flight, nominal_impact_ft

    scenario = te.Scenario(n_beads=12, drop_speed_fps=611.0)
    clear_nominal_cache()
    whole = nominal_impact_ft(scenario)
    clear_nominal_cache()
    flight = nominal_flight(scenario)
    assert flight is not None and nominal_flight(scenario) is flight  # one flight per scenario
    for _ in range(7):
        advance_many([flight], [3.0])
    assert nominal_impact_ft(scenario) == whole
    assert nominal_flight(scenario) is None  # landed and cached


def test_train_py_envs_with_the_log_reward_match_dummy_vec_env(tmp_path):
    pytest.importorskip("rl_zoo3")
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.train import experiment
    from tether_env.sb3 import TetherReelVecEnv
    from tether_env.wrappers import LogObjectiveReward

    kwargs = {"n_beads": 25, "observation": "privileged"}
    manager = experiment("ppo", "TetherReelResidualRandom-v1", log_folder=tmp_path, env_kwargs=kwargs,
                         hyperparams={"n_envs": 3}, seed=4)
    model, _ = manager.setup_experiment()
    batch = model.get_vec_normalize_env().venv  # the Zoo's envs, under its VecNormalize
    assert isinstance(batch, TetherReelVecEnv)
    dummy = DummyVecEnv([lambda: Monitor(LogObjectiveReward(gym.make("TetherReelResidualRandom-v1", **kwargs)))] * 3)
    dummy.seed(4)
    batch.seed(4)
    info, done = step_both(batch, dummy, episodes=4)
    assert all("episode" in i for i, d in zip(info, done, strict=True) if d)  # the Monitor outside the batch


def test_a_wrapper_that_changes_the_action_is_caught():
    from tether_env.sb3 import TetherReelVecEnv
    from tether_env.vector import batchable_env

    class Halved(gym.ActionWrapper):
        def action(self, action):
            return 0.5 * action

    batch = TetherReelVecEnv([lambda: Halved(batchable_env(n_beads=25))] * 2)
    batch.reset()
    with pytest.raises(RuntimeError, match="changed the action"):
        batch.step(np.full((2, 1), 0.8, dtype=np.float32))
    with pytest.raises(ValueError, match="batchable_env"):
        TetherReelVecEnv([lambda: te.env.TetherReelEnv(n_beads=25)])
    TetherReelVecEnv([lambda: gym.make("TetherReel-v1", n_beads=25)])  # gym.make builds a batchable env


def test_a_batch_with_a_coarse_tail_matches_the_single_envs_with_it():
    assert len(fly_both("TetherReelResidualRandom-v1", 3, 4, n_beads=25, tail_beads=6)) >= 4
