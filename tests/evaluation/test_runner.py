"""The evaluation runner: paired episodes, JSONL records, resume, reports and the CLI."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from warehouse_mj.bench import pursuit_actions
from warehouse_mj.errors import UserError
from warehouse_mj.evaluation import runner
from warehouse_mj.evaluation.episode_set import EVAL_LAYOUT_SEED_BASE, episode_set
from warehouse_mj.evaluation.report import write_report
from warehouse_mj.evaluation.runner import EvalSpec, read_episodes, run_evaluation


class Scripted:
    """A stand-in policy for tests: steer to the subgoal at a chosen speed."""

    def __init__(self, name: str, speed: float) -> None:
        self.name = name
        self.speed = speed

    def reset(self, done):
        pass

    def act(self, obs, state=None):
        heading = obs["proprio"][:, 3].astype(float)
        return np.stack([np.full(len(heading), self.speed), np.clip(2 * heading, -2, 2)], axis=1)


@pytest.fixture
def scripted(monkeypatch):
    import warehouse_mj.policies as policies

    def load(spec, num_envs, robot, period):
        return {"slow": Scripted("slow", 0.4), "fast": Scripted("fast", 1.2), "stand": Scripted("stand", 0.0)}[spec]

    monkeypatch.setattr(policies, "load_policy", load)
    monkeypatch.setattr(EvalSpec, "policy_name", property(lambda self: self.policy))


def _spec(policy: str, episodes: int = 6) -> EvalSpec:
    return EvalSpec(
        policy=policy,
        episodes=episodes,
        densities=("low",),
        randomization="nominal",
        seed=3,
        layout_preset="small",
        envs_per_worker=3,
    )


def test_episode_sets_use_evaluation_layouts_only():
    episodes = episode_set(0, "high", 25)
    assert {e.layout_seed for e in episodes} == {EVAL_LAYOUT_SEED_BASE + k for k in range(10)}
    assert [e.number for e in episodes] == list(range(25))
    assert episode_set(0, "high", 25) == episodes
    assert episode_set(1, "high", 25) != episodes


def test_two_policies_get_identical_episodes(tmp_path, scripted):
    run_evaluation(_spec("slow"), tmp_path / "a", resume=False, workers=1, progress=False)
    run_evaluation(_spec("fast"), tmp_path / "b", resume=False, workers=1, progress=False)
    a = {r["episode"]: r for r in read_episodes(tmp_path / "a" / "episodes.jsonl")}
    b = {r["episode"]: r for r in read_episodes(tmp_path / "b" / "episodes.jsonl")}
    assert sorted(a) == sorted(b) == list(range(6))
    for k in a:
        for key in ("layout_seed", "env_episode_index", "start", "goal", "route_length_m", "randomization"):
            assert a[k][key] == b[k][key], key
        assert a[k]["trajectory"][0][:4] == b[k]["trajectory"][0][:4]  # same start pose
    assert any(a[k]["trajectory"] != b[k]["trajectory"] for k in a)  # but they drove differently


def test_slots_finishing_together_near_the_end_of_the_queue(tmp_path, scripted, monkeypatch):
    """Regression: three slots ending in one step with one episode left asked the queue for three."""
    import functools

    from warehouse_mj.env.config import EnvConfig

    # standing still, every episode times out after the same 1 s (the route term vanishes)
    same_timeout = functools.partial(EnvConfig, timeout_base_s=1.0, timeout_speed_fraction=1e9)
    monkeypatch.setattr(runner, "EnvConfig", same_timeout)
    monkeypatch.setattr(runner, "episode_set", functools.partial(episode_set, layouts=1))  # one task of 4
    run_evaluation(_spec("stand", episodes=4), tmp_path / "run", resume=False, workers=1, progress=False)
    records = read_episodes(tmp_path / "run" / "episodes.jsonl")
    assert sorted(r["episode"] for r in records) == [0, 1, 2, 3]
    assert {r["outcome"] for r in records} == {"timeout"}


def test_records_have_every_field_and_agree_with_the_summary(tmp_path, scripted):
    out = tmp_path / "run"
    run_evaluation(_spec("fast"), out, resume=False, workers=1, progress=False)
    records = read_episodes(out / "episodes.jsonl")
    for r in records:
        for key in (
            "policy",
            "density",
            "episode",
            "layout_seed",
            "outcome",
            "time_s",
            "near_misses",
            "min_clearance_m",
            "min_person_clearance_m",
            "path_length_m",
            "smoothness_mean_abs_yaw_accel_radps2",
            "trajectory",
            "people_behaviour",
            "attentive_fraction",
            "collision",
        ):
            assert key in r
        assert r["outcome"] in {"success", "collision", "timeout"}
        assert r["people_behaviour"] == "mixed" and r["attentive_fraction"] == 0.75
        assert (r["collision"] is not None) == (r["outcome"] == "collision")
        if r["collision"] is not None:
            assert r["collision"]["with"] in {"person", "agv", "debris", "static"}
        traj = np.array(r["trajectory"])
        assert traj.shape[1] == 7
        assert traj[-1, 0] == pytest.approx(r["time_s"], abs=1e-3)
        assert np.all(np.diff(traj[:, 0]) > 0)
        assert traj[:, 6].min() == pytest.approx(r["min_clearance_m"], abs=2e-3)
        # people at low density: to people is at least to anything, and at most the sensors' 5 m
        assert r["min_clearance_m"] <= r["min_person_clearance_m"] <= 5.0
        assert r["min_person_clearance_m"] == round(r["min_person_clearance_m"], 3)
    rows = write_report(records, out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["rows"] == json.loads(json.dumps(rows))
    row = summary["rows"][0]
    assert row["episodes"] == len(records)
    assert row["success_rate"] == pytest.approx(np.mean([r["outcome"] == "success" for r in records]))
    assert row["near_misses_per_episode"] == pytest.approx(np.mean([r["near_misses"] for r in records]))
    assert row["min_person_clearance_episodes"] == len(records)
    assert row["mean_min_person_clearance_m"] == pytest.approx(np.mean([r["min_person_clearance_m"] for r in records]))
    table = (out / "table.md").read_text()
    assert "| fast | nominal | mixed | 6 |" in table
    for plot in (
        "success_rate_vs_density.png",
        "collision_rate_vs_density.png",
        "near_misses_per_episode_vs_density.png",
    ):
        assert (out / "plots" / plot).read_bytes()[:4] == b"\x89PNG"
    assert list((out / "plots").glob("heatmap_fast_*.png"))


def test_a_protective_field_s_share_of_each_episode_is_recorded_and_summarized(tmp_path, scripted, monkeypatch):
    import warehouse_mj.policies as policies
    from warehouse_mj.planners.protective_field import ProtectiveField, ProtectiveFieldConfig

    plain = policies.load_policy

    def load(spec, num_envs, robot, period):
        if spec == "field:fast":
            return ProtectiveField(Scripted("field:fast", 1.2), robot, ProtectiveFieldConfig.worst_case(robot, period))
        return plain(spec, num_envs, robot, period)

    monkeypatch.setattr(policies, "load_policy", load)
    fielded, bare = tmp_path / "field", tmp_path / "bare"
    run_evaluation(_spec("field:fast"), fielded, resume=False, workers=1, progress=False)
    run_evaluation(_spec("fast"), bare, resume=False, workers=1, progress=False)
    records = read_episodes(fielded / "episodes.jsonl")
    shares = [r["field_cut_share"] for r in records]
    assert all(0.0 <= s <= 1.0 for s in shares) and max(shares) > 0.0  # 1.2 m/s toward racks: the field caps some
    assert len(set(shares)) > 1  # counted per episode, not over the policy's life
    brakes = [r["field_brake_share"] for r in records]
    assert all(0.0 <= b <= s for b, s in zip(brakes, shares, strict=True)) and max(brakes) > 0.0
    row = write_report(records, fielded)[0]
    assert row["field_cut_share"] == pytest.approx(np.mean(shares))
    assert row["field_brake_share"] == pytest.approx(np.mean(brakes))
    bare_records = read_episodes(bare / "episodes.jsonl")
    assert all("field_cut_share" not in r and "field_brake_share" not in r for r in bare_records)
    bare_row = write_report(bare_records, bare)[0]
    assert bare_row["field_cut_share"] is None and bare_row["field_brake_share"] is None


def test_an_interrupted_run_keeps_its_episodes_and_resume_finishes_it(tmp_path, scripted, monkeypatch):
    out = tmp_path / "run"
    spec = _spec("fast", episodes=8)
    real = runner.run_task
    calls = {"n": 0}

    def dies_on_second_task(task):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(runner, "TASK_EPISODES", 3)
    monkeypatch.setattr(runner, "run_task", dies_on_second_task)
    with pytest.raises(KeyboardInterrupt):
        run_evaluation(spec, out, resume=False, workers=1, progress=False)
    kept = read_episodes(out / "episodes.jsonl")
    assert 0 < len(kept) < 8
    with open(out / "episodes.jsonl", "a") as handle:  # a torn line from an interrupted write
        handle.write('{"policy": "fast", "dens')
    with pytest.raises(UserError, match="--resume"):
        run_evaluation(spec, out, resume=False, workers=1, progress=False)
    monkeypatch.setattr(runner, "run_task", real)
    run_evaluation(spec, out, resume=True, workers=1, progress=False)
    records = read_episodes(out / "episodes.jsonl")
    assert sorted(r["episode"] for r in records) == list(range(8))


def test_resume_refuses_a_run_made_with_other_settings(tmp_path, scripted):
    """A table must not mix two versions of a randomization file (or policy, or robot)."""
    ranges = tmp_path / "shift.yaml"
    ranges.write_text("lidar_noise_std_m: [0.0, 0.01]\n")
    spec = dataclasses.replace(_spec("fast", episodes=2), randomization=str(ranges))
    out = tmp_path / "run"
    run_evaluation(spec, out, resume=False, workers=1, progress=False)
    first = read_episodes(out / "episodes.jsonl")
    assert len({r["run_fingerprint"] for r in first}) == 1
    run_evaluation(spec, out, resume=True, workers=1, progress=False)  # unchanged: nothing left to do
    assert read_episodes(out / "episodes.jsonl") == first
    ranges.write_text("lidar_noise_std_m: [0.0, 0.05]\n")
    with pytest.raises(UserError, match="other settings"):
        run_evaluation(dataclasses.replace(spec, episodes=4), out, resume=True, workers=1, progress=False)
    assert read_episodes(out / "episodes.jsonl") == first


NEAR_MISS_DEFAULT = "alpha: 1.0\nbeta_per_m: 3.0\nreaction_time_s: 0.3\nbuffer_m: 0.3\nttc_limit_s: 2.0\n"


def test_resume_refuses_a_run_made_with_other_near_miss_settings(tmp_path, scripted):
    """The near-miss settings set the event threshold of the counts: a table must not mix two."""
    settings = tmp_path / "site.yaml"
    settings.write_text(NEAR_MISS_DEFAULT)
    spec = dataclasses.replace(_spec("fast", episodes=2), near_miss=str(settings))
    out = tmp_path / "run"
    run_evaluation(spec, out, resume=False, workers=1, progress=False)
    first = read_episodes(out / "episodes.jsonl")
    assert {r["near_miss_preset"] for r in first} == {"site"}
    more = dataclasses.replace(spec, episodes=4)
    with pytest.raises(UserError, match="other settings"):
        run_evaluation(dataclasses.replace(more, near_miss="day_shift"), out, resume=True, workers=1, progress=False)
    settings.write_text(NEAR_MISS_DEFAULT + "event_clearance_m: 0.4\n")
    with pytest.raises(UserError, match="other settings"):
        run_evaluation(more, out, resume=True, workers=1, progress=False)
    assert read_episodes(out / "episodes.jsonl") == first


def test_eval_near_miss_on_the_command_line(tmp_path):
    """`eval --near-miss` names the preset in the records, and --resume refuses another one."""
    out = tmp_path / "run"
    args = ["--policy", "dwa", "--episodes", "1", "--density", "none", "--layout", "small", "--workers", "1"]
    args += ["--envs-per-worker", "1", "--no-progress", "--out", str(out)]

    def run_eval(*extra):
        command = [sys.executable, "-m", "warehouse_mj.cli", "eval", *args, *extra]
        return subprocess.run(command, capture_output=True, text=True)

    result = run_eval("--near-miss", "night_shift")
    assert result.returncode == 0, result.stderr
    (record,) = read_episodes(out / "episodes.jsonl")
    assert record["near_miss_preset"] == "night_shift"
    assert record["min_person_clearance_m"] is None  # density none: nobody to keep clear of
    result = run_eval("--near-miss", "day_shift", "--resume")
    assert result.returncode == 2 and "other settings" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert read_episodes(out / "episodes.jsonl") == [record]


def test_the_fingerprint_follows_the_near_miss_values_not_their_name(tmp_path):
    base = runner.run_fingerprint(_spec("dwa"))
    assert _spec("dwa").near_miss == "default"
    copy = tmp_path / "copy_of_default.yaml"
    copy.write_text(NEAR_MISS_DEFAULT)
    assert runner.run_fingerprint(dataclasses.replace(_spec("dwa"), near_miss=str(copy))) == base
    copy.write_text(NEAR_MISS_DEFAULT.replace("alpha: 1.0", "alpha: 1.1"))
    assert runner.run_fingerprint(dataclasses.replace(_spec("dwa"), near_miss=str(copy))) != base
    assert runner.run_fingerprint(dataclasses.replace(_spec("dwa"), near_miss="night_shift")) != base


def test_the_near_miss_preset_reaches_every_worker_environment(tmp_path, scripted, monkeypatch):
    from warehouse_mj.env.config import EnvConfig

    asked = []

    def recording(**options):
        if "threads" in options:  # a worker's environment (the fingerprint builds a default config too)
            asked.append(options.get("near_miss"))
        return EnvConfig(**options)

    monkeypatch.setattr(runner, "EnvConfig", recording)
    monkeypatch.setattr(runner, "TASK_EPISODES", 2)
    spec = dataclasses.replace(_spec("fast", episodes=4), near_miss="day_shift")
    run_evaluation(spec, tmp_path / "run", resume=False, workers=1, progress=False)
    assert len(asked) >= 2 and set(asked) == {"day_shift"}
    assert {r["near_miss_preset"] for r in read_episodes(tmp_path / "run" / "episodes.jsonl")} == {"day_shift"}


def test_the_fingerprint_follows_the_dwa_settings_and_the_policy_file(tmp_path, monkeypatch):
    import warehouse_mj.planners.dwa as dwa

    base = runner.run_fingerprint(_spec("dwa"))
    assert runner.run_fingerprint(_spec("dwa")) == base
    monkeypatch.setattr(dwa.DWAConfig, "__init__", _with_horizon(dwa.DWAConfig.__init__, 1.0))
    assert runner.run_fingerprint(_spec("dwa")) != base
    policy = tmp_path / "policy.onnx"
    policy.write_bytes(b"one")
    one = runner.run_fingerprint(_spec(str(policy)))
    policy.write_bytes(b"two")
    assert runner.run_fingerprint(_spec(str(policy))) != one


def test_the_fingerprint_follows_the_protective_field_and_the_policy_inside_it(tmp_path, monkeypatch):
    import warehouse_mj.planners.protective_field as protective_field

    fielded = runner.run_fingerprint(_spec("field:dwa"))
    assert fielded != runner.run_fingerprint(_spec("dwa"))
    assert fielded != runner.run_fingerprint(_spec("field:dwa_worst_case"))
    policy = tmp_path / "policy.onnx"
    policy.write_bytes(b"one")
    one = runner.run_fingerprint(_spec(f"field:{policy}"))
    policy.write_bytes(b"two")
    assert runner.run_fingerprint(_spec(f"field:{policy}")) != one
    wider = protective_field.ProtectiveFieldConfig.worst_case.__func__

    def with_wide_buffer(cls, robot, control_period_s, mass_scale=1.1):
        return dataclasses.replace(wider(cls, robot, control_period_s, mass_scale), buffer_m=0.3)

    monkeypatch.setattr(protective_field.ProtectiveFieldConfig, "worst_case", classmethod(with_wide_buffer))
    assert runner.run_fingerprint(_spec("field:dwa")) != fielded


def _with_horizon(init, horizon_s):
    def patched(self, *args, **kwargs):
        kwargs.setdefault("sim_time_s", horizon_s)
        init(self, *args, **kwargs)

    return patched


def test_compare_merges_runs_and_reports_the_reality_gap(tmp_path):
    def rec(randomization, outcome, number):
        return {
            "policy": "dwa",
            "randomization_preset": randomization,
            "density": "high",
            "episode": number,
            "outcome": outcome,
            "time_s": 30.0,
            "near_misses": 1,
            "min_clearance_m": 0.4,
            "layout_seed": 1000000,
            "layout_preset": "small",
            "smoothness_mean_abs_yaw_accel_radps2": 1.0,
            "fault": False,
            "trajectory": [[0, 5, 5, 0, 0, 0, 1.0], [0.1, 5.1, 5, 0, 1, 0, 1.0]],
        }

    for name, outcomes in (
        ("nominal", ["success"] * 8 + ["collision"] * 2),
        ("reality_gap", ["success"] * 5 + ["collision"] * 5),
    ):
        folder = tmp_path / name
        folder.mkdir()
        with open(folder / "episodes.jsonl", "w") as handle:
            for k, outcome in enumerate(outcomes):
                handle.write(json.dumps(rec(name, outcome, k)) + "\n")
    out = tmp_path / "merged"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "warehouse_mj.cli",
            "eval",
            "--compare",
            str(tmp_path / "nominal"),
            str(tmp_path / "reality_gap"),
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["rows"]) == 2
    gap = summary["reality_gap"][0]
    assert gap["randomization"] == "reality_gap"
    assert gap["success_rate"] == pytest.approx(-0.3) and gap["collision_rate"] == pytest.approx(0.3)
    assert "Reality gap" in (out / "table.md").read_text()


def test_compare_refuses_folders_of_two_layout_presets(tmp_path):
    """A row does not say its layout: small and medium episodes of one policy would be pooled."""
    folders = []
    for preset in ("small", "medium"):
        folder = tmp_path / preset
        folder.mkdir()
        record = {"policy": "dwa", "randomization_preset": "nominal", "density": "high", "episode": 0,
                  "outcome": "success", "time_s": 30.0, "near_misses": 0, "layout_seed": 1000000,
                  "layout_preset": preset}  # fmt: skip
        (folder / "episodes.jsonl").write_text(json.dumps(record) + "\n")
        folders.append(str(folder))
    out = tmp_path / "merged"
    result = subprocess.run(
        [sys.executable, "-m", "warehouse_mj.cli", "eval", "--compare", *folders, "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert f"{folders[1]} the medium and {folders[0]} the small layouts' episodes" in result.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    "args",
    [
        ["eval", "--policy", "nonsense", "--out", "OUT"],
        ["eval", "--policy", "missing.pt", "--out", "OUT"],
        ["eval", "--policy", "dwa", "--episodes", "0", "--out", "OUT"],
        ["eval", "--policy", "dwa", "--density", "low,rush", "--out", "OUT"],
        ["eval", "--policy", "dwa", "--randomization", "chaos", "--out", "OUT"],
        ["eval", "--policy", "dwa", "--near-miss", "weekend", "--out", "OUT"],
        ["eval", "--policy", "dwa", "--near-miss", "BAD_YAML", "--out", "OUT"],
        ["eval", "--policy", "dwa", "--near-miss", "NOWHERE", "--out", "OUT"],
        ["eval", "--policy", "dwa", "--layout", "huge", "--out", "OUT"],
        ["eval", "--policy", "dwa", "--seed", "-1", "--out", "OUT"],
        ["eval", "--compare", "NOWHERE", "--out", "OUT"],
        ["eval", "--out", "OUT"],
    ],
)
def test_eval_bad_arguments(tmp_path, args):
    (tmp_path / "BAD_YAML").write_text("alpha: [1, 2\n")
    args = [str(tmp_path / a) if a in ("OUT", "NOWHERE", "BAD_YAML") else a for a in args]
    result = subprocess.run([sys.executable, "-m", "warehouse_mj.cli", *args], capture_output=True, text=True)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert not (tmp_path / "OUT").exists()


def test_pursuit_is_a_usable_stand_in():
    assert callable(pursuit_actions)


def test_the_people_behaviour_is_recorded_and_in_the_fingerprint(tmp_path, scripted):
    spec = dataclasses.replace(_spec("fast", episodes=2), people="oblivious")
    assert runner.run_fingerprint(spec) != runner.run_fingerprint(_spec("fast", episodes=2))
    out = tmp_path / "run"
    run_evaluation(spec, out, resume=False, workers=1, progress=False)
    records = read_episodes(out / "episodes.jsonl")
    assert {r["people_behaviour"] for r in records} == {"oblivious"}
    assert {r["attentive_fraction"] for r in records} == {0.0}
    # resuming the folder with the default mix runs the mixed episodes beside, never into, the oblivious rows
    run_evaluation(_spec("fast", episodes=2), out, resume=True, workers=1, progress=False)
    both = read_episodes(out / "episodes.jsonl")
    assert sorted(r["people_behaviour"] for r in both) == ["mixed", "mixed", "oblivious", "oblivious"]
    rows = write_report(both, out)
    assert {r["people"] for r in rows} == {"mixed", "oblivious"}


def test_generic_policy_file_names_take_their_folder_name():
    def name(policy: str) -> str:
        return EvalSpec(policy=policy, episodes=1, densities=("low",), randomization="nominal", seed=0).policy_name

    assert name("dwa") == "dwa"
    assert name("runs/near_miss/model_849.pt") == "model_849"
    assert name("runs/near_miss/best.onnx") == "near_miss"
    assert name("training/policies/binary/policy.onnx") == "binary"
    assert name("training/policies/binary/checkpoint.pt") == "binary"
    assert name("my_policy.onnx") == "my_policy"


def test_the_fingerprint_of_privileged_dwa_follows_its_settings(monkeypatch):
    """Records of an older ground-truth planner are not resumed into a newer one's table."""
    from warehouse_mj.planners import privileged_dwa

    base = runner.run_fingerprint(_spec("privileged_dwa"))
    assert base != runner.run_fingerprint(_spec("dwa"))
    changed = dataclasses.replace(privileged_dwa.PrivilegedDWAConfig(), escape_drive_s=0.5)
    monkeypatch.setattr(privileged_dwa, "PrivilegedDWAConfig", lambda: changed)
    assert runner.run_fingerprint(_spec("privileged_dwa")) != base


def test_the_fingerprint_of_tracked_dwa_follows_its_tracker_s_settings(monkeypatch):
    from warehouse_mj.planners import scan_tracks

    base = runner.run_fingerprint(_spec("tracked_dwa"))
    assert base not in (runner.run_fingerprint(_spec("privileged_dwa")), runner.run_fingerprint(_spec("dwa")))
    changed = dataclasses.replace(scan_tracks.TrackerConfig(), min_age=5)
    monkeypatch.setattr(scan_tracks, "TrackerConfig", lambda: changed)
    assert runner.run_fingerprint(_spec("tracked_dwa")) != base
