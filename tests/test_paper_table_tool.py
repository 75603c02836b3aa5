"""tools/paper_table.py: our rows beside the paper's, the bar's checks, transfer, and bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parent.parent / "tools" / "paper_table.py"


def _row(policy: str, success: float, collision: float, near_misses: float, randomization: str = "nominal") -> dict:
    def ci(rate: float) -> list[float]:
        return [max(rate - 0.02, 0.0), min(rate + 0.02, 1.0)]

    return {
        "policy": policy,
        "randomization": randomization,
        "people": "mixed",
        "density": "high",
        "episodes": 1000,
        "success_rate": success,
        "success_rate_ci": ci(success),
        "collision_rate": collision,
        "collision_rate_ci": ci(collision),
        "near_misses_per_episode": near_misses,
        "near_misses_per_episode_ci": [near_misses - 0.1, near_misses + 0.1],
        "transit_time_s": 15.0,
        "transit_time_s_ci": [14.5, 15.5],
    }


def _folder(path: Path, rows: list[dict]) -> Path:
    path.mkdir()
    (path / "summary.json").write_text(json.dumps({"rows": rows}))
    return path


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True)


def test_side_by_side_bar_and_transfer(tmp_path):
    ours = _folder(
        tmp_path / "near_miss",
        [_row("near_miss", 0.96, 0.02, 1.0), _row("near_miss", 0.90, 0.08, 1.4, "reality_gap")],
    )
    others = _folder(tmp_path / "others", [_row("dwa", 0.78, 0.21, 2.3), _row("ddpg_binary", 0.5, 0.04, 1.05)])
    out = tmp_path / "table.md"
    result = _run(str(ours), str(others), "--out", str(out), "--binary")
    assert result.returncode == 0, result.stderr
    text = out.read_text()
    assert "| Standard DWA Planner | paper | 1000 | 76.5 | 12.0 | 4.8 | 45.2 |" in text
    assert "| dwa | ours | 1000 | 78.0 [76.0, 80.0] | 21.0 [19.0, 23.0] | 2.30 [2.20, 2.40]" in text
    assert "- success 96.0% >= 94.8%: **pass**" in text
    assert "- collisions 2.0% <= 3.2%: **pass**" in text
    assert "- near-misses 1.00 per episode <= 1.1: **pass**" in text
    assert "collision rate interval clear of dwa's: upper 0.040 < their lower 0.190: **pass**" in text
    # DDPG's collision interval [0.02, 0.06] overlaps ours [0.0, 0.04]: not clear of it
    assert "collision rate interval clear of ddpg_binary's: upper 0.040 < their lower 0.020: **fail**" in text
    assert "| near_miss | 96.0 [94.0, 98.0] | 90.0 [88.0, 92.0] | -6.0 |" in text
    assert "| reward_shaped | ours | not evaluated |" in text


def test_missing_or_bad_summaries_are_one_line_errors(tmp_path):
    result = _run(str(tmp_path / "nowhere"), "--out", str(tmp_path / "t.md"))
    assert result.returncode == 2 and result.stderr.count("\n") == 1 and "no summary.json" in result.stderr
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "summary.json").write_text("{not json")
    result = _run(str(bad), "--out", str(tmp_path / "t.md"))
    assert result.returncode == 2 and "not an evaluation summary" in result.stderr
    assert not (tmp_path / "t.md").exists()


def test_paired_differences_on_shared_episodes(tmp_path):
    def record(policy: str, episode: int, outcome: str, near_misses: int) -> dict:
        return {
            "policy": policy,
            "density": "high",
            "randomization_preset": "nominal",
            "people_behaviour": "mixed",
            "layout_seed": 1_000_000,
            "seed": 0,
            "episode": episode,
            "outcome": outcome,
            "near_misses": near_misses,
        }

    ours = [record("near_miss", k, "success", 1) for k in range(4)]
    theirs = [record("dwa", k, "collision" if k < 2 else "success", 3) for k in range(5)]  # episode 4: not ours
    folders = []
    for name, records in (("near_miss", ours), ("dwa", theirs)):
        folder = _folder(tmp_path / name, [_row(name, 0.9, 0.1, 1.0)])
        (folder / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
        folders.append(str(folder))
    out = tmp_path / "table.md"
    result = _run(*folders, "--out", str(out), "--paired", *folders)
    assert result.returncode == 0, result.stderr
    # 2 of the 4 shared episodes: DWA collided, we reached the goal
    assert "| dwa | 4 | +50.0 [+0.0, +100.0] | -50.0 [-100.0, +0.0] |" in out.read_text()
    assert "| -2.00 [-2.00, -2.00] |" in out.read_text()
    missing = _run(folders[0], "--out", str(out), "--paired", str(tmp_path))
    assert missing.returncode == 2 and "no episodes.jsonl" in missing.stderr
