"""``warehouse-mj train``: a short run to an ONNX file the evaluation runs, resume after kill -9, bad input."""

from __future__ import annotations

import itertools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from warehouse_mj_train.presets import PRESETS_DIR

CLI = [sys.executable, "-m", "warehouse_mj.cli"]
SMALL = ["--envs", "4", "--no-progress"]


def _small_preset(tmp_path: Path, **changes) -> Path:
    """near_miss on a small layout with 8-step rollouts: a training iteration in a fraction of a second."""
    values = yaml.safe_load((PRESETS_DIR / "near_miss.yaml").read_text())
    values["env"].update(layout_preset="small", layout_seeds=[3])
    values["rollout_steps"] = 8
    values["ppo"]["num_mini_batches"] = 2
    values.update(changes)
    path = tmp_path / "small_near_miss.yaml"
    path.write_text(yaml.safe_dump(values))
    return path


def _run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    result = subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=300)
    if check and result.returncode != 0:
        raise AssertionError(result.stderr)
    return result


def test_a_two_iteration_run_ends_with_an_onnx_policy_the_evaluation_runs(tmp_path):
    preset = _small_preset(tmp_path)
    run = tmp_path / "run"
    _run("train", "--preset", str(preset), "--iterations", "2", "--out", str(run), *SMALL)
    assert sorted(p.name for p in run.glob("model_*.pt")) == ["model_1.pt"]  # the end (checkpoint-every 50)
    assert (run / "policy.onnx").is_file() and (run / "settings.json").is_file()
    assert list((run / "tensorboard").iterdir())
    lines = [json.loads(line) for line in (run / "progress.jsonl").read_text().splitlines()]
    assert [line["iteration"] for line in lines] == [1, 2]
    assert {"episode/success", "near_miss/lambda", "perf/env_steps_per_s", "loss/value"} <= set(lines[0])
    assert {"rolling/collision_person", "rolling/collision_agv", "rolling/collision_moving"} <= set(lines[0])
    ppo = yaml.safe_load(preset.read_text())["ppo"]
    assert ppo["schedule"] == "fixed"  # the presets' step size (README, "The step size")
    assert [line["ppo/learning_rate"] for line in lines] == [ppo["learning_rate"]] * 2
    assert json.loads((run / "settings.json").read_text())["env"]["people_behaviour"] == "mixed"
    for policy in ("policy.onnx", "model_1.pt"):
        out = tmp_path / f"eval_{policy}"
        _run("eval", "--policy", str(run / policy), "--episodes", "2", "--density", "low", "--layout", "small",
             "--workers", "1", "--no-progress", "--out", str(out))  # fmt: skip
        records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
        assert len(records) == 2


def test_resume_after_kill_9_continues_from_the_last_checkpoint(tmp_path):
    preset = _small_preset(tmp_path)
    run = tmp_path / "run"
    args = ["train", "--preset", str(preset), "--iterations", "400", "--checkpoint-every", "2", "--out", str(run)]
    process = subprocess.Popen([*CLI, *args, *SMALL], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 240
        while not (run / "model_5.pt").exists():
            assert process.poll() is None, process.stderr.read().decode()
            assert time.monotonic() < deadline, "no checkpoint in time"
            time.sleep(0.2)
    finally:
        os.kill(process.pid, signal.SIGKILL)
        process.wait()
    newest = max(int(p.stem.split("_")[1]) for p in run.glob("model_*.pt"))
    _run(*args[:4], str(newest + 3), *args[5:], "--resume", *SMALL)
    lines = [json.loads(line) for line in (run / "progress.jsonl").read_text().splitlines()]
    iterations = [line["iteration"] for line in lines]
    assert iterations == list(range(1, newest + 4)), "each iteration once: the killed tail was dropped and redone"
    assert (run / f"model_{newest + 2}.pt").is_file() and (run / "policy.onnx").is_file()
    assert all(b["env_steps"] > a["env_steps"] for a, b in itertools.pairwise(lines))
    # each stretch records the commit it ran on, outside settings.json (whose fingerprint a resume must match)
    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent)
    stretches = json.loads((run / "run_info.json").read_text())["stretches"]
    assert len(stretches) == 2 and all(s["started_utc"].endswith("Z") for s in stretches)
    assert {s["sha"] for s in stretches} == {head.stdout.strip() or None}


