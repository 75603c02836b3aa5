"""tools/learning_curve.py: rows every N minutes or env steps, and lines logged before any episode finished."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parent.parent / "tools" / "learning_curve.py"


def _line(iteration: int, minutes: float, success: float | None) -> dict:
    return {
        "iteration": iteration,
        "minutes": minutes,
        "env_steps": 1536 * iteration,
        "rolling/success": success,
        "rolling/collision": None if success is None else 1.0 - success,
        "rolling/near_misses": None if success is None else 2.0,
        "near_miss/lambda": 0.05,
        "perf/env_steps_per_s": 1500.0,
    }


def test_a_curve_with_an_early_line_of_no_episodes(tmp_path):
    lines = [_line(1, 0.5, None), _line(60, 1.5, 0.1), _line(120, 2.5, 0.3), _line(180, 3.0, 0.4)]
    (tmp_path / "progress.jsonl").write_text("".join(json.dumps(line) + "\n" for line in lines))
    result = subprocess.run(
        [sys.executable, str(TOOL), str(tmp_path), "--every", "1"], capture_output=True, text=True, check=True
    )
    rows = result.stdout.splitlines()[2:]
    assert rows[0].startswith("| 0.5 | 1 | 0.00M | - | - | - | 0.05 |")  # no episode had finished yet
    assert [row.split("|")[2].strip() for row in rows] == ["1", "60", "180"]  # the last line by each minute
    assert "| 40.0 | 60.0 | 2.00 |" in rows[-1]


def test_rows_by_env_steps_and_bad_input_is_one_line(tmp_path):
    lines = [_line(1, 0.5, None), _line(60, 1.5, 0.1), _line(120, 2.5, 0.3), _line(180, 3.0, 0.4)]
    (tmp_path / "progress.jsonl").write_text("".join(json.dumps(line) + "\n" for line in lines))
    result = subprocess.run(
        [sys.executable, str(TOOL), str(tmp_path), "--every", "100000", "--by", "env_steps"],
        capture_output=True,
        text=True,
        check=True,
    )  # env steps 1,536 / 92,160 / 184,320 / 276,480: the last line by 100k, 200k and 300k
    assert [row.split("|")[2].strip() for row in result.stdout.splitlines()[2:]] == ["60", "120", "180"]
    for args, message in (([str(tmp_path / "none")], "cannot read"), ([str(tmp_path), "--every", "0"], "positive")):
        bad = subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True)
        assert bad.returncode != 0 and message in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
