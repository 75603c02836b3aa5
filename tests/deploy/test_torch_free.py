"""Evaluating DWA and an ONNX policy in a Python where torch cannot be imported; a .pt there is a one-line error."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).parents[2]


def evaluate(policy: str, out, env, *options: str) -> subprocess.CompletedProcess:
    command = [
        sys.executable, "-m", "warehouse_mj.cli", "eval", "--policy", policy, "--episodes", "2", "--density", "low",
        "--workers", "1", "--envs-per-worker", "2", "--out", str(out), "--no-progress", *options,
    ]  # fmt: skip
    return subprocess.run(command, capture_output=True, text=True, env=env, cwd=REPO, timeout=600)


@pytest.mark.parametrize("policy", ["dwa", "onnx"])
def test_evaluation_runs_without_torch(policy, exported, tmp_path, without):
    env = without("torch")
    check = subprocess.run([sys.executable, "-c", "import torch"], capture_output=True, text=True, env=env)
    assert check.returncode != 0 and "ModuleNotFoundError" in check.stderr  # the hook works
    done = evaluate("dwa" if policy == "dwa" else str(exported["onnx"]), tmp_path / "run", env, "--layout", "small")
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in (tmp_path / "run" / "episodes.jsonl").read_text().splitlines()]
    assert len(records) == 2 and {r["outcome"] for r in records} <= {"success", "collision", "timeout", "fault"}
    assert (tmp_path / "run" / "table.md").is_file()


def test_a_checkpoint_without_torch_is_a_one_line_error(exported, tmp_path, without):
    done = evaluate(str(exported["checkpoint"]), tmp_path / "run", without("torch"))
    assert done.returncode == 2
    message = done.stderr.strip()
    assert "\n" not in message and "Traceback" not in message
    # with the training side's entry point installed: it cannot import torch; without it: no loader
    assert "cannot be imported here" in message or "no loader for .pt policies is installed" in message
    assert ".onnx" in message  # the way out
    assert not (tmp_path / "run" / "episodes.jsonl").exists()
