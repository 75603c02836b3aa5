"""The off-policy trainer: a few seconds of training, a checkpoint, a resume, and an ONNX the deploy side runs.

DDPG (the paper's baseline) has the full tour; TD3 and SAC, which share its loop, check what is
their own: SB3's class, a resume that restores SAC's learned entropy coefficient, and an export
that is SB3's deterministic action (SAC's mean).
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from stable_baselines3 import SAC, TD3

from warehouse_mj.deploy import OnnxPolicy
from warehouse_mj.env import WarehouseNavBatch
from warehouse_mj.errors import UserError
from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.off_policy import OffPolicyTrainer, latest_checkpoint
from warehouse_mj_train.presets import PRESETS_DIR, load_training_preset


def _small_preset(tmp_path: Path, minutes: float, env_steps: int | None = None, preset: str = "ddpg_binary") -> dict:
    """A shipped off-policy preset on a small layout, 4 envs, a small buffer and batch: quick gradient steps."""
    values = yaml.safe_load((PRESETS_DIR / f"{preset}.yaml").read_text())
    values["env"].update(layout_preset="small", layout_seeds=[3])
    values.update(envs=4, minutes=minutes, env_steps=env_steps, checkpoint_minutes=0.04, torch_threads=1)
    values[values["algorithm"]].update(buffer_size=4000, learning_starts=64, batch_size=32)
    path = tmp_path / f"small_{preset}.yaml"
    path.write_text(yaml.safe_dump(values))
    return load_training_preset(str(path))


def _train(settings: dict, run: Path, resume: bool = False) -> dict:
    """Train to the budget; the newest checkpoint's state."""
    trainer = OffPolicyTrainer(settings, run, resume=resume)
    try:
        last = trainer.train()
    finally:
        trainer.close()
    return json.loads(last.read_text())


def test_a_short_run_checkpoints_resumes_and_exports_a_policy_the_deploy_side_runs(tmp_path):
    run = tmp_path / "run"
    first = _train(_small_preset(tmp_path, minutes=0.08), run)
    assert first["env_steps"] > 64 and first["gradient_steps"] > 0  # past learning_starts
    assert first["replay_size"] == first["env_steps"]  # every transition kept (the buffer is not full)
    assert first["elapsed_s"] >= 0.08 * 60
    assert len(list(run.glob("checkpoint_*.json"))) >= 2  # every 0.04 min and at the end
    assert [p.name for p in run.glob("replay_*.npz")] == [first["replay_buffer"]]  # older buffers deleted

    settings = _small_preset(tmp_path, minutes=0.12)  # a longer budget: the one change a resume accepts
    resumed = OffPolicyTrainer(settings, run, resume=True)
    try:
        assert (resumed.env_steps, resumed.gradient_steps) == (first["env_steps"], first["gradient_steps"])
        assert resumed.replay_size == first["replay_size"]
        assert resumed.elapsed_s == pytest.approx(first["elapsed_s"])
        buffer = resumed.model.replay_buffer
        rows = first["replay_size"] // 4
        assert np.any(buffer.observations["scan"][:rows]) and not np.any(buffer.observations["scan"][rows:])
        last = resumed.train()
    finally:
        resumed.close()
    second = json.loads(last.read_text())
    assert second["env_steps"] > first["env_steps"] and second["gradient_steps"] > first["gradient_steps"]
    assert second["replay_size"] == second["env_steps"] and second["elapsed_s"] >= 0.12 * 60
    assert second["episodes_started"] >= first["episodes_started"]
    lines = [json.loads(line) for line in (run / "progress.jsonl").read_text().splitlines()]
    for a, b in itertools.pairwise(lines):
        assert b["iteration"] > a["iteration"] and b["minutes"] >= a["minutes"] and b["env_steps"] >= a["env_steps"]
    logged = {"gradient_steps", "rolling/success", "rolling/collision", "rolling/near_misses", "perf/env_steps_per_s"}
    assert logged | {"perf/gradient_steps_per_s", "loss/critic", "replay/size"} <= set(lines[-1])
    assert lines[-1]["env_steps"] == second["env_steps"]

    # The export: the deploy side's loaders read it, its actions lie in the box and are SB3's own.
    policy = OnnxPolicy(run / "policy.onnx", num_envs=4)
    meta = policy.graph.meta
    assert meta["extra"]["algorithm"] == "ddpg" and meta["source_checkpoint"] == second["model"]
    assert meta["inputs"] == ["scan", "proprio"] and meta["output"] == "action" and "deploy" in meta
    batch = WarehouseNavBatch(run_settings.env_config(settings), 4)
    try:
        obs = batch.reset()
        policy.reset(np.ones(4, bool))
        actions = policy.act(obs, batch.state())
        low, high = batch.action_low, batch.action_high
        assert actions.shape == (4, 2) and np.all(actions >= low - 1e-6) and np.all(actions <= high + 1e-6)
        expected, _ = resumed.model.predict(obs, deterministic=True)
        np.testing.assert_allclose(policy.graph.run(obs), expected, atol=1e-4)
    finally:
        batch.close()


