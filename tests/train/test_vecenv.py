"""The rsl-rl adapter against rsl-rl's VecEnv contract, on the real environment."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.presets import load_training_preset
from warehouse_mj_train.vecenv import NavVecEnv

SMALL = EnvConfig(layout_preset="small", layout_seeds=(3,), density="high", threads=1)


@pytest.fixture
def vecenv():
    env = NavVecEnv(WarehouseNavBatch(SMALL.replace(timeout_base_s=1.0, timeout_speed_fraction=100.0), 4))
    yield env
    env.close()


def test_the_adapter_keeps_rsl_rl_s_contract(vecenv):
    assert isinstance(vecenv, VecEnv)
    assert vecenv.num_envs == 4 and vecenv.num_actions == 2
    obs = vecenv.get_observations()
    assert isinstance(obs, TensorDict) and obs.batch_size == torch.Size([4])
    assert obs["scan"].shape == (4, 3, 360) and obs["proprio"].shape == (4, 4)
    assert obs["scan"].dtype == obs["proprio"].dtype == torch.float32
    assert 10 <= vecenv.max_episode_length <= 13  # 1 s timeouts plus a route term of ~0.1 s, at 10 Hz
    with pytest.raises(RuntimeError, match="init_at_random_ep_len"):
        vecenv.episode_length_buf = torch.zeros(4)
    saw_time_out = False
    for _ in range(15):  # 1 s timeouts: every episode ends by timeout or collision
        raw = torch.randn(4, 2) * 3.0
        obs, rewards, dones, extras = vecenv.step(raw)
        assert rewards.shape == dones.shape == (4,) and rewards.dtype == torch.float32
        assert set(obs.keys()) == {"scan", "proprio"}
        assert extras["time_outs"].dtype == torch.bool and extras["near_miss_penalty"].shape == (4,)
        assert not (extras["time_outs"] & extras["faults"]).any()
        if extras["time_outs"].any():
            saw_time_out = True
            assert dones[extras["time_outs"]].all()
        if "episodes" in extras:
            assert len(extras["finished_success"]) == len(extras["episodes"])
            assert set(extras["log"]) >= {"Episode/success", "Episode/collision", "Episode/near_misses"}
            final = extras["final_observations"]
            done = torch.nonzero(dones).squeeze(-1)
            running = torch.nonzero(~dones).squeeze(-1)
            assert torch.equal(final["scan"][running], obs["scan"][running])
            assert not torch.equal(final["scan"][done], obs["scan"][done])  # the last view, not the new episode's
        else:
            assert "log" not in extras  # a key with no values would log NaN
    assert saw_time_out


def test_the_near_miss_penalty_belongs_to_the_step_whose_action_caused_it():
    """P_t is the monitor's penalty of the scan *after* action a_t (at an episode's end: its last scan, before the
    reset), and NearMissPPO stores it with (s_t, a_t). The expectation comes from a twin batch without auto-reset,
    stepped with the same commands, and a fresh monitor fed with the twin's post-step state."""
    from rsl_rl.models import MLPModel
    from rsl_rl.storage import RolloutStorage

    from warehouse_mj.nearmiss import NearMissMonitor
    from warehouse_mj_train.ppo import NearMissPPO

    n, steps = 4, 14
    config = SMALL.replace(timeout_base_s=1.0, timeout_speed_fraction=100.0)
    env = NavVecEnv(WarehouseNavBatch(config, n))
    twin = WarehouseNavBatch(config, n, auto_reset=False)
    twin.reset()
    monitor = NearMissMonitor(twin.near_miss_config, twin.robot, n, twin.control_period_s)
    obs = env.get_observations()
    torch.manual_seed(0)
    groups = {"actor": ["proprio"], "critic": ["proprio"]}
    actor = MLPModel(obs, groups, "actor", 2, hidden_dims=[8], distribution_cfg={"class_name": "GaussianDistribution"})
    critic = MLPModel(obs, groups, "critic", 1, hidden_dims=[8])
    alg = NearMissPPO(actor, critic, RolloutStorage("rl", n, steps, obs, [2], "cpu"), near_miss_mode="step")
    expected, acted = [], []
    try:
        with torch.inference_mode():
            for _ in range(steps):
                actions = alg.act(obs)
                actions[:, 0] = 3.0  # full speed ahead: close calls, then collisions, within the 1 s episodes
                alg.transition.actions = actions.clone()
                acted.append(actions.clone())
                obs, rewards, dones, extras = env.step(actions)
                twin.step(env.squash(actions).numpy().astype(np.float64))
                state = twin.state()  # after a_t, and never reset: at an end, the episode's last scan
                expected.append(monitor.update(state.ranges_m, state.speed_mps, state.yaw_rate_radps).penalty)
                np.testing.assert_allclose(extras["near_miss_penalty"].numpy(), expected[-1], rtol=1e-6, atol=1e-7)
                alg.process_env_step(obs, rewards, dones, extras)
                if dones.any():
                    ended = dones.numpy()
                    # what the new episode's first scan would give instead: the test can tell the two apart
                    after = env.env.state()
                    fresh = NearMissMonitor(twin.near_miss_config, twin.robot, n, twin.control_period_s)
                    reset_penalty = fresh.update(after.ranges_m, after.speed_mps, after.yaw_rate_radps).penalty
                    assert np.abs(expected[-1][ended] - reset_penalty[ended]).max() > 0.1
                    break
    finally:
        env.close()
        twin.close()
    assert dones.any(), "no episode ended"
    count = len(expected)
    recorded = alg.penalties[:count, :, 0].numpy()
    np.testing.assert_allclose(recorded, np.array(expected), rtol=1e-6, atol=1e-7)
    torch.testing.assert_close(alg.storage.actions[:count], torch.stack(acted))  # stored beside the action a_t
    assert not alg.penalties[count:].any()
    # P moves from step to step (the action's effect shows), so a shift by one step would be seen
    assert np.abs(np.diff(recorded, axis=0)).max() > 0.05


def test_squashing_maps_any_raw_action_into_the_robot_s_box(vecenv):
    raw = torch.tensor([[-50.0, -50.0], [0.0, 0.0], [50.0, 50.0]])
    commands = vecenv.squash(raw).numpy()
    low, high = vecenv.env.action_low, vecenv.env.action_high
    assert np.all(commands >= low - 1e-6) and np.all(commands <= high + 1e-6)
    np.testing.assert_allclose(commands[1], (low + high) / 2, atol=1e-6)


def test_rsl_rl_s_own_runner_trains_on_the_adapter(tmp_path):
    """One iteration of OnPolicyRunner (no log dir: it saves nothing) with NearMissPPO and ScanModel."""
    settings = load_training_preset("near_miss", envs=4)
    cfg = run_settings.rsl_rl_config(settings)
    cfg["num_steps_per_env"] = 4
    cfg["algorithm"]["num_mini_batches"] = 2
    env = NavVecEnv(WarehouseNavBatch(SMALL, 4))
    try:
        runner = OnPolicyRunner(env, cfg, log_dir=None, device="cpu")
        runner.learn(1)
        assert runner.alg.near_miss_lambda == pytest.approx(0.05)  # lambda_min: no success yet
        with pytest.raises(RuntimeError, match="init_at_random_ep_len"):
            runner.learn(1, init_at_random_ep_len=True)
    finally:
        env.close()
