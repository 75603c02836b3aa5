"""``warehouse-mj bench --train``: how much of training time the simulator gets.

Runs a training preset for one warm-up iteration (numba's and torch's first-call costs) and then
``iterations`` timed ones in a temporary run folder, with the preset's own settings (rollout
length, epochs, mini-batches, networks, torch threads). Reported, medians over the timed iterations:

- ``env_steps_per_s``: environment steps over the time spent inside the environment's ``step``;
- ``train_env_steps_per_s``: the same steps over the whole wall time (inference, stepping,
  storage, returns, the update);
- ``train_ratio``: the second over the first, the share of training time the simulator gets;
- seconds per iteration inside ``step``, collecting (the rollout, inference included) and updating.

Registered with the ``warehouse-mj bench`` command through the entry point group
``warehouse_mj.benchmarks`` (pyproject.toml).
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path
from typing import Any

from warehouse_mj.errors import UserError


def run_train_bench(preset: str = "near_miss", envs: int = 64, iterations: int = 6) -> dict[str, Any]:
    """The benchmark's JSON document (see the module docstring)."""
    from warehouse_mj_train.presets import load_training_preset
    from warehouse_mj_train.trainer import Trainer

    settings = load_training_preset(preset, envs=envs)
    if settings.get("algorithm") == "ddpg":
        raise UserError(
            f"bench --train times the PPO trainer's iterations; {preset} is a ddpg preset "
            "(its progress.jsonl logs env-steps/s and gradient-steps/s)"
        )
    with tempfile.TemporaryDirectory(prefix="warehouse-mj-bench-train-") as folder:
        trainer = Trainer(settings, Path(folder))
        try:
            trainer.alg.train_mode()
            trainer.iteration(0)  # warm-up
            measured = [trainer.iteration(k + 1) for k in range(iterations)]
        finally:
            trainer.close()
    steps = measured[0].env_steps

    def median(values: list[float]) -> float:
        return statistics.median(values)

    env_rate = median([s.env_steps / s.env_step_s for s in measured])
    train_rate = median([s.env_steps / s.wall_s for s in measured])
    ratios = [(s.env_steps / s.wall_s) / (s.env_steps / s.env_step_s) for s in measured]
    return {
        "env_steps_per_s": round(env_rate, 1),
        "train_env_steps_per_s": round(train_rate, 1),
        "train_ratio": round(median(ratios), 3),
        "train_ratio_per_iteration": [round(r, 3) for r in ratios],
        "seconds_per_iteration": {
            "env_step": round(median([s.env_step_s for s in measured]), 4),
            "collect": round(median([s.collect_s for s in measured]), 4),
            "update": round(median([s.update_s for s in measured]), 4),
            "total": round(median([s.wall_s for s in measured]), 4),
        },
        "settings": {
            "preset": settings["preset"],
            "envs": envs,
            "env_steps_per_iteration": steps,
            "rollout_steps": settings["rollout_steps"],
            "iterations": iterations,
            "warmup_iterations": 1,
            "torch_threads": settings["torch_threads"],
            "ppo": settings["ppo"],
            "encoder_channels": settings["actor"].get("encoder_channels"),
            "density": settings["env"].get("density"),
            "randomization": settings["env"].get("randomization"),
        },
    }
