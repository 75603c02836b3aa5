from __future__ import annotations

import copy
import dataclasses
import inspect

import pytest
import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from warehouse_mj.observation import PROPRIO_DIM, SCAN_STACK
from warehouse_mj_train.checkpoint import save_policy_checkpoint
from warehouse_mj_train.models import (
    CircularConv1d,
    ScanEncoder,
    ScanModel,
    circular_pad,
    default_actor_cfg,
    default_critic_cfg,
    parameter_count,
    squash_actions,
)

GROUPS = {"actor": ["scan", "proprio"], "critic": ["scan", "proprio"]}


@pytest.fixture(scope="module")
def beams(robot) -> int:
    return robot.lidar_beams


def make_obs(n: int, beams: int, seed: int = 0) -> TensorDict:
    g = torch.Generator().manual_seed(seed)
    return TensorDict(
        {"scan": torch.rand(n, SCAN_STACK, beams, generator=g), "proprio": torch.randn(n, PROPRIO_DIM, generator=g)},
        batch_size=[n],
    )


def build(cfg: dict, obs: TensorDict, obs_set: str, output_dim: int) -> ScanModel:
    kwargs = {k: v for k, v in cfg.items() if k != "class_name"}
    return ScanModel(obs, GROUPS, obs_set, output_dim, **kwargs)


def test_actor_and_critic_build_from_env_shapes(beams):
    obs = make_obs(5, beams)
    actor = build(default_actor_cfg(), obs, "actor", 2)
    critic = build(default_critic_cfg(), obs, "critic", 1)
    assert actor(obs).shape == (5, 2)
    assert actor(obs, stochastic_output=True).shape == (5, 2)
    assert critic(obs).shape == (5, 1)
    assert actor.obs_groups == ["proprio"]  # the MLP's groups: the scan goes to the encoder
    assert actor.input_groups == ["scan", "proprio"]
    assert 20_000 < parameter_count(actor) < 100_000  # small enough for PPO on CPU


def test_the_scan_range_comes_from_the_robot(robot, beams):
    cfg = default_actor_cfg()
    assert cfg["range_max_m"] == default_critic_cfg()["range_max_m"] == robot.lidar_range_max_m
    actor = build(cfg, make_obs(2, beams), "actor", 2)
    assert actor.encoder.near_field_scale == robot.lidar_range_max_m / 2.0  # near_field_m's default
    shorter = dataclasses.replace(robot, lidar_range_max_m=8.0)
    assert default_actor_cfg(shorter)["range_max_m"] == 8.0
    for model in (ScanEncoder, ScanModel):  # no copied default: the caller says which range
        assert inspect.signature(model).parameters["range_max_m"].default is inspect.Parameter.empty


def test_only_proprio_is_normalised(beams):
    obs = make_obs(64, beams)
    actor = build(default_actor_cfg(), obs, "actor", 2)
    assert actor.obs_normalizer._mean.shape == (1, PROPRIO_DIM)
    before = actor(obs)
    shifted = obs.clone()
    shifted["proprio"] = shifted["proprio"] * 5 + 3
    actor.train()
    actor.update_normalization(shifted)
    actor.eval()
    assert torch.allclose(actor.obs_normalizer.mean, shifted["proprio"].mean(0), atol=1e-5)
    assert not torch.allclose(actor(obs), before)


def test_circular_pad_wraps():
    x = torch.arange(6.0).reshape(1, 1, 6)
    assert circular_pad(x, 2).flatten().tolist() == [4, 5, 0, 1, 2, 3, 4, 5, 0, 1]


def test_conv_sees_beam_359_next_to_beam_0(beams):
    torch.manual_seed(0)
    conv = CircularConv1d(1, 4, kernel_size=5, stride=1)
    blob_at_0 = torch.zeros(1, 1, beams)
    blob_at_0[..., 0] = 1.0
    blob_at_359 = torch.roll(blob_at_0, -1, dims=-1)
    # A blob at beam 359 gives the features of a blob at beam 0, one beam earlier: no edge.
    assert torch.allclose(torch.roll(conv(blob_at_359), 1, dims=-1), conv(blob_at_0), atol=1e-6)


