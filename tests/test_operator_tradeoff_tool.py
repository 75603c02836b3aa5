"""tools/operator_tradeoff.py: one point per evaluation folder, the png and the json, and its one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from warehouse_mj.bench import pursuit_actions
from warehouse_mj.evaluation.metrics import summarize
from warehouse_mj.evaluation.runner import EPISODES_FILE, EvalSpec, read_episodes, run_evaluation

TOOL = Path(__file__).resolve().parent.parent / "tools" / "operator_tradeoff.py"


class Pursuit:
    """A stand-in policy: the benchmark's pursuit controller, its speed scaled (a careful one is slower)."""

    def __init__(self, robot, speed_scale: float) -> None:
        self.robot = robot
        self.speed_scale = speed_scale

    def reset(self, done):
        pass

    def act(self, obs, state=None):
        actions = pursuit_actions(obs, self.robot)
        actions[:, 0] *= self.speed_scale
        return actions


@pytest.fixture(scope="module")
def evaluations(tmp_path_factory) -> dict[str, Path]:
    """Two tiny evaluations by the harness: a brisk policy counted with day_shift, a careful one with night_shift."""
    import warehouse_mj.policies as policies

    root = tmp_path_factory.mktemp("evaluations")
    scales = {"brisk": 1.0, "careful": 0.7}
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(policies, "load_policy", lambda spec, n, robot, period: Pursuit(robot, scales[spec]))
        patch.setattr(EvalSpec, "policy_name", property(lambda self: self.policy))
        for policy, preset in (("brisk", "day_shift"), ("careful", "night_shift")):
            spec = EvalSpec(
                policy=policy,
                episodes=4,
                densities=("low",),
                randomization="nominal",
                seed=3,
                layout_preset="small",
                envs_per_worker=4,
                near_miss=preset,
            )
            run_evaluation(spec, root / policy, resume=False, workers=1, progress=False)
    return {name: root / name for name in scales}


def _tool(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *map(str, args)], capture_output=True, text=True)


def test_one_point_per_folder_with_the_summary_s_numbers(evaluations, tmp_path):
    out = tmp_path / "plots" / "tradeoff.png"
    result = _tool(evaluations["brisk"], evaluations["careful"], "--out", out)
    assert result.returncode == 0, result.stderr
    printed = [json.loads(line) for line in result.stdout.splitlines()]
    written = json.loads(out.with_suffix(".json").read_text())["points"]
    assert printed == written and len(written) == 2
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert not list(out.parent.glob(".*.tmp"))  # written through the atomic rename
    for point, name, preset in zip(written, ("brisk", "careful"), ("day_shift", "night_shift"), strict=True):
        records = read_episodes(evaluations[name] / EPISODES_FILE)
        (row,) = summarize(records)
        assert point["label"] == f"{name} (near-miss {preset})"
        assert (point["policy"], point["near_miss_preset"], point["density"]) == (name, preset, "low")
        assert point["episodes"] == 4
        successes = [r["time_s"] for r in records if r["outcome"] == "success"]
        assert point["successes"] == len(successes) > 0
        assert point["transit_time_s"] == pytest.approx(np.mean(successes))
        clearances = [r["min_person_clearance_m"] for r in records]
        assert point["min_person_clearance_episodes"] == 4
        assert point["mean_min_person_clearance_m"] == pytest.approx(np.mean(clearances))
        for key in ("transit_time_s_ci", "mean_min_person_clearance_m_ci"):
            assert point[key] == pytest.approx(row[key])
            assert point[key][0] <= point[key.removesuffix("_ci")] <= point[key][1]
    assert written[0]["transit_time_s"] < written[1]["transit_time_s"]  # the careful one is slower
    # paired on the same seeded episodes: careful minus brisk, episode by episode
    assert "paired" not in written[0]
    paired = written[1]["paired"]
    assert paired["against"] == str(evaluations["brisk"]) and paired["episodes"] == 4
    brisk, careful = (
        {r["episode"]: r for r in read_episodes(evaluations[n] / EPISODES_FILE)} for n in ("brisk", "careful")
    )
    both = [e for e in brisk if brisk[e]["outcome"] == careful[e]["outcome"] == "success"]
    transit = paired["transit_time_s"]
    assert transit["episodes"] == len(both) > 0
    assert transit["mean"] == pytest.approx(np.mean([careful[e]["time_s"] - brisk[e]["time_s"] for e in both]))
    assert transit["mean"] > 0 and transit["ci"][0] <= transit["mean"] <= transit["ci"][1]
    assert paired["min_person_clearance_m"]["episodes"] == 4 and paired["collision_rate"]["episodes"] == 4


def test_folders_without_shared_episodes_cannot_be_paired(evaluations, tmp_path):
    other = tmp_path / "other_seed"
    other.mkdir()
    records = read_episodes(evaluations["careful"] / EPISODES_FILE)
    (other / EPISODES_FILE).write_text("".join(json.dumps({**r, "seed": 99}) + "\n" for r in records))
    out = tmp_path / "out.png"
    result = _tool(evaluations["brisk"], other, "--out", out)
    assert result.returncode == 2 and "nothing to pair" in result.stderr and result.stderr.count("\n") == 1
    assert not out.exists()


def test_labels_and_a_density_chosen_from_several(evaluations, tmp_path):
    mixed = tmp_path / "two_densities"
    mixed.mkdir()
    records = read_episodes(evaluations["brisk"] / EPISODES_FILE)
    others = [{**r, "density": "medium"} for r in records]
    (mixed / EPISODES_FILE).write_text("".join(json.dumps(r) + "\n" for r in records + others))
    out = tmp_path / "tradeoff.png"
    result = _tool(mixed, evaluations["careful"], "--out", out, "--density", "low", "--labels", "A, B")
    assert result.returncode == 0, result.stderr
    points = json.loads(out.with_suffix(".json").read_text())["points"]
    assert [p["label"] for p in points] == ["A", "B"]
    alone = _tool(evaluations["brisk"], "--out", tmp_path / "alone.png")
    assert points[0]["transit_time_s"] == json.loads(alone.stdout)["transit_time_s"]  # the medium copies left out


@pytest.mark.parametrize(
    "case, message",
    [
        ("missing", "no such folder"),
        ("empty", "holds no episodes"),
        ("two_densities", "choose one with --density"),
        ("labels", "--labels needs 2"),
        ("not_png", "must name a .png"),
        ("absent_density", "no episodes at density high"),
    ],
)
def test_bad_input_gets_a_one_line_error_and_writes_nothing(evaluations, tmp_path, case, message):
    empty = tmp_path / "empty"
    empty.mkdir()
    two = tmp_path / "two"
    two.mkdir()
    records = read_episodes(evaluations["brisk"] / EPISODES_FILE)
    (two / EPISODES_FILE).write_text("".join(json.dumps({**r, "density": d}) + "\n" for r in records for d in "ab"))
    out = tmp_path / "out.png"
    good = [evaluations["brisk"], evaluations["careful"]]
    args = {
        "missing": [tmp_path / "nowhere", evaluations["careful"], "--out", out],
        "empty": [empty, "--out", out],
        "two_densities": [two, "--out", out],
        "labels": [*good, "--out", out, "--labels", "only one"],
        "not_png": [*good, "--out", tmp_path / "out.svg"],
        "absent_density": [*good, "--out", out, "--density", "high"],
    }[case]
    result = _tool(*args)
    assert result.returncode == 2
    assert message in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert not out.exists() and not out.with_suffix(".json").exists()
