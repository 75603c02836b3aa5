"""tools/lever_table.py: what each lever changed, computed from settings; its sweep against the reference's."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parent.parent / "tools" / "lever_table.py"
HARNESS = {"episodes": 200, "density": "high", "people": "mixed", "randomization": "nominal", "seed": 1000}
SETTINGS = {
    "preset": "near_miss",
    "description": "the reference",
    "iterations": 1500,
    "env": {"density": "high"},
    "ppo": {"desired_kl": 0.01, "learning_rate": 0.001},
    "actor": {"hidden_dims": [128, 128]},
}


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True)


def _training_run(
    root: Path, name: str, settings: dict, success: dict[int, float], harness: dict | None = None
) -> Path:
    """A run folder: settings, a two-line training log, run_info and a checkpoint sweep (success by iteration)."""
    run = root / name
    run.mkdir(parents=True)
    (run / "settings.json").write_text(json.dumps(settings))
    log = [
        {"iteration": 1, "minutes": 0.1, "perf/env_steps_per_s": 900.0},
        {"iteration": max(success), "minutes": 40.0, "perf/env_steps_per_s": 1100.0},
    ]
    (run / "progress.jsonl").write_text("".join(json.dumps(row) + "\n" for row in log))
    (run / "run_info.json").write_text(json.dumps({"stretches": [{"sha": "abcdef0123", "dirty": False}]}))
    checkpoints = [
        {
            "iterations": it,
            "checkpoint": f"model_{it - 1}.pt",
            "success_rate": rate,
            "collision_rate": 1 - rate,
            "near_misses_per_episode": 2.0,
        }
        for it, rate in success.items()
    ]
    best = max(checkpoints, key=lambda c: c["success_rate"])["checkpoint"]
    sweep = {"harness": harness or HARNESS, "best": best, "checkpoints": checkpoints}
    (run / "selection.json").write_text(json.dumps(sweep))
    return run


def test_levers_name_their_changes_and_compare_best_and_plateau_with_the_reference(tmp_path):
    reference = _training_run(tmp_path, "reference", SETTINGS, {200: 0.40, 400: 0.70, 600: 0.60, 800: 0.74})
    steadier = {**SETTINGS, "description": "steadier", "ppo": {"desired_kl": 0.005, "learning_rate": 0.001}}
    lever = _training_run(tmp_path, "kl", steadier, {200: 0.50, 400: 0.78, 600: 0.76, 800: 0.70})
    heavier = {**SETTINGS, "env": {"density": "high", "reward_weights": {"collision": -30.0}}, "iterations": 2250}
    other = _training_run(tmp_path, "collision", heavier, {200: 0.2, 400: 0.4})
    out = tmp_path / "levers.md"
    result = _run(str(reference), str(lever), str(other), "--out", str(out))
    assert result.returncode == 0, result.stderr
    text = out.read_text()
    reference_row = "| `reference` | the reference | 800 of 1500 | 800 | 74.0 | 26.0 | 2.00 | - | 70.0 (3) | 74.0 "
    assert reference_row in text
    kl_row = "| `kl` | `ppo.desired_kl: 0.01 -> 0.005` | 800 of 1500 | 400 | 78.0 | 22.0 | 2.00 | +4.0 | 76.0 (3) |"
    assert kl_row in text
    assert "`env.reward_weights.collision: default -> -30.0` | 400 of 2250 |" in text  # budget: its own column
    assert "1,000 | abcdef0 |" in text  # the median env-steps/s of the log, the commit of run_info
    document = json.loads(out.with_suffix(".json").read_text())
    assert [Path(r["run"]).name for r in document["runs"]] == ["reference", "kl", "collision"]
    assert abs(document["runs"][1]["best_success_vs_reference_points"] - 4.0) < 1e-9


def test_a_sweep_on_other_episodes_or_a_missing_sweep_is_one_line_and_exit_2(tmp_path):
    reference = _training_run(tmp_path, "reference", SETTINGS, {200: 0.5})
    elsewhere = _training_run(tmp_path, "elsewhere", SETTINGS, {200: 0.9}, harness={**HARNESS, "seed": 0})
    out = tmp_path / "levers.md"
    result = _run(str(reference), str(elsewhere), "--out", str(out))
    assert result.returncode == 2 and "measured on other episodes" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not out.exists()
    (elsewhere / "selection.json").unlink()
    result = _run(str(reference), str(elsewhere), "--out", str(out))
    assert result.returncode == 2 and "selection.json" in result.stderr and "Traceback" not in result.stderr
    result = _run(str(reference), str(reference), "--out", str(tmp_path / "levers.txt"))
    assert result.returncode == 2 and "give a .md file" in result.stderr


def test_a_sweep_or_log_that_lacks_a_figure_names_its_file(tmp_path):
    reference = _training_run(tmp_path, "reference", SETTINGS, {200: 0.5, 400: 0.6})
    torn = _training_run(tmp_path, "torn", SETTINGS, {200: 0.5, 400: 0.7})
    sweep = json.loads((torn / "selection.json").read_text())
    del sweep["checkpoints"][0]["success_rate"]
    (torn / "selection.json").write_text(json.dumps(sweep))
    out = tmp_path / "levers.md"
    result = _run(str(reference), str(torn), "--out", str(out))
    assert result.returncode == 2 and not out.exists(), result.stderr
    assert f"{torn / 'selection.json'}: a measured checkpoint lacks success_rate" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    (reference / "progress.jsonl").write_text(json.dumps({"iteration": "many"}) + "\n")
    result = _run(str(reference), str(torn), "--out", str(out))
    assert result.returncode == 2 and "progress.jsonl: no training log" in result.stderr
    assert "Traceback" not in result.stderr
