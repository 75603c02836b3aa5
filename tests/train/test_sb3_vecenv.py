"""The Stable-Baselines3 adapter and the DDPG networks against SB3's contracts, on the real environment."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch
from gymnasium import spaces
from stable_baselines3 import DDPG
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import VecEnv
from tensordict import TensorDict

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.observation import ObservationSpec
from warehouse_mj_train.models import ScanModel, squash_actions
from warehouse_mj_train.presets import load_training_preset
from warehouse_mj_train.sb3_models import Sb3ActorExport, ScanFeaturesExtractor, sb3_policy_kwargs
from warehouse_mj_train.sb3_vecenv import NavSb3VecEnv

SMALL = EnvConfig(layout_preset="small", layout_seeds=(3,), density="high", threads=1)


@pytest.fixture
def vecenv():
    env = NavSb3VecEnv(WarehouseNavBatch(SMALL.replace(timeout_base_s=1.0, timeout_speed_fraction=100.0), 4))
    yield env
    env.close()


@pytest.fixture
def network():
    return load_training_preset("ddpg_binary")["network"]


def _model(env: VecEnv, network: dict) -> DDPG:
    return DDPG(
        "MultiInputPolicy", env, buffer_size=64, learning_starts=0, policy_kwargs=sb3_policy_kwargs(network),
        seed=0, device="cpu",
    )  # fmt: skip


def test_the_spaces_are_the_environment_s(vecenv):
    assert isinstance(vecenv, VecEnv) and vecenv.num_envs == 4
    space = vecenv.observation_space
    assert isinstance(space, spaces.Dict) and set(space.spaces) == {"scan", "proprio"}
    scan, proprio = space["scan"], space["proprio"]
    assert scan.shape == (3, 360) and scan.dtype == np.float32 and scan.low.min() == 0.0 and scan.high.max() == 1.0
    assert proprio.shape == (4,) and proprio.dtype == np.float32 and np.isinf(proprio.low).all()
    box = vecenv.action_space
    assert isinstance(box, spaces.Box) and box.dtype == np.float32
    np.testing.assert_allclose(box.low, vecenv.env.action_low, rtol=1e-6)
    np.testing.assert_allclose(box.high, vecenv.env.action_high, rtol=1e-6)
    obs = vecenv.reset()
    assert obs["scan"].shape == (4, 3, 360) and obs["proprio"].shape == (4, 4)
    assert all(space.contains({g: obs[g][i] for g in obs}) for i in range(4))
    assert vecenv.get_attr("render_mode") == [None] * 4 and vecenv.env_is_wrapped(Monitor) == [False] * 4


def test_reset_starts_the_episodes_it_is_told_to(vecenv):
    vecenv.first_episode = 10
    vecenv.reset()
    assert vecenv.env.state().episode_index.tolist() == [10, 11, 12, 13]


def test_finished_episodes_carry_their_terminal_observation_and_truncation_flag(vecenv):
    obs = vecenv.reset()
    rng = np.random.default_rng(0)
    low, high = vecenv.action_space.low, vecenv.action_space.high
    outcomes = set()
    for _ in range(15):  # 1 s timeouts: every episode ends by timeout or collision
        new_obs, rewards, dones, infos = vecenv.step(rng.uniform(low, high, size=(4, 2)))
        assert rewards.shape == dones.shape == (4,) and rewards.dtype == np.float32 and dones.dtype == bool
        assert len(infos) == 4
        for i in range(4):
            if not dones[i]:
                assert infos[i] == {}
                continue
            info = infos[i]
            outcome = info["summary"]["outcome"]
            outcomes.add(outcome)
            assert info["TimeLimit.truncated"] == (outcome in ("timeout", "fault"))
            assert info["is_success"] == (outcome == "success")
            assert info["episode"]["l"] >= 1 and np.isfinite(info["episode"]["r"])
            terminal = info["terminal_observation"]
            assert terminal["scan"].shape == (3, 360) and terminal["proprio"].shape == (4,)
            assert not np.array_equal(terminal["scan"], new_obs["scan"][i])  # the last view, not the new episode's
        obs = new_obs
    assert "timeout" in outcomes
    assert obs["scan"].dtype == np.float32


class _Outcomes(BaseCallback):
    """Records, for every transition SB3 stores, where it went and how its episode ended (None: it goes on)."""

    def __init__(self) -> None:
        super().__init__(verbose=0)
        self.rows: list[tuple[int, int, str | None, dict | None]] = []

    def _on_step(self) -> bool:
        row = self.model.replay_buffer.pos  # SB3 calls back first, then stores the step in this row
        for env, info in enumerate(self.locals["infos"]):
            summary = info.get("summary")
            terminal = info.get("terminal_observation")
            self.rows.append((row, env, summary["outcome"] if summary else None, terminal))
        return True


def test_time_limits_reach_sb3_s_replay_buffer_as_truncations(vecenv):
    """The DDPG trainer's own model (``ddpg.build_model``) on the adapter: a time-out is stored done *and*
    truncated (SB3 bootstraps it from its terminal observation), a collision done and not truncated."""
    from warehouse_mj_train.off_policy import build_model

    settings = load_training_preset("ddpg_binary", envs=4)
    settings["ddpg"].update(buffer_size=400, learning_starts=10_000, batch_size=8)  # random actions, no update
    model = build_model(settings, vecenv)
    outcomes = _Outcomes()
    model.learn(4 * 24, callback=outcomes)  # 24 steps of 1 s episodes: every env ends once at least
    buffer = model.replay_buffer
    ended = [(row, env, outcome, terminal) for row, env, outcome, terminal in outcomes.rows if outcome]
    assert {"timeout", "collision"} <= {outcome for _, _, outcome, _ in ended}
    for row, env, outcome, terminal in ended:
        assert buffer.dones[row, env] == 1.0
        assert buffer.timeouts[row, env] == (1.0 if outcome in ("timeout", "fault") else 0.0), outcome
        for group in ("scan", "proprio"):  # the next observation stored is the episode's last, not the new one's
            np.testing.assert_array_equal(buffer.next_observations[group][row, env], terminal[group])
    running = [(row, env) for row, env, outcome, _ in outcomes.rows if outcome is None]
    assert running and all(buffer.dones[row, env] == 0.0 and buffer.timeouts[row, env] == 0.0 for row, env in running)
    assert buffer.handle_timeout_termination  # SB3 samples done * (1 - timeout): the time-outs bootstrap


class _FaultingBatch:
    """A stand-in NavBatch of two environments: environment 1 faults on the second step."""

    num_envs = 2
    auto_reset = True
    action_low = np.array([0.0, -2.0])
    action_high = np.array([1.5, 2.0])

    robot = SimpleNamespace(lidar_beams=360)
    observation_spec = ObservationSpec()

    def __init__(self) -> None:
        self.steps = 0

    def _obs(self, value: float) -> dict[str, np.ndarray]:
        return {"scan": np.full((2, 3, 360), value, np.float32), "proprio": np.full((2, 4), value, np.float32)}

    def reset(self, episode_indices=None):
        return self._obs(0.5)

    def step(self, actions):
        self.steps += 1
        fault = np.array([False, self.steps == 2])
        info = {"fault": fault, "timeout": np.zeros(2, bool)}
        if fault.any():
            info.update(
                done_ids=np.array([1]),
                final_obs={"scan": np.full((1, 3, 360), np.nan, np.float32), "proprio": np.full((1, 4), np.nan)},
                episodes=[{"outcome": "fault", "near_misses": 0}],
            )
        reward = np.array([0.25, 0.0 if fault[1] else 0.25])
        return self._obs(0.1 * self.steps), reward, np.zeros(2, bool), fault, info

    def close(self) -> None:
        pass


def test_rewards_pass_through_and_a_fault_bootstraps_from_the_pre_step_observation():
    vecenv = NavSb3VecEnv(_FaultingBatch())
    vecenv.reset()
    _, rewards, dones, _ = vecenv.step(np.zeros((2, 2)))
    np.testing.assert_array_equal(rewards, [0.25, 0.25])  # the environment's reward, unscaled
    assert not dones.any()
    _, rewards, dones, infos = vecenv.step(np.zeros((2, 2)))
    assert dones.tolist() == [False, True] and infos[1]["TimeLimit.truncated"]
    terminal = infos[1]["terminal_observation"]  # not the NaN the faulted physics left
    np.testing.assert_allclose(terminal["scan"], 0.1)
    np.testing.assert_allclose(terminal["proprio"], 0.1)
    assert infos[1]["episode"]["r"] == pytest.approx(0.25) and infos[1]["episode"]["l"] == 2


def test_sb3_s_tanh_and_rescaling_are_squash_actions(vecenv, network):
    policy = _model(vecenv, network).policy
    assert isinstance(policy.actor.mu[-1], torch.nn.Tanh)
    low = torch.as_tensor(vecenv.env.action_low, dtype=torch.float32)
    high = torch.as_tensor(vecenv.env.action_high, dtype=torch.float32)
    pre_tanh = torch.linspace(-6.0, 6.0, 60).reshape(30, 2)
    sb3 = policy.unscale_action(torch.tanh(pre_tanh).numpy())
    np.testing.assert_allclose(sb3, squash_actions(pre_tanh, low, high).numpy(), atol=1e-6)


def test_the_export_module_is_sb3_s_deterministic_policy(vecenv, network):
    model = _model(vecenv, network)
    obs = vecenv.reset()
    low = torch.as_tensor(vecenv.env.action_low, dtype=torch.float32)
    high = torch.as_tensor(vecenv.env.action_high, dtype=torch.float32)
    module = Sb3ActorExport(model.actor, low, high)
    with torch.inference_mode():
        ours = module(torch.from_numpy(obs["scan"]), torch.from_numpy(obs["proprio"])).numpy()
    theirs, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(ours, theirs, atol=1e-5)


def test_the_extractor_is_the_ppo_preset_s_encoder(vecenv, network):
    """The same ScanEncoder, layer for layer, as binary.yaml's actor; the MLPs as wide as its hidden_dims."""
    binary = load_training_preset("binary")["actor"]
    ppo = ScanModel(
        TensorDict({"scan": torch.zeros(1, 3, 360), "proprio": torch.zeros(1, 4)}, batch_size=[1]),
        {"actor": ["scan", "proprio"]}, "actor", 2,
        **{k: v for k, v in binary.items() if k not in ("class_name", "distribution_cfg")},
    )  # fmt: skip
    policy = _model(vecenv, network).policy
    extractor = policy.actor.features_extractor
    assert isinstance(extractor, ScanFeaturesExtractor)
    shapes = {k: v.shape for k, v in extractor.encoder.state_dict().items()}
    assert shapes == {k: v.shape for k, v in ppo.encoder.state_dict().items()}
    assert extractor.features_dim == 4 + 64
    widths = [m.out_features for m in policy.actor.mu if isinstance(m, torch.nn.Linear)]
    assert widths == [*binary["hidden_dims"], 2]
    q_widths = [m.out_features for m in policy.critic.qf0 if isinstance(m, torch.nn.Linear)]
    assert q_widths == [*binary["hidden_dims"], 1]
    assert all(isinstance(m, torch.nn.ELU) for m in policy.actor.mu[1:-1:2])


def test_proprio_statistics_update_in_collection_mode_and_reach_every_network(vecenv, network):
    from warehouse_mj_train.sb3_models import sync_normalization

    policy = _model(vecenv, network).policy
    policy.set_training_mode(False)  # as SB3 collects
    rows = torch.tensor([[0.0, 1.0, 2.0, 3.0], [2.0, 3.0, 4.0, 5.0]])
    policy.actor.features_extractor.update_normalization(rows)
    sync_normalization(policy)
    for net in (policy.actor, policy.actor_target, policy.critic, policy.critic_target):
        normalizer = net.features_extractor.proprio_normalizer
        torch.testing.assert_close(normalizer.mean, torch.tensor([1.0, 2.0, 3.0, 4.0]))
        assert not normalizer.training
