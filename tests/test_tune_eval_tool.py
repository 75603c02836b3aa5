"""tools/tune_eval.py: the tuning harness on the training layouts, with independent episodes and their records."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / "tools" / "tune_eval.py"
sys.path.insert(0, str(ROOT / "tools"))

from tune_eval import training_layout_tasks  # noqa: E402

from warehouse_mj.evaluation.runner import EvalSpec  # noqa: E402


def test_every_tuning_episode_draws_its_own_streams():
    spec = EvalSpec(policy="dwa", episodes=40, densities=("high",), randomization="nominal", seed=1000)
    episodes = sorted(
        (e for task in training_layout_tasks(spec, [0, 1, 2, 3]) for e in task.episodes), key=lambda e: e.number
    )
    assert [e.number for e in episodes] == list(range(40))
    assert [e.episode_index for e in episodes] == list(range(40))  # unique: no scenario replayed on each layout
    assert [e.layout_seed for e in episodes] == [(0, 1, 2, 3)[k % 4] for k in range(40)]


def test_records_are_written_beside_the_summary_row(tmp_path):
    records = tmp_path / "tune" / "dwa.jsonl"
    records.parent.mkdir()
    args = ["dwa", "--episodes", "3", "--density", "low", "--layout-seeds", "0", "--workers", "1"]
    result = subprocess.run(
        [sys.executable, str(TOOL), *args, "--records", str(records)], capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stderr
    row = json.loads(result.stdout)
    lines = [json.loads(line) for line in records.read_text().splitlines()]
    assert [r["episode"] for r in lines] == [0, 1, 2]
    assert row["success_rate"] == sum(r["outcome"] == "success" for r in lines) / 3


def test_the_evaluation_set_is_refused_in_one_line():
    result = subprocess.run(
        [sys.executable, str(TOOL), "dwa", "--seed", "0"], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
