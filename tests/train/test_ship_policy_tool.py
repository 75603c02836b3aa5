"""tools/ship_policy.py on tiny runs: the folder, its card, a re-ship over it, a DDPG run, and bad input."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from warehouse_mj.deploy import OnnxGraph
from warehouse_mj_train.presets import PRESETS_DIR

TOOL = Path(__file__).resolve().parents[2] / "tools" / "ship_policy.py"
CLI = [sys.executable, "-m", "warehouse_mj.cli"]


def _small_preset(tmp_path: Path) -> Path:
    """near_miss on a small layout with 8-step rollouts: a training iteration in a fraction of a second."""
    values = yaml.safe_load((PRESETS_DIR / "near_miss.yaml").read_text())
    values["env"].update(layout_preset="small", layout_seeds=[3])
    values["rollout_steps"] = 8
    values["ppo"]["num_mini_batches"] = 2
    path = tmp_path / "small_near_miss.yaml"
    path.write_text(yaml.safe_dump(values))
    return path


def _run(*args: str) -> None:
    result = subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr


def _ship(run: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), str(run), *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    """Two PPO iterations of 4 environments, a checkpoint after each, and a 2-episode evaluation of the end."""
    tmp = tmp_path_factory.mktemp("tiny")
    run = tmp / "run"
    _run("train", "--preset", str(_small_preset(tmp)), "--iterations", "2", "--checkpoint-every", "1",
         "--envs", "4", "--no-progress", "--out", str(run))  # fmt: skip
    _run("eval", "--policy", str(run / "policy.onnx"), "--episodes", "2", "--density", "low", "--layout", "small",
         "--workers", "1", "--no-progress", "--out", str(run / "eval"))  # fmt: skip
    return run


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir()}


def test_a_shipped_folder_holds_the_export_the_checkpoint_and_a_card_of_the_runs_facts(tiny_run, tmp_path):
    policies = tmp_path / "policies"
    result = _ship(tiny_run, "--checkpoint", "model_1.pt", "--name", "tiny", "--policies-dir", str(policies),
                   "--eval-summary", str(tiny_run / "eval" / "summary.json"), "--note", "a test run")  # fmt: skip
    assert result.returncode == 0, result.stderr
    folder = policies / "tiny"
    assert sorted(p.name for p in policies.iterdir()) == ["tiny"]  # nothing staged is left beside it
    assert sorted(_files(folder)) == ["card.json", "checkpoint.pt", "model_card.md", "policy.onnx", "settings.json"]
    assert (folder / "checkpoint.pt").read_bytes() == (tiny_run / "model_1.pt").read_bytes()

    card = json.loads((folder / "card.json").read_text())
    for name, facts in card["files"].items():
        assert facts["sha256"] == hashlib.sha256((folder / name).read_bytes()).hexdigest()
    assert (card["algorithm"], card["preset"], card["preset_shipped"]) == ("ppo", "small_near_miss", False)
    progress = [json.loads(line) for line in (tiny_run / "progress.jsonl").read_text().splitlines()]
    training = card["training"]
    assert training["iterations"] == 2 and training["env_steps"] == progress[-1]["env_steps"] == 2 * 4 * 8
    assert training["minutes"] == progress[-1]["minutes"] and training["seed"] == 0
    assert "--preset small_near_miss.yaml" in training["command"] and "--iterations 2" in training["command"]
    stretches = json.loads((tiny_run / "run_info.json").read_text())["stretches"]
    if stretches[0]["sha"]:  # a git checkout: the card names the commit the run recorded, not the shipping one
        assert card["commit"] == {"sha": stretches[0]["sha"][:7], "kind": "run"}
    else:
        assert card["commit"]["kind"] == "shipping"
    assert card["contract"]["deploy"]["action_high"] == [1.5, 2.0] and card["contract"]["control_period_s"] == 0.1
    (row,) = card["evaluation"]
    assert (row["policy"], row["density"], row["episodes"], row["seeds"]) == (
        "run",
        "low",
        2,
        [0],
    )  # eval names policy.onnx by its folder
    assert card["note"] == "a test run"

    text = (folder / "model_card.md").read_text()
    for fact in ("small_near_miss", "model_1.pt", "a test run", card["files"]["policy.onnx"]["sha256"],
                 "tiny/policy.onnx", "PolicyRunner.from_file", "v in [0, 1.5] m/s"):  # fmt: skip
        assert fact in text, fact
    assert "Not evaluated yet" not in text

    # The export is the checkpoint's: the trainer's own export of model_1.pt acts the same.
    shipped, trained = OnnxGraph(folder / "policy.onnx"), OnnxGraph(tiny_run / "policy.onnx")
    rng = np.random.default_rng(0)
    obs = {"scan": rng.random((5, 3, 360), dtype=np.float32), "proprio": rng.random((5, 4), dtype=np.float32)}
    np.testing.assert_allclose(shipped.run(obs), trained.run(obs), atol=1e-5, rtol=0)


def test_the_card_names_the_commits_the_run_recorded_or_else_the_shipping_one(tiny_run, tmp_path):
    import shutil

    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    first, later = "a" * 40, "b" * 40
    stretches = [{"sha": first, "dirty": False, "started_utc": "2026-12-15T10:00:00Z"},
                 {"sha": later, "dirty": False, "started_utc": "2026-12-15T11:00:00Z"}]  # fmt: skip
    (run / "run_info.json").write_text(json.dumps({"stretches": stretches}))
    policies = tmp_path / "policies"
    result = _ship(run, "--checkpoint", "model_1.pt", "--name", "resumed", "--policies-dir", str(policies))
    assert result.returncode == 0, result.stderr
    card = json.loads((policies / "resumed" / "card.json").read_text())
    assert card["commit"] == {"sha": "aaaaaaa", "kind": "run", "resumed_on": ["bbbbbbb"]}
    assert (
        "`aaaaaaa`, the commit the run started on (resumed on `bbbbbbb`)"
        in (policies / "resumed" / "model_card.md").read_text()
    )

    (run / "run_info.json").unlink()  # a run from before run_info.json: the shipping commit, labelled so
    result = _ship(run, "--checkpoint", "model_1.pt", "--name", "old", "--policies-dir", str(policies))
    assert result.returncode == 0, result.stderr
    assert json.loads((policies / "old" / "card.json").read_text())["commit"]["kind"] == "shipping"


def test_a_reship_replaces_the_folder_whole_and_a_failed_one_leaves_it(tiny_run, tmp_path):
    policies = tmp_path / "policies"
    where = ["--name", "tiny", "--policies-dir", str(policies)]
    assert _ship(tiny_run, "--checkpoint", "model_0.pt", *where).returncode == 0
    first = _files(policies / "tiny")
    assert b"Not evaluated yet." in first["model_card.md"]
    assert json.loads(first["card.json"])["training"]["iterations"] == 1

    assert _ship(tiny_run, "--checkpoint", "model_1.pt", *where).returncode == 0
    second = _files(policies / "tiny")
    assert json.loads(second["card.json"])["training"]["iterations"] == 2
    assert second["checkpoint.pt"] == (tiny_run / "model_1.pt").read_bytes() != first["checkpoint.pt"]
    assert sorted(p.name for p in policies.iterdir()) == ["tiny"]
    assert f"--out {tiny_run.as_posix()}" in json.loads(second["card.json"])["training"]["command"]

    assert _ship(tiny_run, "--checkpoint", "model_1.pt", *where, "--run-commit", "3604e6e").returncode == 0
    third = _files(policies / "tiny")
    assert json.loads(third["card.json"])["commit"] == {"sha": "3604e6e", "kind": "run"}
    assert b"`3604e6e`, the commit the run started on" in third["model_card.md"]

    corrupt = tiny_run.parent / "corrupt_run"
    corrupt.mkdir()
    (corrupt / "settings.json").write_bytes((tiny_run / "settings.json").read_bytes())
    (corrupt / "model_1.pt").write_bytes(b"not a checkpoint")
    failed = _ship(corrupt, "--checkpoint", "model_1.pt", *where)
    assert failed.returncode == 2 and "not a loadable PyTorch checkpoint" in failed.stderr
    assert _files(policies / "tiny") == third and sorted(p.name for p in policies.iterdir()) == ["tiny"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--run", "nowhere", "--checkpoint", "model_1.pt", "--name", "x"], "no training run at"),
        (["--checkpoint", "model_7.pt", "--name", "x"], "no checkpoint model_7.pt in"),
        (["--checkpoint", "model_1.pt", "--name", "../x"], "--name '../x'"),
        (["--checkpoint", "model_1.pt", "--name", "a b"], "--name 'a b'"),
        (["--checkpoint", "model_1.pt", "--name", ".hidden"], "--name '.hidden'"),
        (["--checkpoint", "model_1.pt", "--name", "x", "--eval-summary", "settings.json"], "not an evaluation summary"),
        (["--checkpoint", "model_1.pt", "--name", "x", "--eval-summary", "none.json"], "no evaluation summary.json at"),
        (["--checkpoint", "model_1.pt", "--name", "x", "--run-commit", "main~1"], "not a git commit id"),
    ],
)
def test_bad_input_is_one_line_and_exit_2_and_writes_nothing(tiny_run, tmp_path, args, message):
    run = tiny_run
    if args[0] == "--run":
        run, args = tmp_path / args[1], args[2:]
    args = [str(tiny_run / a) if a.endswith(".json") else a for a in args]
    policies = tmp_path / "policies"
    result = _ship(run, *args, "--policies-dir", str(policies))
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], result.stderr
    assert not policies.exists() or not any(policies.iterdir())


def test_a_ddpg_run_ships_its_own_export_of_its_last_checkpoint(tmp_path):
    from warehouse_mj_train.off_policy import OffPolicyTrainer
    from warehouse_mj_train.presets import load_training_preset

    values = yaml.safe_load((PRESETS_DIR / "ddpg_binary.yaml").read_text())
    values["env"].update(layout_preset="small", layout_seeds=[3])
    values.update(envs=4, minutes=0.03, checkpoint_minutes=0.015, torch_threads=1)
    values["ddpg"].update(buffer_size=2000, learning_starts=32, batch_size=16)
    preset = tmp_path / "small_ddpg.yaml"
    preset.write_text(yaml.safe_dump(values))
    run = tmp_path / "run"
    trainer = OffPolicyTrainer(load_training_preset(str(preset)), run)
    try:
        last = json.loads(trainer.train().read_text())
    finally:
        trainer.close()

    policies = tmp_path / "policies"
    result = _ship(run, "--checkpoint", last["model"], "--name", "ddpg", "--policies-dir", str(policies))
    assert result.returncode == 0, result.stderr
    folder = policies / "ddpg"
    assert (folder / "policy.onnx").read_bytes() == (run / "policy.onnx").read_bytes()
    assert (folder / "checkpoint.zip").read_bytes() == (run / last["model"]).read_bytes()
    card = json.loads((folder / "card.json").read_text())
    assert card["algorithm"] == "ddpg" and card["training"]["budget_unit"] == "minutes"
    assert card["training"]["env_steps"] == last["env_steps"] and card["training"]["gradient_steps"] > 0
    assert "--minutes 0.03" in card["training"]["command"]

    models = sorted(run.glob("model_*.zip"), key=lambda p: int(p.stem.split("_")[1]))
    assert len(models) >= 2 and models[-1].name == last["model"]  # a checkpoint every 0.015 min and at the end
    refused = _ship(run, "--checkpoint", models[0].name, "--name", "ddpg2", "--policies-dir", str(policies))
    assert refused.returncode == 2 and "exported from" in refused.stderr, refused.stderr
    assert not (policies / "ddpg2").exists()


def test_recard_rewrites_the_evaluation_and_keeps_every_shipped_file(tiny_run, tmp_path):
    policies = tmp_path / "policies"
    shipped = _ship(tiny_run, "--checkpoint", "model_1.pt", "--name", "tiny", "--policies-dir", str(policies))
    assert shipped.returncode == 0, shipped.stderr
    folder = policies / "tiny"
    before = _files(folder)
    assert json.loads(before["card.json"])["evaluation"] is None
    summary = tiny_run / "eval" / "summary.json"
    result = subprocess.run([sys.executable, str(TOOL), "--recard", str(folder), "--eval-summary", str(summary),
                             "--note", "measured again"], capture_output=True, text=True, timeout=300)  # fmt: skip
    assert result.returncode == 0, result.stderr
    after = _files(folder)
    for name in ("policy.onnx", "checkpoint.pt", "settings.json"):
        assert after[name] == before[name], name
    card = json.loads(after["card.json"])
    (row,) = card["evaluation"]
    expected = json.loads(summary.read_text())["rows"][0]
    assert row["success_rate"] == expected["success_rate"] and row["episodes"] == expected["episodes"]
    assert card["note"] == "measured again" and "measured again" in after["model_card.md"].decode()
    assert card["files"] == json.loads(before["card.json"])["files"]
    markdown = after["model_card.md"].decode()
    assert "| policy | density | layout |" in markdown
    assert f"| {row['density']} | {row['layout_preset']} |" in markdown

    # alone, --recard writes the markdown again from card.json and changes nothing else
    (folder / "model_card.md").write_text("stale")
    result = subprocess.run([sys.executable, str(TOOL), "--recard", str(folder)],
                            capture_output=True, text=True, timeout=300)  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert _files(folder) == after

    # weights that no longer match their card are not re-described
    (folder / "policy.onnx").write_bytes(b"other weights")
    result = subprocess.run([sys.executable, str(TOOL), "--recard", str(folder), "--eval-summary", str(summary)],
                            capture_output=True, text=True, timeout=300)  # fmt: skip
    assert result.returncode == 2 and "does not match its card" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_student_run_s_card_gives_its_distillation_stage_and_what_its_policy_reads(tmp_path):
    """near_miss_student's two stages: the DAgger stage's teacher, rounds, env steps and minutes, then PPO's."""
    values = yaml.safe_load((PRESETS_DIR / "near_miss_student.yaml").read_text())
    values["env"].update(layout_preset="small", layout_seeds=[3])
    values["rollout_steps"] = 8
    values["ppo"]["num_mini_batches"] = 2
    values["distill"].update(rounds=1, steps_per_round=20, epochs=1, critic_warmup_iterations=1)
    preset = tmp_path / "small_student.yaml"
    preset.write_text(yaml.safe_dump(values))
    run = tmp_path / "run"
    _run("train", "--preset", str(preset), "--iterations", "2", "--envs", "4", "--no-progress", "--out", str(run))
    policies = tmp_path / "policies"
    result = _ship(run, "--checkpoint", "model_1.pt", "--name", "student", "--policies-dir", str(policies))
    assert result.returncode == 0, result.stderr
    card = json.loads((policies / "student" / "card.json").read_text())
    # its student before PPO ships too, byte for byte: another fine-tuning can start from it
    student = (run / "student.pt").read_bytes()
    assert (policies / "student" / "student.pt").read_bytes() == student
    assert card["files"]["student.pt"]["sha256"] == hashlib.sha256(student).hexdigest()
    rounds = json.loads((run / "distill.json").read_text())
    stage = card["training"]["distillation"]
    assert stage["teacher"] == "privileged_dwa" and stage["dagger_rounds"] == 1
    assert stage["env_steps"] == rounds[-1]["samples"] == 2 * 20 * 4
    assert stage["minutes"] == round(rounds[-1]["minutes"], 3)
    assert card["training"]["iterations"] == 2 and card["training"]["env_steps"] == 2 * 4 * 8
    progress = [json.loads(line) for line in (run / "progress.jsonl").read_text().splitlines()]
    assert progress[-1]["minutes"] >= round(rounds[-1]["minutes"], 3)  # the run's minutes count the stage in
    text = (policies / "student" / "model_card.md").read_text()
    for fact in ("DAgger from `privileged_dwa`", "1 rounds the student drove", "160 env steps", "PPO fine-tuning",
                 "3 lidar scans 0.3 s apart", "then the last command sent",
                 f"Both stages: {160 + 64:,} env steps, {progress[-1]['minutes']:.1f} min"):  # fmt: skip
        assert fact in text, fact

    # the binary ablation's way: another run started from this run's student counts its PPO stage alone
    ablation = tmp_path / "ablation"
    ablation.mkdir()
    for name in ("student.pt", "distill.json"):
        shutil.copyfile(run / name, ablation / name)
    _run("train", "--preset", str(preset), "--iterations", "1", "--envs", "4", "--no-progress", "--out", str(ablation))
    result = _ship(ablation, "--checkpoint", "model_0.pt", "--name", "ablation", "--policies-dir", str(policies))
    assert result.returncode == 0, result.stderr
    card = json.loads((policies / "ablation" / "card.json").read_text())
    assert (policies / "ablation" / "student.pt").read_bytes() == student
    progress = [json.loads(line) for line in (ablation / "progress.jsonl").read_text().splitlines()]
    assert progress[-1]["minutes"] >= round(rounds[-1]["minutes"], 3)  # the copied stage's minutes are counted in
    text = (policies / "ablation" / "model_card.md").read_text()
    assert f"Both stages: {160 + 32:,} env steps, {progress[-1]['minutes']:.1f} min" in text

    # a torn distillation log is one line, and nothing is shipped
    (run / "distill.json").write_text("[{}]")
    result = _ship(run, "--checkpoint", "model_1.pt", "--name", "again", "--policies-dir", str(policies))
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "is not a distillation log" in result.stderr and not (policies / "again").exists()


def test_a_plain_run_s_card_reads_consecutive_scans_and_no_last_command(tiny_run, tmp_path):
    result = _ship(tiny_run, "--checkpoint", "model_1.pt", "--name", "plain", "--policies-dir", str(tmp_path))
    assert result.returncode == 0, result.stderr
    card = json.loads((tmp_path / "plain" / "card.json").read_text())
    assert card["training"]["distillation"] is None
    text = (tmp_path / "plain" / "model_card.md").read_text()
    assert "the last 3 lidar scans" in text and "last command" not in text and "Distillation" not in text


def test_the_card_says_what_the_proprioception_holds():
    import importlib.util

    from warehouse_mj.observation import ObservationSpec

    spec = importlib.util.spec_from_file_location("ship_policy_tool", TOOL)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    assert tool._last_command_text(ObservationSpec().proprio_fields) == ""
    wide = tool._last_command_text(ObservationSpec(last_command=True).proprio_fields)
    assert wide == "; then the last command sent, on the same two scales"
    drive = tool._last_command_text(ObservationSpec(last_command=True, drive_history_steps=5).proprio_fields)
    assert drive.startswith(wide) and "of the 5 periods before, oldest first (the drive history)" in drive
