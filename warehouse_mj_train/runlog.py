"""A run's folder and logs: TensorBoard scalars in ``RUN/tensorboard``, a JSON line per iteration in ``progress.jsonl``.

Each figure is logged under its own name, as MuJoCo Playground logs reward terms one by one:
``episode/success``, ``episode/collision``, ``episode/timeout`` and ``episode/near_misses`` (this
iteration's finished episodes), ``rolling/*`` (the last 200, with the collision rate split by
what was hit, ``rolling/collision_person`` ..., and ``rolling/collision_moving``),
``near_miss/lambda`` and ``near_miss/mean_penalty``, ``ppo/learning_rate`` (the step size: constant
under the presets' fixed schedule, moved with the KL by rsl-rl's adaptive one), ``loss/*``
(rsl-rl's), ``time/*`` and ``perf/env_steps_per_s``.
``progress.jsonl`` holds the same per iteration with the wall-clock minutes and env steps so far,
the data of a learning curve; each line is flushed as it is written, so a killed run keeps them.
The DDPG baseline (``warehouse_mj_train.off_policy``) writes its own figures through ``RunLogger.write``,
with the same ``minutes``, ``env_steps``, ``rolling/*`` and ``perf/env_steps_per_s`` keys, so that
``tools/learning_curve.py`` reads both.

Both trainers share the run folder's rules (``prepare_run_dir``: the resolved settings in
``RUN/settings.json``, a resumed folder checked against them, and in ``RUN/run_info.json`` the commit
and time each stretch of the run started on) and the rolling figures over the last finished
episodes (``rolling_figures``).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from warehouse_mj.errors import UserError, one_line
from warehouse_mj.fileio import write_text_atomic
from warehouse_mj.interface import COLLISION_KINDS

PROGRESS_FILE = "progress.jsonl"
SETTINGS_FILE = "settings.json"
RUN_INFO_FILE = "run_info.json"  # provenance, kept out of settings.json: a resume may run on a later commit
ROLLING_WINDOW = 200  # finished episodes in the rolling figures


def prepare_run_dir(run_dir: Path, settings: Mapping[str, Any], resume: bool) -> None:
    """Create the folder, or check that a resumed one was made with these settings; write them.

    A folder that already holds a run is refused unless ``resume``; a resumed one whose saved
    settings differ from ``settings`` in anything but the budget (``settings.fingerprint``) is
    refused with one line naming the keys that differ.
    """
    from warehouse_mj_train import settings as run_settings

    run_dir = Path(run_dir)
    if run_dir.exists() and not run_dir.is_dir():
        raise UserError(f"--out {run_dir} exists and is not a folder")
    saved_path = run_dir / SETTINGS_FILE
    if saved_path.exists():
        if not resume:
            raise UserError(f"{run_dir} already holds a training run: pass --resume to continue it, or another --out")
        try:
            saved = json.loads(saved_path.read_text())
        except (OSError, ValueError) as exc:
            raise UserError(f"{saved_path} is unreadable: {one_line(exc)}") from None
        if run_settings.fingerprint(saved) != run_settings.fingerprint(settings):
            changed = sorted(k for k in set(saved) | set(settings) if saved.get(k) != settings.get(k))
            raise UserError(
                f"{run_dir} was made with other settings ({', '.join(changed)} differ); "
                "resume with the same preset and options, or train into another --out"
            )
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        write_text_atomic(saved_path, json.dumps(settings, indent=1, sort_keys=True) + "\n")
        record_stretch(run_dir)
    except OSError as exc:
        raise UserError(f"cannot write the run folder {run_dir}: {exc.strerror or one_line(exc)}") from None


def source_commit() -> dict[str, Any]:
    """The git commit of the code now running, and whether tracked files differ from it.

    ``{"sha": None, "dirty": None}`` where the package is not in a git checkout (an installed wheel).
    """
    here = Path(__file__).resolve().parent

    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=here, capture_output=True, text=True, check=True).stdout.strip()

    try:
        sha = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.CalledProcessError):
        return {"sha": None, "dirty": None}
    return {"sha": sha, "dirty": dirty}


def read_run_info(run_dir: Path) -> dict[str, Any]:
    """``RUN/run_info.json``, or an empty record for a run made before it existed (or an unreadable one)."""
    try:
        info = json.loads((Path(run_dir) / RUN_INFO_FILE).read_text())
    except (OSError, ValueError):
        return {"stretches": []}
    return info if isinstance(info, dict) and isinstance(info.get("stretches"), list) else {"stretches": []}


def record_stretch(run_dir: Path) -> None:
    """Add this stretch of training (its commit and UTC start) to ``RUN/run_info.json``, atomically."""
    info = read_run_info(run_dir)
    stretch = {**source_commit(), "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    info["stretches"].append(stretch)
    write_text_atomic(Path(run_dir) / RUN_INFO_FILE, json.dumps(info, indent=1) + "\n")


def rolling_figures(recent: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Success, collision and near-misses per episode over the given finished episodes' summaries.

    Also the collision rate split by what was hit (``collision_person``, ``collision_agv``,
    ...) and ``collision_moving``, the collisions with the robot moving (issue 11's
    attribution), each a share of all those episodes. NaN for every figure when there are none.
    """
    kinds = [f"collision_{kind}" for kind in COLLISION_KINDS]
    if not recent:
        return dict.fromkeys(["success", "collision", "near_misses", *kinds, "collision_moving"], math.nan)
    outcomes = [e["outcome"] for e in recent]
    hits = [e["collision"] for e in recent if e["outcome"] == "collision" and e.get("collision")]
    count = len(recent)
    return {
        "success": outcomes.count("success") / count,
        "collision": outcomes.count("collision") / count,
        "near_misses": sum(e["near_misses"] for e in recent) / count,
        **{f"collision_{kind}": sum(h["with"] == kind for h in hits) / count for kind in COLLISION_KINDS},
        "collision_moving": sum(not h["robot_standing"] for h in hits) / count,
    }


