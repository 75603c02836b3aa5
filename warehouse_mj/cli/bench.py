"""``warehouse-mj bench``: env-steps/s for 1, 16 and N environments, and the no-Python reference."""

from __future__ import annotations

import argparse
import json
import os

from warehouse_mj.cli.argtypes import non_negative_int, output_file, positive_int
from warehouse_mj.cli.layout import add_layout_option
from warehouse_mj.densities import DENSITY_NAMES
from warehouse_mj.errors import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``warehouse-mj bench``."""
    parser.add_argument("--envs", type=positive_int, default=64, help="largest batch size (default: %(default)s)")
    parser.add_argument(
        "--density", choices=DENSITY_NAMES, default="medium", help="obstacle density (default: %(default)s)"
    )
    add_layout_option(parser)
    parser.add_argument("--randomization", default="nominal", help="randomization preset or YAML file")
    parser.add_argument("--steps", type=positive_int, default=200, help="control steps per timing at 16+ envs")
    parser.add_argument(
        "--threads", type=non_negative_int, default=0, help="MuJoCo threads of the reference (0: all CPUs)"
    )
    parser.add_argument(
        "--processes",
        type=positive_int,
        default=1,
        help=(
            "worker processes for batches of 2+ environments, with --train the trainer's "
            "(default 1: one batch, physics on all cores)"
        ),
    )
    parser.add_argument("--json", type=output_file, metavar="FILE", help="also write the result to FILE")
    parser.add_argument(
        "--train",
        action="store_true",
        help="measure training instead: a few PPO iterations of --train-preset with --envs (needs the training side)",
    )
    parser.add_argument(
        "--train-preset", default="near_miss", help="with --train: the training preset (default: near_miss)"
    )
    parser.add_argument(
        "--iterations",
        type=positive_int,
        default=6,
        help="with --train: timed iterations after one warm-up (default: 6)",
    )
    parser.add_argument(
        "--train-checkpoint",
        metavar="CHECKPOINT",
        help=(
            "with --train: start from this checkpoint of --train-preset's networks (a trained policy's "
            "workload: longer episodes, fewer resets) instead of fresh weights (a run's first iterations)"
        ),
    )


def run(args: argparse.Namespace) -> int:
    """Run the benchmark (the environment's, or with --train the training loop's) and print its JSON."""
    from warehouse_mj.fileio import write_text_atomic

    if args.train:
        result = _train_benchmark()(
            args.train_preset, args.envs, args.iterations, processes=args.processes, checkpoint=args.train_checkpoint
        )
    else:
        result = _env_benchmark(args)
    result["settings"]["cpus"] = os.cpu_count()
    text = json.dumps(result, indent=2)
    print(text)
    if args.json is not None:
        write_text_atomic(args.json, text + "\n")
    return 0


def _env_benchmark(args: argparse.Namespace) -> dict:
    """env-steps/s at 1, 16 and --envs environments against the no-Python reference."""
    from warehouse_mj.bench import run_bench
    from warehouse_mj.env.config import EnvConfig

    config = EnvConfig(
        layout_preset=args.layout, density=args.density, randomization=args.randomization, threads=args.threads
    )
    config.validate("bench")
    counts = tuple(sorted({1, min(16, args.envs), args.envs}))
    if args.train_checkpoint is not None:
        raise UserError("--train-checkpoint is a --train option: the environment benchmark has no policy")
    return run_bench(config, counts, args.steps, reference_envs=args.envs, processes=args.processes)


# The training benchmark lives with the training code, which registers it under this entry point
# group (pyproject.toml): the simulation package does not import the training side.
BENCHMARK_GROUP = "warehouse_mj.benchmarks"


def _train_benchmark():
    """The registered ``train`` benchmark function; one-line UserError when the training side is absent."""
    from importlib.metadata import entry_points

    found = [ep for ep in entry_points(group=BENCHMARK_GROUP) if ep.name == "train"]
    if not found:
        raise UserError(
            "bench --train needs the training side (warehouse_mj_train, torch): install the project with it"
        )
    return found[0].load()
