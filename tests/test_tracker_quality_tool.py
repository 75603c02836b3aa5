"""tools/tracker_quality.py: the lidar tracker's moving tracks scored against the ground truth."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))

from tracker_quality import tracker_quality  # noqa: E402


def test_tracks_are_scored_against_the_true_people_and_agvs():
    result = tracker_quality(envs=4, steps=80, density="high", randomization="nominal", overrides={})
    assert result["reported"] > 0 and result["true_moving"] > 0
    assert 0.0 <= result["ghost_share"] < 0.5  # most reported tracks are true people and AGVs
    assert 0.0 < result["tracked_share"] <= 1.0
    assert result["velocity_error_mps"]["median"] < 0.6
    # a tracker that reports nothing moving: no ghosts to count, nothing tracked
    silent = tracker_quality(envs=4, steps=20, density="high", randomization="nominal", overrides={"min_age": 10**6})
    assert silent["reported"] == 0 and silent["ghost_share"] is None and silent["tracked_share"] == 0.0


def test_bad_settings_are_one_line_errors_with_exit_2():
    for args in (["alpha=0"], ["min_age=x"], ["--steps", "0"]):
        done = subprocess.run(
            [sys.executable, str(ROOT / "tools" / "tracker_quality.py"), *args], capture_output=True, text=True
        )
        assert done.returncode == 2, args
        assert "Traceback" not in done.stderr and "error: " in done.stderr.strip().splitlines()[-1], done.stderr
