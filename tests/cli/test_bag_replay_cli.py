"""``warehouse-mj bag`` and ``warehouse-mj replay`` from the command line: one command each, one-line refusals."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

POLICY = Path(__file__).resolve().parents[2] / "training" / "policies" / "near_miss" / "policy.onnx"


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "warehouse_mj.cli", *args], capture_output=True, text=True)


def test_an_episode_s_bag_replays_through_the_policy_that_drove_it(tmp_path):
    written = _cli("bag", "--policy", str(POLICY), "--seed", "0", "--density", "low", "--out", str(tmp_path / "bags"))
    assert written.returncode == 0, written.stderr
    mcap = tmp_path / "bags" / "episode_0" / "episode_0.mcap"
    assert mcap.is_file() and (mcap.parent / "metadata.yaml").is_file()
    again = _cli("bag", "--policy", str(POLICY), "--seed", "0", "--density", "low", "--out", str(tmp_path / "bags"))
    assert again.returncode == 2 and "already exists" in again.stderr and again.stderr.count("\n") == 1
    replayed = _cli("replay", str(mcap), "--policy", str(POLICY), "--out", str(tmp_path / "replay"))
    assert replayed.returncode == 0, replayed.stderr
    assert "largest difference 0.0000 m/s, 0.0000 rad/s" in replayed.stdout
    assert sorted(p.name for p in (tmp_path / "replay").iterdir()) == ["bag", "commands.csv", "commands.png"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["replay", "{tmp}/b", "--policy", "policy.pt", "--out", "{tmp}/o"], "is not an exported policy (.onnx)"),
        (["replay", "{tmp}/b", "--policy", str(POLICY), "--goal", "1;2", "--out", "{tmp}/o"], "--goal must be X,Y"),
        (["replay", "{tmp}/nothing", "--policy", str(POLICY), "--out", "{tmp}/o"], "no ROS 2 bag at"),
        (["bag", "--policy", "dwa", "--seed", "0", "--count", "0", "--out", "{tmp}/o"], "positive integer"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, message):
    result = _cli(*(a.format(tmp=tmp_path) for a in args))
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert not (tmp_path / "o").exists()
