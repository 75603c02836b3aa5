"""``warehouse-mj train``: PPO with the near-miss advantage from a preset, checkpointed and resumable.

The training side registers this command with the ``warehouse-mj`` CLI through the package entry
point ``warehouse_mj.commands`` (pyproject.toml), so the simulation package never imports the
training code. Like every command: ``add_arguments`` and ``run``, heavy imports inside ``run``,
bad input a one-line error and exit 2.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from warehouse_mj.cli.argtypes import non_negative_int, positive_int
from warehouse_mj.densities import PEOPLE_BEHAVIOURS

HELP = "train a policy with PPO and the near-miss advantage (presets: near_miss, binary, reward_shaped)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``warehouse-mj train``."""
    parser.add_argument("--preset", default="near_miss", help="training preset name or YAML file (default: near_miss)")
    parser.add_argument("--randomization", help="randomization preset or YAML (default: the preset's)")
    parser.add_argument(
        "--people",
        choices=PEOPLE_BEHAVIOURS,
        help="how people react to the robot (default: the preset's, else mixed: three in four attentive)",
    )
    parser.add_argument("--envs", type=positive_int, help="environments stepped together (default: the preset's)")
    parser.add_argument("--iterations", type=positive_int, help="total PPO iterations (default: the preset's budget)")
    parser.add_argument("--seed", type=non_negative_int, help="training seed (default: the preset's, 0)")
    parser.add_argument(
        "--checkpoint-every", type=positive_int, default=50, help="iterations between checkpoints (default: 50)"
    )
    parser.add_argument("--resume", action="store_true", help="continue the run in --out from its newest checkpoint")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="run folder (checkpoints, logs, ONNX)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (one line per checkpoint instead)")


def run(args: argparse.Namespace) -> int:
    """Train, checkpointing every --checkpoint-every iterations; export policy.onnx at the end."""
    from tqdm import tqdm

    from warehouse_mj_train.presets import load_training_preset
    from warehouse_mj_train.runlog import RunLogger
    from warehouse_mj_train.trainer import ONNX_FILE, Trainer

    settings = load_training_preset(
        args.preset,
        randomization=args.randomization,
        people=args.people,
        envs=args.envs,
        iterations=args.iterations,
        seed=args.seed,
    )
    trainer = Trainer(settings, args.out, resume=args.resume)
    total = settings["iterations"]
    logger = RunLogger(args.out, start_iteration=trainer.start_iteration)
    bar = tqdm(total=total, initial=trainer.start_iteration, unit="it", disable=args.no_progress, dynamic_ncols=True)

    def on_iteration(stats, trainer) -> None:
        rolling = trainer.rolling()
        rate = logger.log(stats, rolling)
        bar.update(1)
        bar.set_postfix_str(
            f"success {_pct(rolling['success'])} collision {_pct(rolling['collision'])} "
            f"near-miss/ep {rolling['near_misses']:.2f} lambda {stats.near_miss_lambda:.3f} {rate:,.0f} steps/s"
        )
        if args.no_progress and (stats.iteration + 1) % args.checkpoint_every == 0:
            print(
                f"iteration {stats.iteration + 1}/{total}: success {_pct(rolling['success'])} "
                f"collision {_pct(rolling['collision'])} near-miss/ep {rolling['near_misses']:.2f} "
                f"lambda {stats.near_miss_lambda:.3f} {rate:,.0f} env-steps/s",
                flush=True,
            )

    try:
        last = trainer.train(total, args.checkpoint_every, on_iteration)
    finally:
        bar.close()
        logger.close()
        trainer.close()
    print(f"trained {settings['preset']} to iteration {total}: {last} and {args.out / ONNX_FILE}")
    return 0


def _pct(rate: float) -> str:
    return "  -  " if math.isnan(rate) else f"{100 * rate:4.1f}%"