def test_encoder_is_rotation_equivariant_across_the_wrap(beams):
    torch.manual_seed(0)
    encoder = ScanEncoder(SCAN_STACK, beams, channels=(8, 16), stride=2, range_max_m=12.0)
    scan = torch.ones(2, SCAN_STACK, beams)
    scan[:, :, 355:] = 0.05  # an obstacle straddling the wrap, near field included
    scan[:, :, :6] = 0.05
    step = 2 * 2  # the conv stack's total stride
    rolled = encoder.conv_features(torch.roll(scan, step, dims=-1))
    assert torch.allclose(rolled, torch.roll(encoder.conv_features(scan), 1, dims=-1), atol=1e-6)


def test_near_field_channels(beams):
    encoder = ScanEncoder(SCAN_STACK, beams, near_field_m=2.0, range_max_m=12.0)
    seen = {}
    encoder.convs[0].register_forward_pre_hook(lambda _m, args: seen.setdefault("x", args[0]))
    scan = torch.full((1, SCAN_STACK, beams), 1.0)
    scan[..., 10] = 0.5 / 12.0  # 0.5 m
    encoder(scan)
    x = seen["x"]
    assert x.shape == (1, 2 * SCAN_STACK, beams)
    assert torch.allclose(x[:, SCAN_STACK:, 10], torch.tensor(0.75))  # 1 - 0.5 / 2
    assert torch.all(x[:, SCAN_STACK:, 11] == 0.0)  # beyond 2 m
    assert ScanEncoder(SCAN_STACK, beams, near_field_m=None, range_max_m=12.0).convs[0].conv.in_channels == SCAN_STACK


def test_sector_max_in_training_is_max_pool_to_the_bit(beams):
    """The training path's max over a view gives max-pool's values and gradients, ties included."""
    torch.manual_seed(0)
    encoder = ScanEncoder(SCAN_STACK, beams, range_max_m=12.0)
    scan = torch.rand(6, SCAN_STACK, beams)
    scan[:2] = 1.0  # nothing in range: equal features at every bearing, ties in every sector
    scan[2, :, :40] = 0.01  # saturated near field, ties of a different kind
    grads = []
    for training in (True, False):
        model = copy.deepcopy(encoder).train(training)
        features = model.conv_features(scan)
        pooled = model.sector_max(features)
        assert model.training == training
        pooled.backward(torch.linspace(-1.0, 1.0, pooled.numel()).reshape(pooled.shape))
        grads.append((pooled.detach(), [p.grad for p in model.parameters() if p.grad is not None]))
    (train_out, train_grads), (pool_out, pool_grads) = grads
    assert torch.equal(train_out, pool_out)
    assert len(train_grads) == len(pool_grads) == 4  # the two convs' weights and biases
    assert all(torch.equal(a, b) for a, b in zip(train_grads, pool_grads, strict=True))
    assert torch.equal(encoder.eval()(scan), encoder.train()(scan))


def test_gradients_reach_every_parameter(beams):
    obs = make_obs(8, beams)
    actor = build(default_actor_cfg(), obs, "actor", 2)
    actions = actor(obs, stochastic_output=True)
    loss = -actor.get_output_log_prob(actions + 0.1).mean() + actor(obs).pow(2).mean()
    loss.backward()
    for name, p in actor.named_parameters():
        assert p.grad is not None and p.grad.abs().sum() > 0, name


def test_squash_maps_onto_the_box():
    low, high = torch.tensor([0.0, -2.0]), torch.tensor([1.5, 2.0])
    out = squash_actions(torch.tensor([[0.0, 0.0], [50.0, 50.0], [-50.0, -50.0]]), low, high)
    assert torch.allclose(out, torch.tensor([[0.75, 0.0], [1.5, 2.0], [0.0, -2.0]]))


def test_exports_keep_the_encoder(beams):
    obs = make_obs(3, beams)
    actor = build(default_actor_cfg(), obs, "actor", 2)
    module = actor.as_onnx()  # rsl-rl's hook: the MLPModel version would drop the encoder
    assert module.input_names == ["scan", "proprio"]
    assert torch.allclose(module(obs["scan"], obs["proprio"]), actor(obs), atol=1e-6)
    with pytest.raises(NotImplementedError):
        actor.as_jit()


