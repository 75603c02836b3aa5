"""tools/term_group_table.py: each policy's outcomes under each term group, read from its evaluation folders."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parent.parent / "tools" / "term_group_table.py"


def _summary(folder: Path, success: float, collision: float, timeout: float, episodes: int = 1000) -> None:
    folder.mkdir(parents=True)
    row = {"success_rate": success, "collision_rate": collision, "timeout_rate": timeout, "episodes": episodes}
    (folder / "summary.json").write_text(json.dumps({"rows": [row]}))


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True, timeout=120)


def test_the_cells_come_from_the_folders_and_missing_ones_say_so(tmp_path):
    root = tmp_path / "policy"
    _summary(root / "nominal", 0.671, 0.319, 0.01)
    _summary(root / "gap_drive", 0.572, 0.42, 0.008)
    _summary(root / "reality_gap", 0.482, 0.518, 0.0)
    (root / "gap_motor").mkdir()  # an evaluation under way: no summary yet
    out = tmp_path / "table.md"
    result = _run("--policy", "anchored", str(root), "--groups", "motor", "drive", "--out", str(out))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == "| policy | nominal | gap_motor | gap_drive | reality_gap |"
    assert lines[2] == "| anchored | 67.1 / 31.9 / 1.0 | - | 57.2 / 42.0 / 0.8 | 48.2 / 51.8 / 0.0 |"
    assert out.read_text() == result.stdout
    alone = _run("--policy", "anchored", str(root), "--groups")  # no group: nominal and the whole gap
    assert alone.returncode == 0, alone.stderr
    assert alone.stdout.splitlines()[2] == "| anchored | 67.1 / 31.9 / 1.0 | 48.2 / 51.8 / 0.0 |"


def test_bad_input_is_one_line(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    _summary(a / "nominal", 0.5, 0.5, 0.0)
    _summary(b / "nominal", 0.5, 0.5, 0.0, episodes=200)
    broken = tmp_path / "broken"
    (broken / "nominal").mkdir(parents=True)
    (broken / "nominal" / "summary.json").write_text("{not json")
    for args, fragment in (
        (["--policy", "x", str(tmp_path / "missing")], "is not a folder"),
        (["--policy", "x", str(a), "--groups", "floor"], "unknown group 'floor'"),
        (["--policy", "x", str(a), "--policy", "y", str(b)], "different numbers of episodes"),
        (["--policy", "x", str(broken)], "not a readable"),
    ):
        result = _run(*args)
        assert result.returncode == 2 and result.stderr.startswith("error: ") and fragment in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
