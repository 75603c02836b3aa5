"""training/policies/: each policy runs on the deploy side, acts in its box, matches its card and its checkpoint."""

from __future__ import annotations

import hashlib
import json
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest

from warehouse_mj.deploy import OnnxGraph, OnnxPolicy
from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.policies import load_policy
from warehouse_mj_train.presets import TRAINING

ROOT = Path(__file__).resolve().parents[2]
POLICIES = ROOT / "training" / "policies"
FOLDERS = sorted(p for p in POLICIES.glob("*") if p.is_dir() and not p.name.startswith("."))
STEPS = 25  # control steps of a real episode fed to each policy


def _card(folder: Path) -> dict:
    return json.loads((folder / "card.json").read_text())


def test_the_near_miss_and_binary_policies_are_shipped():
    assert {"near_miss", "binary"} <= {p.name for p in FOLDERS}


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_the_card_matches_the_files(folder):
    card = _card(folder)
    assert card["name"] == folder.name
    assert card["preset"] in TRAINING.names() and card["preset_shipped"]
    text = (folder / "model_card.md").read_text()
    assert set(card["files"]) >= {"policy.onnx", "settings.json"}
    for name, facts in card["files"].items():
        data = (folder / name).read_bytes()
        assert facts["sha256"] == hashlib.sha256(data).hexdigest() and facts["bytes"] == len(data), name
        assert facts["sha256"] in text, f"model_card.md does not give {name}'s sha256"
    assert sum(p.stat().st_size for p in folder.iterdir()) < 3_000_000  # a few MB at most per policy


@pytest.fixture(scope="module")
def episode_env():
    """A small warehouse at high density: real observations, people and AGVs in view."""
    env = WarehouseNavBatch(EnvConfig(layout_preset="small", density="high", seed=3), num_envs=2)
    yield env
    env.close()


def _act_through_an_episode(policy: OnnxPolicy, env: WarehouseNavBatch) -> tuple[np.ndarray, list[dict]]:
    """The policy's actions over STEPS control steps from a fresh reset, and the observations its graph read."""
    obs = env.reset()
    policy.reset(np.ones(env.num_envs, dtype=bool))
    actions, seen = [], []
    for _ in range(STEPS):
        action = policy.act(obs, env.state())
        actions.append(action)
        seen.append({k: v.copy() for k, v in policy.runner.last_observation.items()})
        obs, _, terminated, truncated, _ = env.step(action)
        policy.reset(terminated | truncated)
    return np.stack(actions), seen


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_the_onnx_acts_in_its_box_and_is_its_checkpoints_export(folder, episode_env, tmp_path):
    policy = load_policy(str(folder / "policy.onnx"), episode_env.num_envs, episode_env.robot, 0.1)
    assert isinstance(policy, OnnxPolicy)  # the deploy runner (PolicyRunner.from_file) drives it
    spec = policy.runner.spec
    actions, seen = _act_through_an_episode(policy, episode_env)
    assert np.all(np.isfinite(actions))
    assert np.all(actions >= np.array(spec.action_low)) and np.all(actions <= np.array(spec.action_high))
    assert np.ptp(actions, axis=0).max() > 0.0  # it reacts to what it sees

    card = _card(folder)
    if card["algorithm"] != "ppo":  # SB3's zip exports only inside its trainer: the copy names its source
        assert zipfile.is_zipfile(folder / "checkpoint.zip")
        assert policy.graph.meta["source_checkpoint"] == card["checkpoint"]
        return
    from warehouse_mj_train.checkpoint import load_actor
    from warehouse_mj_train.export import export_onnx

    _, meta = load_actor(folder / "checkpoint.pt")
    assert meta["action_low"] == list(spec.action_low) and meta["action_high"] == list(spec.action_high)
    again = OnnxGraph(export_onnx(folder / "checkpoint.pt", tmp_path / "again.onnx"))
    for obs in seen:
        np.testing.assert_allclose(again.run(obs), policy.graph.run(obs), atol=1e-4, rtol=0)


def test_the_demo_runs_a_shipped_policy_that_exists():
    makefile = (ROOT / "Makefile").read_text()
    shipped = re.search(r"^SHIPPED := (\S+)$", makefile, re.MULTILINE)
    assert shipped is not None and (ROOT / shipped.group(1)).is_file()
    demo = makefile.split("\ndemo:", 1)[1].split("\n\n", 1)[0]
    assert "eval --policy $(SHIPPED)" in demo and "render --policy $(SHIPPED)" in demo