def test_bad_observation_layouts_are_refused(beams):
    obs = make_obs(2, beams)
    with pytest.raises(ValueError, match="scan"):
        ScanModel(obs, {"actor": ["proprio"]}, "actor", 2, range_max_m=12.0)
    flat = TensorDict({"scan": torch.rand(2, beams), "proprio": torch.rand(2, 4)}, batch_size=[2])
    with pytest.raises(ValueError, match="history, beams"):
        ScanModel(flat, GROUPS, "actor", 2, range_max_m=12.0)
    with pytest.raises(ValueError, match="pool bins"):
        ScanModel(obs, GROUPS, "actor", 2, encoder_pool_bins=7, range_max_m=12.0)


class DummyScanEnv(VecEnv):
    """Four envs with the navigation env's observation groups, random observations, zero rewards."""

    def __init__(self, beams: int, num_envs: int = 4) -> None:
        self.num_envs = num_envs
        self.num_actions = 2
        self.max_episode_length = 10
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
        self.device = "cpu"
        self.cfg = {}
        self.beams = beams
        self.generator = torch.Generator().manual_seed(0)

    def _obs(self) -> TensorDict:
        n, g = self.num_envs, self.generator
        return TensorDict(
            {
                "scan": torch.rand(n, SCAN_STACK, self.beams, generator=g),
                "proprio": torch.randn(n, PROPRIO_DIM, generator=g),
            },
            batch_size=[n],
        )

    def get_observations(self) -> TensorDict:
        return self._obs()

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        assert actions.shape == (self.num_envs, 2)
        self.episode_length_buf += 1
        time_outs = self.episode_length_buf >= self.max_episode_length
        self.episode_length_buf[time_outs] = 0
        rewards = torch.zeros(self.num_envs)
        return self._obs(), rewards, time_outs.clone(), {"time_outs": time_outs, "log": {"/dummy": 0.0}}


def train_cfg() -> dict:
    return {
        "num_steps_per_env": 8,
        "save_interval": 50,
        "obs_groups": copy.deepcopy(GROUPS),
        "algorithm": {"class_name": "PPO", "num_learning_epochs": 1, "num_mini_batches": 2},
        "actor": default_actor_cfg(),
        "critic": default_critic_cfg(),
    }


def test_runner_learns_one_iteration_with_scan_models(beams, tmp_path):
    torch.manual_seed(0)
    env = DummyScanEnv(beams)
    cfg = train_cfg()
    runner = OnPolicyRunner(env, copy.deepcopy(cfg), log_dir=None, device="cpu")
    actor = runner.alg.get_policy()
    assert isinstance(actor, ScanModel) and isinstance(runner.alg.critic, ScanModel)
    before = {k: v.clone() for k, v in actor.state_dict().items()}
    runner.learn(num_learning_iterations=1)
    after = actor.state_dict()
    assert not torch.equal(before["encoder.convs.0.conv.weight"], after["encoder.convs.0.conv.weight"])
    assert after["obs_normalizer.count"] == 4 * 8  # proprio statistics from the rollout

    # Our checkpoint is rsl-rl's format: a fresh runner resumes from it.
    path = save_policy_checkpoint(
        tmp_path / "model_1.pt",
        actor,
        cfg["actor"],
        [0.0, -2.0],
        [1.5, 2.0],
        {"scan": (SCAN_STACK, beams), "proprio": (PROPRIO_DIM,)},
        critic=runner.alg.critic,
        iteration=runner.current_learning_iteration,
        training_state={"optimizer_state_dict": runner.alg.optimizer.state_dict()},
    )
    resumed = OnPolicyRunner(env, copy.deepcopy(cfg), log_dir=None, device="cpu")
    resumed.load(str(path))
    obs = env.get_observations()
    actor.eval()
    with torch.inference_mode():
        assert torch.equal(resumed.get_inference_policy()(obs), actor(obs))
        assert torch.equal(resumed.alg.critic(obs), runner.alg.critic(obs))
