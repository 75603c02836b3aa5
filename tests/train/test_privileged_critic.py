"""The asymmetric actor-critic: the critic reads the privileged group, the actor and every export do not."""

from __future__ import annotations

import numpy as np
import torch

from warehouse_mj.deploy import OnnxGraph
from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.privileged import PRIVILEGED_DIM
from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.checkpoint import TorchPolicy
from warehouse_mj_train.presets import load_training_preset
from warehouse_mj_train.trainer import ONNX_FILE, Trainer


def _settings() -> dict:
    settings = load_training_preset("near_miss_privileged", envs=4)
    settings["env"].update(layout_preset="small", layout_seeds=[3], timeout_base_s=1.0, timeout_speed_fraction=100.0)
    settings.update(rollout_steps=8, torch_threads=1)
    settings["ppo"]["num_mini_batches"] = 2
    return run_settings.validate(settings, "test settings")


def test_the_preset_gives_the_critic_the_ground_truth_and_the_environment_computes_it():
    settings = _settings()
    assert settings["obs_groups"] == {"actor": ["scan", "proprio"], "critic": ["scan", "proprio", "privileged"]}
    assert run_settings.env_config(settings).privileged
    assert not run_settings.env_config(load_training_preset("near_miss")).privileged  # nobody reads it there


def test_a_privileged_critic_trains_values_from_ground_truth_and_exports_a_lidar_only_policy(tmp_path):
    settings = _settings()
    trainer = Trainer(settings, tmp_path / "run")
    try:
        alg = trainer.alg
        assert alg.critic.obs_dim == 4 + PRIVILEGED_DIM and alg.actor.obs_dim == 4
        last = trainer.train(2, checkpoint_every=1)
        obs = trainer.env.get_observations().clone()
        with torch.inference_mode():
            before = alg.critic(obs)
            obs["privileged"] = obs["privileged"] + 3.0  # other people, AGVs, draws: another value
            after = alg.critic(obs)
            assert not torch.allclose(before, after)
            actions = alg.actor(obs)  # and the actor does not care
            obs["privileged"] = obs["privileged"] - 3.0
            assert torch.equal(actions, alg.actor(obs))
    finally:
        trainer.close()
    assert list(OnnxGraph(tmp_path / "run" / ONNX_FILE).inputs) == ["scan", "proprio"]
    policy = TorchPolicy(last, num_envs=2)
    assert policy.obs_groups == ["scan", "proprio"]
    env = WarehouseNavBatch(EnvConfig(layout_preset="small", layout_seeds=(3,)), 2)  # no privileged group
    commands = policy.act(env.reset())
    assert commands.shape == (2, 2) and np.isfinite(commands).all()