class RunLogger:
    """Writes a run's figures (see the module docstring)."""

    def __init__(self, run_dir: Path, start_iteration: int = 0) -> None:
        from torch.utils.tensorboard import SummaryWriter

        self.run_dir = Path(run_dir)
        path = self.run_dir / PROGRESS_FILE
        kept = _lines_up_to(path, start_iteration)  # a resumed run redoes the iterations after its checkpoint
        write_text_atomic(path, "".join(json.dumps(line) + "\n" for line in kept))
        self.writer = SummaryWriter(log_dir=str(self.run_dir / "tensorboard"), purge_step=start_iteration or None)
        self.progress = open(path, "a")  # noqa: SIM115 (closed in close())
        self._start = time.perf_counter()
        previous = kept[-1] if kept else None
        self._minutes_before = float(previous.get("minutes", 0.0)) if previous else 0.0
        self._steps_before = int(previous.get("env_steps", 0)) if previous else 0
        self._steps = 0

    def add_minutes(self, minutes: float) -> None:
        """Count ``minutes`` spent before this stretch into the run's (a distillation stage run earlier)."""
        self._minutes_before += float(minutes)

    def log(self, stats: Any, rolling: dict[str, float]) -> float:
        """Log one iteration; returns its end-to-end env-steps/s."""
        step = stats.iteration + 1
        self._steps += stats.env_steps
        rate = stats.env_steps / stats.wall_s if stats.wall_s > 0 else math.nan
        figures = {
            "episode/success": stats.success,
            "episode/collision": stats.collision,
            "episode/timeout": stats.timeout,
            "episode/near_misses": stats.near_misses,
            "episode/count": stats.episodes,
            "rolling/success": rolling["success"],
            "rolling/collision": rolling["collision"],
            "rolling/near_misses": rolling["near_misses"],
            **{f"rolling/{k}": v for k, v in rolling.items() if k.startswith("collision_")},
            "near_miss/lambda": stats.near_miss_lambda,
            "near_miss/mean_penalty": stats.mean_penalty,
            "ppo/learning_rate": stats.learning_rate,
            "time/env_step_s": stats.env_step_s,
            "time/collect_s": stats.collect_s,
            "time/update_s": stats.update_s,
            "perf/env_steps_per_s": rate,
            **{f"loss/{k}": v for k, v in stats.losses.items()},
        }
        stage = getattr(stats, "curriculum_stage", None)
        if stage is not None:
            figures["curriculum/stage"] = stage  # the density curriculum's (warehouse_mj_train.curriculum)
        minutes = self._minutes_before + (time.perf_counter() - self._start) / 60.0
        self.write(step, figures, minutes, self._steps_before + self._steps)
        return rate

    def write(self, iteration: int, figures: Mapping[str, Any], minutes: float, env_steps: int) -> None:
        """One progress line and its TensorBoard scalars at ``iteration`` (NaN figures: null, no scalar)."""
        for name, value in figures.items():
            if not (isinstance(value, float) and math.isnan(value)):
                self.writer.add_scalar(name, value, iteration)
        line = {
            "iteration": iteration,
            "minutes": round(minutes, 3),
            "env_steps": int(env_steps),
            **{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in figures.items()},
        }
        self.progress.write(json.dumps(line) + "\n")
        self.progress.flush()
        os.fsync(self.progress.fileno())

    def close(self) -> None:
        """Flush and close the TensorBoard writer and the progress file."""
        self.writer.close()
        self.progress.close()


def read_progress(path: Path) -> list[dict]:
    """The whole JSON object lines of a progress file, in order (none if it is missing).

    A kill can tear the last line; torn or non-object lines are skipped, so every reader of a
    run's progress (the resume here, ``tools/ship_policy.py``) sees the same lines.
    """
    try:
        text = path.read_text()
    except OSError:
        return []
    records = []
    for line in text.splitlines():
        try:
            record = json.loads(line)
        except ValueError:
            continue  # a line torn by a kill
        if isinstance(record, dict):
            records.append(record)
    return records


def _lines_up_to(path: Path, iteration: int) -> list[dict]:
    """The whole JSON lines of a progress file up to ``iteration`` (none for a fresh run)."""
    return [record for record in read_progress(path) if record.get("iteration", 0) <= iteration]