def test_resume_refuses_a_folder_made_with_other_settings(tmp_path):
    preset = _small_preset(tmp_path)
    run = tmp_path / "run"
    _run("train", "--preset", str(preset), "--iterations", "1", "--out", str(run), *SMALL)
    again = _run("train", "--preset", str(preset), "--iterations", "1", "--out", str(run), *SMALL, check=False)
    assert again.returncode == 2 and "--resume" in again.stderr
    other = _run(
        "train", "--preset", str(preset), "--iterations", "2", "--seed", "5", "--out", str(run), "--resume", *SMALL,
        check=False,
    )  # fmt: skip
    assert other.returncode == 2 and "seed" in other.stderr and len(other.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "make_args, message",
    [
        (lambda tmp: ["--preset", "nope"], "unknown training preset"),
        (lambda tmp: ["--preset", str(_small_preset(tmp, surprise=1))], "unknown training setting 'surprise'"),
        (
            lambda tmp: ["--preset", str(_small_preset(tmp, rollout_steps=0))],
            "rollout_steps must be a positive integer",
        ),
        (lambda tmp: ["--randomization", "chaos"], "unknown randomization preset"),
        (lambda tmp: ["--iterations", "0"], "positive integer"),
        (
            lambda tmp: ["--preset", str(_small_preset(tmp)), "--resume", "--out", str(_corrupt_run(tmp))],
            "not a loadable PyTorch checkpoint",
        ),
        (
            lambda tmp: ["--preset", str(_small_preset(tmp)), "--resume", "--out", str(_foreign_run(tmp))],
            "not a warehouse-mj policy checkpoint",
        ),
        (lambda tmp: ["--out", str(_under_a_file(tmp))], "cannot write"),
        (lambda tmp: ["--processes", "99"], "more than the run's"),
        (lambda tmp: ["--preset", "ddpg_binary", "--processes", "2"], "--processes is for PPO presets"),
        (
            lambda tmp: [
                "--preset",
                str(_small_preset(tmp, obs_groups={"actor": ["scan", "proprio", "privileged"], "critic": ["scan"]})),
            ],
            "a deployed policy reads the lidar and proprioception only",
        ),
        (
            lambda tmp: ["--preset", str(_small_preset(tmp, obs_groups={"actor": ["scan"], "critic": ["x"]}))],
            "obs_groups.critic must list groups",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, make_args, message):
    args = make_args(tmp_path)
    if "--out" not in args:
        args += ["--out", str(tmp_path / "run")]
    result = _run("train", *args, *SMALL, check=False)
    assert result.returncode == 2, result.stderr
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "run").exists()  # refused before anything was written


def _corrupt_run(tmp: Path) -> Path:
    run = tmp / "corrupt"
    _run("train", "--preset", str(_small_preset(tmp)), "--iterations", "1", "--out", str(run), *SMALL)
    (run / "model_0.pt").write_bytes(b"not a checkpoint")
    return run


def _foreign_run(tmp: Path) -> Path:
    """A run whose newest checkpoint is a torch file of someone else's (no warehouse-mj metadata)."""
    import torch

    run = _corrupt_run(tmp)
    torch.save({"model_state_dict": {"w": torch.zeros(2)}, "iter": 7}, run / "model_7.pt")
    return run


def _under_a_file(tmp: Path) -> Path:
    """A folder that cannot be made (its parent is a file), even for root."""
    blocker = tmp / "blocker"
    blocker.write_text("a file, not a folder")
    return blocker / "run"
