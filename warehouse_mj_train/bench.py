"""``warehouse-mj bench --train``: how much of training time the simulator gets, against the simulator alone.

Runs a training preset for one warm-up iteration (numba's and torch's first-call costs) and then
``iterations`` timed ones in a temporary run folder, with the preset's own settings (rollout
length, epochs, mini-batches, networks, torch threads). Between the timed iterations, a second
batch built from the same environment settings (the preset's layouts, density, people,
near-miss monitor, randomization and MuJoCo threads) steps alone for as many steps, driven by
the benchmark's cheap pursuit controller, so that each training iteration has a reference
measured next to it on the same machine. With ``processes`` > 1 the trainer steps its
environments in that many worker processes (``train --processes``) and the reference is a
``ParallelNavBatch`` of as many workers, so each ratio compares like with like; running it for 1,
2, 4, ... processes gives the scaling. With ``checkpoint`` (``--train-checkpoint``) the trainer
starts from a trained policy of the preset's networks, whose long episodes and few resets are the
workload of most of a run's iterations; without, from fresh weights, a run's first iterations.
Reported, medians over the timed iterations:

- ``env_alone_steps_per_s``: the environment by itself, in the training configuration;
- ``env_alone_random_steps_per_s``: the same batch driven by uniformly random commands, the
  workload of an untrained policy (short episodes, many resets), which is what the first
  iterations of a run, and so this benchmark, train on: it separates what training's policy
  asks of the environment from what training's own work takes from it;
- ``env_in_training_steps_per_s``: the same steps over the time spent inside the VecEnv's
  ``step`` during training (the environment and the wrapper's conversions);
- ``train_env_steps_per_s``: the steps over the whole wall time (inference, stepping, storage,
  returns, the update);
- ``train_ratio``: end to end over the environment alone (each iteration against the reference
  measured next to it): the share of the simulator's own speed that training keeps;
- ``in_training_ratio``: the in-training environment rate over the environment alone (below 1:
  the environment runs slower inside training than by itself);
- seconds per iteration inside ``step``, collecting (the rollout, inference included) and updating.

Until issue 21 ``train_ratio`` divided by the in-training rate, which hid what training costs
the environment. Registered with the ``warehouse-mj bench`` command through the entry point group
``warehouse_mj.benchmarks`` (pyproject.toml).
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path
from typing import Any

from warehouse_mj.errors import UserError


def run_train_bench(
    preset: str = "near_miss",
    envs: int = 64,
    iterations: int = 6,
    processes: int = 1,
    checkpoint: str | Path | None = None,
) -> dict[str, Any]:
    """The benchmark's JSON document (see the module docstring).

    ``checkpoint`` starts the trainer from a trained policy of the preset's networks.
    """
    import numpy as np

    from warehouse_mj.bench import time_env_steps
    from warehouse_mj.env.batched import WarehouseNavBatch
    from warehouse_mj.env.parallel import ParallelNavBatch
    from warehouse_mj_train import settings as run_settings
    from warehouse_mj_train.presets import load_training_preset
    from warehouse_mj_train.trainer import Trainer

    settings = load_training_preset(preset, envs=envs)
    settings.pop("curriculum", None)  # a curriculum preset is timed at its last stage, the run's own density
    if settings.get("algorithm", "ppo") != "ppo":
        raise UserError(
            f"bench --train times the PPO trainer's iterations; {preset} is a {settings['algorithm']} preset "
            "(its progress.jsonl logs env-steps/s and gradient-steps/s)"
        )
    if checkpoint is not None and not Path(checkpoint).is_file():  # before minutes of set-up, not after
        raise UserError(f"no checkpoint at {checkpoint}")
    if processes > envs:
        raise UserError(f"--processes {processes} is more than the {envs} environments")
    config = run_settings.env_config(settings)
    alone = ParallelNavBatch(config, envs, workers=processes) if processes > 1 else WarehouseNavBatch(config, envs)
    alone.warm_route_planners()  # as the trainer does: no reference pays for fields the other had
    with tempfile.TemporaryDirectory(prefix="warehouse-mj-bench-train-") as folder:
        trainer = Trainer(settings, Path(folder), processes=processes)
        try:
            if checkpoint is not None:
                trainer.load_weights(checkpoint)
            trainer.alg.train_mode()
            trainer.iteration(0)  # warm-up
            steps_per_round = settings["rollout_steps"]
            obs = alone.reset()
            _, obs = time_env_steps(alone, obs, steps_per_round, {})  # its warm-up
            rng = np.random.default_rng(0)
            measured, alone_s, random_s = [], [], []
            for k in range(iterations):
                measured.append(trainer.iteration(k + 1))
                elapsed, obs = time_env_steps(alone, obs, steps_per_round, {})
                alone_s.append(elapsed)
                random_s.append(_time_random_commands(alone, steps_per_round, rng))
                obs = alone.observation()
        finally:
            trainer.close()
            alone.close()
    steps = measured[0].env_steps

    def median(values: list[float]) -> float:
        return statistics.median(values)

    alone_rates = [steps / s for s in alone_s]
    in_training = [s.env_steps / s.env_step_s for s in measured]
    end_to_end = [s.env_steps / s.wall_s for s in measured]
    train_ratios = [rate / ref for rate, ref in zip(end_to_end, alone_rates, strict=True)]
    return {
        "env_alone_steps_per_s": round(median(alone_rates), 1),
        "env_alone_random_steps_per_s": round(median([steps / s for s in random_s]), 1),
        "env_in_training_steps_per_s": round(median(in_training), 1),
        "train_env_steps_per_s": round(median(end_to_end), 1),
        "train_ratio": round(median(train_ratios), 3),
        "in_training_ratio": round(median([r / a for r, a in zip(in_training, alone_rates, strict=True)]), 3),
        "train_ratio_per_iteration": [round(r, 3) for r in train_ratios],
        "seconds_per_iteration": {
            "env_alone": round(median(alone_s), 4),
            "env_step": round(median([s.env_step_s for s in measured]), 4),
            "collect": round(median([s.collect_s for s in measured]), 4),
            "update": round(median([s.update_s for s in measured]), 4),
            "total": round(median([s.wall_s for s in measured]), 4),
        },
        "settings": {
            "preset": settings["preset"],
            "envs": envs,
            "processes": processes,
            "checkpoint": None if checkpoint is None else str(checkpoint),
            "env_steps_per_iteration": steps,
            "rollout_steps": settings["rollout_steps"],
            "iterations": iterations,
            "warmup_iterations": 1,
            "torch_threads": settings["torch_threads"],
            "ppo": settings["ppo"],
            "encoder_channels": settings["actor"].get("encoder_channels"),
            "density": settings["env"].get("density"),
            "layout_seeds": settings["env"].get("layout_seeds"),
            "randomization": settings["env"].get("randomization"),
            "people_behaviour": settings["env"].get("people_behaviour"),
        },
    }


def _time_random_commands(env, steps: int, rng) -> float:
    """Seconds inside ``env.step`` for ``steps`` steps of uniformly random commands in the action box."""
    import time

    low, high = env.action_low, env.action_high
    elapsed = 0.0
    for _ in range(steps):
        actions = rng.uniform(low, high, size=(env.num_envs, 2))
        start = time.perf_counter()
        env.step(actions)
        elapsed += time.perf_counter() - start
    return elapsed
