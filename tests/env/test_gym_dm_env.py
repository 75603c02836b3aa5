"""WarehouseNav-v0 (Gymnasium) and the dm_env adapter: API checks and identical episodes."""

from __future__ import annotations

import dm_env
import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from warehouse_mj.env import ENV_ID, WarehouseNavBatch, WarehouseNavEnv
from warehouse_mj.env.dm_env_adapter import WarehouseNavDmEnv


@pytest.mark.filterwarnings("ignore:.*(symmetric and normalized|infinity):UserWarning")
def test_gymnasium_make_and_env_checker(small_config):
    env = gymnasium.make(ENV_ID, config=small_config)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=5)
    assert env.observation_space.contains(obs)
    obs, reward, *_ = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs) and isinstance(reward, float)
    env.close()


def test_make_by_module_path(small_config):
    """``module:id`` imports the module and makes the registered environment with the caller's config."""
    env = gymnasium.make("warehouse_mj.env:WarehouseNav-v0", config=small_config)
    direct = WarehouseNavEnv(small_config)
    try:
        assert env.spec.id == ENV_ID
        assert isinstance(env.unwrapped, WarehouseNavEnv)
        assert env.unwrapped.config == small_config  # the caller's config reached the environment
        obs, info = env.reset(seed=0)
        expected, expected_info = direct.reset(seed=0)
        assert info == expected_info
        for group in ("scan", "proprio"):
            np.testing.assert_array_equal(obs[group], expected[group])
        action = np.array([0.8, 0.3], dtype=np.float32)
        obs, reward, terminated, truncated, _ = env.step(action)
        expected, expected_reward, *ends, _ = direct.step(action)
        np.testing.assert_array_equal(obs["proprio"], expected["proprio"])
        assert reward == expected_reward and [terminated, truncated] == ends
    finally:
        env.close()
        direct.close()


def test_reset_with_a_seed_repeats_the_episode(small_config):
    env = WarehouseNavEnv(small_config)
    first, _ = env.reset(seed=3)
    trace = [env.step(np.array([0.6, 0.2]))[0]["proprio"] for _ in range(10)]
    again, _ = env.reset(seed=3)
    trace2 = [env.step(np.array([0.6, 0.2]))[0]["proprio"] for _ in range(10)]
    np.testing.assert_array_equal(first["scan"], again["scan"])
    np.testing.assert_array_equal(np.array(trace), np.array(trace2))
    other, _ = env.reset(seed=4)
    assert not np.array_equal(first["scan"], other["scan"])


def test_gym_dm_env_and_batch_give_the_same_episode(small_config):
    gym_env = WarehouseNavEnv(small_config)
    dm = WarehouseNavDmEnv(small_config)
    batch = WarehouseNavBatch(small_config, num_envs=2, auto_reset=False)
    obs_g, _ = gym_env.reset()
    ts = dm.reset()
    batch.reset()
    assert ts.step_type == dm_env.StepType.FIRST
    np.testing.assert_array_equal(obs_g["scan"], ts.observation["scan"])
    np.testing.assert_array_equal(obs_g["scan"], batch.scan_history.stack()[0])
    for k in range(25):
        action = np.array([0.9, 0.5 * np.cos(0.3 * k)], dtype=np.float32)
        obs_g, reward_g, terminated, truncated, _ = gym_env.step(action)
        ts = dm.step(action)
        obs_b, reward_b, *_ = batch.step(np.stack([action, action]))
        np.testing.assert_array_equal(obs_g["proprio"], ts.observation["proprio"])
        np.testing.assert_array_equal(obs_g["proprio"], obs_b["proprio"][0])
        assert reward_g == ts.reward == reward_b[0]
        if terminated or truncated:
            assert ts.step_type == dm_env.StepType.LAST
            assert ts.discount == (0.0 if terminated else 1.0)
            break


def test_dm_env_specs(small_config):
    env = WarehouseNavDmEnv(small_config)
    ts = env.reset()
    specs = env.observation_spec()
    for key, spec in specs.items():
        spec.validate(ts.observation[key])
    env.action_spec().validate(np.array([0.5, 0.0], dtype=np.float32))
    ts = env.step(np.array([0.5, 0.0], dtype=np.float32))
    assert ts.step_type == dm_env.StepType.MID and ts.discount == 1.0