def test_a_resume_with_nothing_left_exports_again_and_a_foreign_checkpoint_is_refused(tmp_path):
    run = tmp_path / "run"
    settings = _small_preset(tmp_path, minutes=0.02)
    state = _train(settings, run)
    (run / "policy.onnx").unlink()
    again = _train(settings, run, resume=True)  # the budget is spent: export only
    assert again == state and (run / "policy.onnx").is_file()
    found = latest_checkpoint(run)
    assert found is not None and found[0] == state["env_steps"]

    path = found[1]
    path.write_text(json.dumps({**state, "settings_fingerprint": "another run"}))
    with pytest.raises(UserError, match="other settings") as info:
        OffPolicyTrainer(settings, run, resume=True)
    assert "\n" not in str(info.value)
    path.write_text(json.dumps(state))
    (run / state["replay_buffer"]).write_bytes(b"not a replay buffer")
    with pytest.raises(UserError, match="replay buffer") as info:
        OffPolicyTrainer(settings, run, resume=True)
    assert "\n" not in str(info.value)


def test_the_env_step_budget_ends_a_run_before_its_minutes_and_a_resume_may_extend_it(tmp_path):
    run = tmp_path / "run"
    state = _train(_small_preset(tmp_path, minutes=5.0, env_steps=120), run)  # 30 vectorised steps of 4
    assert state["env_steps"] == 120  # a multiple of the envs: no overshoot
    assert state["gradient_steps"] == 2 * (120 - 64) // 4  # the preset's 2 per vectorised step after learning_starts
    assert state["elapsed_s"] < 5.0 * 60
    more = _train(_small_preset(tmp_path, minutes=5.0, env_steps=160), run, resume=True)
    assert more["env_steps"] == 160 and more["gradient_steps"] == state["gradient_steps"] + 2 * 40 // 4


def test_the_train_command_s_env_steps_sets_the_budget_and_a_resume_may_extend_it(tmp_path, capsys):
    from warehouse_mj.cli import main

    values = yaml.safe_load((PRESETS_DIR / "td3_binary.yaml").read_text())
    values["env"].update(layout_preset="small", layout_seeds=[3])
    values.update(envs=4, torch_threads=1)
    values["td3"].update(buffer_size=4000, learning_starts=64, batch_size=32)
    preset = tmp_path / "small_td3.yaml"
    preset.write_text(yaml.safe_dump(values))
    run = tmp_path / "run"
    common = ["train", "--preset", str(preset), "--out", str(run), "--no-progress"]
    assert main([*common, "--env-steps", "120"]) == 0
    assert latest_checkpoint(run)[0] == 120  # the preset's 2.3M replaced by the command's
    assert main([*common, "--env-steps", "160", "--resume"]) == 0
    assert latest_checkpoint(run)[0] == 160
    assert "160 env steps" in capsys.readouterr().out


@pytest.mark.parametrize("preset, algorithm", [("td3_binary", TD3), ("sac_binary", SAC)])
def test_td3_and_sac_train_resume_with_their_own_state_and_export_their_deterministic_action(
    tmp_path, preset, algorithm
):
    run = tmp_path / "run"
    settings = _small_preset(tmp_path, minutes=5.0, env_steps=200, preset=preset)
    trainer = OffPolicyTrainer(settings, run)
    try:
        assert type(trainer.model) is algorithm
        trainer.train(export=False)
        names = ("log_ent_coef",) if preset == "sac_binary" else ()
        saved = {name: getattr(trainer.model, name).detach().clone() for name in names}
    finally:
        trainer.close()
    if saved:  # SAC's coefficient has learned: a resume that dropped it would restart from SB3's initial 1.0
        assert float(saved["log_ent_coef"]) != 0.0
    settings = _small_preset(tmp_path, minutes=5.0, env_steps=240, preset=preset)
    resumed = OffPolicyTrainer(settings, run, resume=True)
    try:
        for name, value in saved.items():
            assert torch.equal(getattr(resumed.model, name).detach(), value), name
        assert resumed.gradient_steps > 0
        last = json.loads(resumed.train().read_text())
        assert last["env_steps"] == 240
        meta = OnnxPolicy(run / "policy.onnx", num_envs=4).graph
        assert meta.meta["extra"]["algorithm"] == settings["algorithm"]
        batch = WarehouseNavBatch(run_settings.env_config(settings), 4)
        try:
            obs = batch.reset()
            expected, _ = resumed.model.predict(obs, deterministic=True)
            np.testing.assert_allclose(meta.run(obs), expected, atol=1e-4)
        finally:
            batch.close()
    finally:
        resumed.close()
