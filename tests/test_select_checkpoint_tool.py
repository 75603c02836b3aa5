"""tools/select_checkpoint.py: every checkpoint measured on the training layouts, the best exported, resumable."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import yaml

from warehouse_mj.deploy import PolicyRunner
from warehouse_mj_train.presets import PRESETS_DIR

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / "tools" / "select_checkpoint.py"
CLI = [sys.executable, "-m", "warehouse_mj.cli"]


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True, timeout=600)


def _tiny_run(tmp_path: Path) -> Path:
    values = yaml.safe_load((PRESETS_DIR / "near_miss.yaml").read_text())
    values["env"].update(layout_preset="small", layout_seeds=[3])
    values["rollout_steps"] = 8
    values["ppo"]["num_mini_batches"] = 2
    preset = tmp_path / "tiny.yaml"
    preset.write_text(yaml.safe_dump(values))
    run = tmp_path / "run"
    args = ["train", "--preset", str(preset), "--iterations", "4", "--checkpoint-every", "2", "--envs", "4"]
    subprocess.run([*CLI, *args, "--out", str(run), "--no-progress"], check=True, capture_output=True, timeout=300)
    return run


def test_a_sweep_picks_exports_and_resumes(tmp_path):
    run = _tiny_run(tmp_path)
    args = [str(run), "--every", "2", "--episodes", "2", "--layout-seeds", "0"]
    first = _run(*args)
    assert first.returncode == 0, first.stderr
    selection = json.loads((run / "selection.json").read_text())
    assert [e["iterations"] for e in selection["checkpoints"]] == [2, 4]
    assert [e["checkpoint"] for e in selection["checkpoints"]] == ["model_1.pt", "model_3.pt"]
    best = max(
        selection["checkpoints"], key=lambda e: (e["success_rate"], -e["near_misses_per_episode"], e["iterations"])
    )
    assert selection["best"] == best["checkpoint"]
    assert selection["harness"]["seed"] == 1000 and selection["harness"]["layout_seeds"] == [0]
    runner = PolicyRunner.from_file(run / "best.onnx")
    assert runner.spec.max_linear_speed_mps > 0
    again = _run(*args)  # measured checkpoints are read back, not measured again
    assert again.returncode == 0
    assert json.loads((run / "selection.json").read_text())["checkpoints"] == selection["checkpoints"]
    assert again.stdout.splitlines()[:2] == first.stdout.splitlines()[:2]


def test_refusals_are_one_line(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    for args, message in (
        ([str(empty)], "no model_*.pt checkpoints"),
        ([str(empty), "--seed", "0"], "evaluation set"),
        ([str(empty), "--layout-seeds", "1000000"], "evaluation set"),
        ([str(empty), "--every", "0"], "must be positive"),
    ):
        result = _run(*args)
        assert result.returncode == 2 and message in result.stderr and result.stderr.count("\n") == 1, result.stderr
