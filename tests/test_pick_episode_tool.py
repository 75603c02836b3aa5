"""tools/pick_episode.py: the first episode of an outcome, the fallback when there is none, and bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parent.parent / "tools" / "pick_episode.py"


def _pick(folder: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), str(folder), *args], capture_output=True, text=True)


def _episodes(folder: Path, *records: tuple[str, str, int]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    lines = [{"policy": "dwa", "density": d, "episode": k, "seed": 0, "outcome": o} for d, o, k in records]
    (folder / "episodes.jsonl").write_text("".join(json.dumps(line) + "\n" for line in lines))
    return folder


def test_the_first_episode_of_an_outcome_at_a_density(tmp_path):
    folder = _episodes(tmp_path / "eval", ("high", "collision", 7), ("low", "collision", 1), ("high", "success", 0),
                       ("high", "collision", 3))  # fmt: skip
    result = _pick(folder, "--outcome", "collision", "--density", "high")
    assert result.returncode == 0 and result.stdout == "3\n" and result.stderr == ""
    assert _pick(folder, "--outcome", "collision").stdout == "1\n"


def test_no_such_episode_is_an_error_unless_a_fallback_is_given(tmp_path):
    folder = _episodes(tmp_path / "eval", ("high", "success", 0), ("high", "timeout", 1))
    refused = _pick(folder, "--outcome", "collision", "--density", "high")
    assert refused.returncode == 1 and refused.stdout == ""
    assert refused.stderr.startswith("error: no collision episode at density high") and refused.stderr.count("\n") == 1
    fallback = _pick(folder, "--outcome", "collision", "--density", "high", "--fallback", "0")
    assert fallback.returncode == 0 and fallback.stdout == "0\n" and fallback.stderr.startswith("note: ")


def test_a_folder_without_episodes_is_exit_2(tmp_path):
    result = _pick(tmp_path, "--outcome", "collision")
    assert result.returncode == 2 and result.stderr.startswith("error: no episodes.jsonl in")
