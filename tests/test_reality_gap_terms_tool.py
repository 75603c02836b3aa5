"""tools/reality_gap_terms.py: nominal with one group of terms at reality_gap's range, measured per group."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

TOOLS = Path(__file__).resolve().parent.parent / "tools"
sys.path.insert(0, str(TOOLS))

from reality_gap_terms import GROUPS, group_preset, preset_ranges  # noqa: E402


def test_a_group_takes_reality_gap_s_ranges_and_keeps_nominal_s_elsewhere():
    nominal, gap = preset_ranges("nominal"), preset_ranges("reality_gap")
    drive = group_preset(nominal, gap, GROUPS["drive"])
    assert drive["floor_friction_scale"] == gap["floor_friction_scale"] == [0.45, 0.55]
    assert drive["payload_kg"] == gap["payload_kg"] and drive["motor_strength_scale"] == gap["motor_strength_scale"]
    assert drive["lidar_latency_ms"] == nominal["lidar_latency_ms"] != gap["lidar_latency_ms"]
    assert set(drive) == set(nominal)
    every_term = {term for terms in GROUPS.values() for term in terms}
    assert every_term == set(nominal), "the groups cover every randomization term"


def test_one_line_per_group_between_nominal_and_the_whole_gap(tmp_path):
    tool = [sys.executable, str(TOOLS / "reality_gap_terms.py"), "dwa"]
    args = ["--episodes", "2", "--groups", "motor", "--layout-seeds", "0"]
    result = subprocess.run([*tool, *args], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    assert [line["group"] for line in lines] == ["nominal", "motor", "reality_gap"]
    assert lines[1]["terms"] == ["motor_strength_scale"]
    assert all(0.0 <= line["success_rate"] <= 1.0 for line in lines)
    refused = subprocess.run([*tool, "--seed", "0"], capture_output=True, text=True, timeout=60)
    assert refused.returncode == 2 and refused.stderr.startswith("error: ") and refused.stderr.count("\n") == 1


def test_written_presets_load_as_the_groups_for_the_evaluation_cli(tmp_path):
    from warehouse_mj.randomization import RandomizationPreset

    tool = [sys.executable, str(TOOLS / "reality_gap_terms.py")]
    result = subprocess.run(
        [*tool, "--write-presets", str(tmp_path / "gap"), "--groups", "drive", "latency"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [str(tmp_path / "gap" / f"gap_{g}.yaml") for g in ("drive", "latency")]
    nominal, gap = preset_ranges("nominal"), preset_ranges("reality_gap")
    for group in ("drive", "latency"):
        loaded = RandomizationPreset.load(str(tmp_path / "gap" / f"gap_{group}.yaml")).ranges
        assert {term: list(bounds) for term, bounds in loaded.items()} == group_preset(nominal, gap, GROUPS[group])
    (tmp_path / "file").write_text("")
    for args in (["dwa", "--write-presets", str(tmp_path / "x")], ["--write-presets", str(tmp_path / "file")], []):
        refused = subprocess.run([*tool, *args], capture_output=True, text=True, timeout=120)
        assert refused.returncode == 2 and refused.stderr.startswith("error: ") and refused.stderr.count("\n") == 1
