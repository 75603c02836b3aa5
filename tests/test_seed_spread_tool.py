"""tools/seed_spread.py: seeds grouped by their runs' settings, the spread over them, and bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parent.parent / "tools" / "seed_spread.py"


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True)


def _seed(tmp_path: Path, folder_name: str, preset: str, seed: int, success: float, near_misses: float) -> Path:
    """A run folder (settings, selection) and an evaluation folder of its best.onnx at high density."""
    run = tmp_path / "runs" / f"run_{folder_name}"  # folder names say nothing: the settings group
    run.mkdir(parents=True)
    (run / "settings.json").write_text(json.dumps({"preset": preset, "seed": seed, "env": {}}))
    (run / "selection.json").write_text(json.dumps({"best": f"model_{100 * (seed + 1) - 1}.pt"}))
    evaluation = tmp_path / "evals" / folder_name
    evaluation.mkdir(parents=True)
    record = {"policy": "best", "policy_spec": str(run / "best.onnx"), "density": "high", "episode": 0}
    (evaluation / "episodes.jsonl").write_text(json.dumps(record) + "\n")
    row = {
        "policy": folder_name,
        "randomization": "nominal",
        "people": "mixed",
        "density": "high",
        "episodes": 1000,
        "success_rate": success,
        "success_rate_ci": [success - 0.03, success + 0.03],
        "collision_rate": 1.0 - success,
        "collision_rate_ci": [0.97 - success, 1.03 - success],
        "near_misses_per_episode": near_misses,
        "near_misses_per_episode_ci": [near_misses - 0.1, near_misses + 0.1],
    }
    low = {**row, "density": "low", "success_rate": 0.99}
    (evaluation / "summary.json").write_text(json.dumps({"rows": [low, row]}))
    return evaluation


def test_seeds_are_grouped_by_their_runs_preset_with_mean_sd_and_range(tmp_path):
    folders = [
        _seed(tmp_path, "a", "near_miss", 0, 0.70, 2.4),
        _seed(tmp_path, "b", "near_miss", 1, 0.80, 2.0),
        _seed(tmp_path, "c", "near_miss", 2, 0.75, 2.2),
        _seed(tmp_path, "d", "binary", 0, 0.72, 2.6),
    ]
    out = tmp_path / "results" / "spread.md"
    out.parent.mkdir()
    result = _run(*map(str, folders), "--out", str(out))
    assert result.returncode == 0, result.stderr
    text = out.read_text()
    assert "| near_miss | 1 | model_199.pt | 1000 | 80.0 [77.0, 83.0] | 20.0 [17.0, 23.0] | 2.00 [1.90, 2.10] |" in text
    assert "| near_miss | 0, 1, 2 | 75.0 ± 5.0 (70.0-80.0) | 25.0 ± 5.0 (20.0-30.0) | 2.20 ± 0.20 (2.00-2.40) |" in text
    assert "| binary | 0 | 72.0 ± n/a (72.0-72.0) |" in text  # one seed: no spread to speak of
    document = json.loads(out.with_suffix(".json").read_text())
    assert document["spread"]["near_miss"]["figures"]["success_rate"]["sd"] == pytest.approx(0.05)
    assert [r["seed"] for r in document["seeds"] if r["preset"] == "near_miss"] == [0, 1, 2]


def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path):
    folder = _seed(tmp_path, "a", "near_miss", 0, 0.70, 2.4)
    twice = _seed(tmp_path, "b", "near_miss", 0, 0.71, 2.3)
    out = tmp_path / "spread.md"
    for args, message in [
        ([str(tmp_path / "nowhere")], "no episodes.jsonl"),
        ([str(folder), str(twice)], "seed 0 is given twice"),
        ([str(folder), "--density", "medium"], "no single medium / nominal / mixed row"),
    ]:
        result = _run(*args, "--out", str(out))
        assert result.returncode == 2 and message in result.stderr and result.stderr.count("\n") == 1, result.stderr
    result = _run(str(folder), "--out", str(tmp_path / "spread.txt"))
    assert result.returncode == 2 and "give a .md file" in result.stderr
    (tmp_path / "runs" / "run_a" / "settings.json").unlink()
    result = _run(str(folder), "--out", str(out))
    assert result.returncode == 2 and "settings.json" in result.stderr
    assert not out.exists() and not out.with_suffix(".json").exists()
