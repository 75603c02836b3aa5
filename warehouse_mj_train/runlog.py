"""A run's logs: TensorBoard scalars in ``RUN/tensorboard`` and one JSON line per iteration in ``RUN/progress.jsonl``.

Each figure is logged under its own name, as MuJoCo Playground logs reward terms one by one:
``episode/success``, ``episode/collision``, ``episode/timeout`` and ``episode/near_misses`` (this
iteration's finished episodes), ``rolling/*`` (the last 200, with the collision rate split by
what was hit, ``rolling/collision_person`` ..., and ``rolling/collision_moving``), ``near_miss/lambda`` and
``near_miss/mean_penalty``, ``loss/*`` (rsl-rl's), ``time/*`` and ``perf/env_steps_per_s``.
``progress.jsonl`` holds the same per iteration with the wall-clock minutes and env steps so far,
the data of a learning curve; each line is flushed as it is written, so a killed run keeps them.
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import Any

from warehouse_mj.fileio import write_text_atomic

PROGRESS_FILE = "progress.jsonl"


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
            "time/env_step_s": stats.env_step_s,
            "time/collect_s": stats.collect_s,
            "time/update_s": stats.update_s,
            "perf/env_steps_per_s": rate,
            **{f"loss/{k}": v for k, v in stats.losses.items()},
        }
        for name, value in figures.items():
            if not (isinstance(value, float) and math.isnan(value)):
                self.writer.add_scalar(name, value, step)
        minutes = self._minutes_before + (time.perf_counter() - self._start) / 60.0
        line = {
            "iteration": step,
            "minutes": round(minutes, 3),
            "env_steps": self._steps_before + self._steps,
            **{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in figures.items()},
        }
        self.progress.write(json.dumps(line) + "\n")
        self.progress.flush()
        os.fsync(self.progress.fileno())
        return rate

    def close(self) -> None:
        """Flush and close the TensorBoard writer and the progress file."""
        self.writer.close()
        self.progress.close()


def _lines_up_to(path: Path, iteration: int) -> list[dict]:
    """The whole JSON lines of a progress file up to ``iteration`` (none for a fresh run)."""
    try:
        text = path.read_text()
    except OSError:
        return []
    kept = []
    for line in text.splitlines():
        try:
            record = json.loads(line)
        except ValueError:
            continue  # a line torn by a kill
        if record.get("iteration", 0) <= iteration:
            kept.append(record)
    return kept
