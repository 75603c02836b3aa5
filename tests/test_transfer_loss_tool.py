"""tools/transfer_loss.py: each policy's loss from nominal to the gap, compared episode by episode."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parent.parent / "tools" / "transfer_loss.py"


def _folder(path: Path, outcomes: list[str]) -> Path:
    path.mkdir(parents=True)
    records = [
        {"layout_seed": 1_000_000 + k % 3, "seed": 0, "episode": k, "outcome": o} for k, o in enumerate(outcomes)
    ]
    (path / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    return path


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True, timeout=120)


def test_losses_and_their_paired_difference(tmp_path):
    n = 40
    keeps = ("success",) * n  # loses nothing
    drops = ("success",) * (n // 2) + ("collision",) * (n // 2)  # loses half
    a = (_folder(tmp_path / "a_nom", list(keeps)), _folder(tmp_path / "a_gap", list(keeps)))
    b = (_folder(tmp_path / "b_nom", list(keeps)), _folder(tmp_path / "b_gap", list(drops)))
    out = tmp_path / "table.md"
    result = _run("--policy", "steady", *map(str, a), "--policy", "fragile", *map(str, b), "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "| steady | 100.0 | 100.0 | 0.0 | - |" in result.stdout
    row = next(line for line in result.stdout.splitlines() if line.startswith("| fragile"))
    assert row.startswith("| fragile | 100.0 | 50.0 | 50.0 | -50.0 [")
    assert out.read_text() == result.stdout


def test_a_pair_compares_two_policies_success_under_each_condition(tmp_path):
    n = 40
    keeps = ["success"] * n
    drops = ["success"] * (n // 2) + ["collision"] * (n // 2)
    wrapped = (_folder(tmp_path / "w_nom", keeps), _folder(tmp_path / "w_gap", keeps))
    plain = (_folder(tmp_path / "p_nom", keeps), _folder(tmp_path / "p_gap", drops))
    result = _run("--policy", "wrapped", *map(str, wrapped), "--policy", "plain", *map(str, plain),
                  "--pair", "wrapped", "plain")  # fmt: skip
    assert result.returncode == 0, result.stderr
    row = next(line for line in result.stdout.splitlines() if line.startswith("| wrapped minus plain"))
    assert row.startswith("| wrapped minus plain | +0.0 [+0.0, +0.0] | +50.0 [")
    result = _run("--policy", "wrapped", *map(str, wrapped), "--policy", "plain", *map(str, plain),
                  "--pair", "wrapped", "other")  # fmt: skip
    assert result.returncode == 2 and "--pair names other, not given with --policy" in result.stderr


def test_bad_input_is_one_line(tmp_path):
    a = _folder(tmp_path / "a", ["success"])
    empty = tmp_path / "empty"
    empty.mkdir()
    for args, fragment in (
        (["--policy", "x", str(a), str(a)], "at least two --policy"),
        (["--policy", "x", str(a), str(a), "--policy", "y", str(a), str(empty)], "holds no episodes.jsonl"),
    ):
        result = _run(*args)
        assert result.returncode == 2 and result.stderr.startswith("error: ") and fragment in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
