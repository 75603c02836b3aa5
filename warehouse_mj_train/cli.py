"""``warehouse-mj train``: PPO with the near-miss advantage from a preset, checkpointed and resumable.

A preset with ``algorithm: ddpg``, ``td3`` or ``sac`` (``ddpg_binary``, the paper's binary DDPG
baseline; ``td3_binary`` and ``sac_binary``) runs Stable-Baselines3's algorithm instead
(``warehouse_mj_train.off_policy``) for the preset's environment steps within a wall-clock cap
(``--minutes``, checkpoints every ``--checkpoint-minutes``); PPO presets run for ``--iterations``
and checkpoint every ``--checkpoint-every`` iterations. An option of the other kind is refused
with one line. Stable-Baselines3 is imported only when an off-policy preset runs.

The training side registers this command with the ``warehouse-mj`` CLI through the package entry
point ``warehouse_mj.commands`` (pyproject.toml), so the simulation package never imports the
training code. Like every command: ``add_arguments`` and ``run``, heavy imports inside ``run``,
bad input a one-line error and exit 2.
"""

from __future__ import annotations

import argparse
import math

from warehouse_mj import validation
from warehouse_mj.cli.argtypes import non_negative_int, output_dir, positive_int
from warehouse_mj.densities import PEOPLE_BEHAVIOURS
from warehouse_mj.errors import UserError

HELP = (
    "train a policy with PPO and the near-miss advantage (presets: near_miss, near_miss_gae, binary, reward_shaped) "
    "or the binary off-policy baselines (ddpg_binary, the paper's; td3_binary, sac_binary)"
)
DEFAULT_CHECKPOINT_EVERY = 50  # PPO iterations


def positive_minutes(text: str) -> float:
    """A finite number of minutes > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number of minutes: {text!r}") from None
    try:
        return validation.positive(value)
    except UserError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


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
    parser.add_argument(
        "--processes",
        type=positive_int,
        default=1,
        help="PPO: worker processes that step the environments (default: 1; the same episodes and losses with any)",
    )
    parser.add_argument(
        "--minutes",
        type=positive_minutes,
        help="DDPG, TD3, SAC: total training minutes, across --resume (default: the preset's)",
    )
    parser.add_argument(
        "--env-steps",
        type=positive_int,
        help="DDPG, TD3, SAC: total environment steps, across --resume (default: the preset's env_steps)",
    )
    parser.add_argument("--seed", type=non_negative_int, help="training seed (default: the preset's, 0)")
    parser.add_argument(
        "--checkpoint-every",
        type=positive_int,
        help=f"PPO: iterations between checkpoints (default: {DEFAULT_CHECKPOINT_EVERY})",
    )
    parser.add_argument(
        "--checkpoint-minutes",
        type=positive_minutes,
        help="DDPG, TD3, SAC: training minutes between checkpoints (default: the preset's)",
    )
    parser.add_argument("--resume", action="store_true", help="continue the run in --out from its newest checkpoint")
    parser.add_argument(
        "--out", type=output_dir, required=True, metavar="DIR", help="run folder (checkpoints, logs, ONNX)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (one line per checkpoint instead)")


def run(args: argparse.Namespace) -> int:
    """Train, checkpointing as the preset's algorithm does; export policy.onnx at the end."""
    from warehouse_mj_train.presets import load_training_preset

    settings = load_training_preset(
        args.preset,
        randomization=args.randomization,
        people=args.people,
        envs=args.envs,
        iterations=args.iterations,
        minutes=args.minutes,
        seed=args.seed,
    )
    algorithm = settings.get("algorithm", "ppo")
    if algorithm != "ppo":
        if args.processes != 1:
            raise UserError(
                f"--processes is for PPO presets; the {algorithm} baseline steps its environments in one process"
            )
        if args.checkpoint_every is not None:
            raise UserError(
                f"--checkpoint-every counts PPO iterations; a {algorithm} preset saves by --checkpoint-minutes"
            )
        if args.checkpoint_minutes is not None:  # a resumable change: not in the run's fingerprint
            settings["checkpoint_minutes"] = args.checkpoint_minutes
        if args.env_steps is not None:  # likewise
            settings["env_steps"] = args.env_steps
        return _run_off_policy(args, settings)
    if args.env_steps is not None:
        raise UserError("--env-steps is for off-policy (ddpg, td3, sac) presets; a PPO run's budget is --iterations")
    if args.checkpoint_minutes is not None:
        raise UserError(
            "--checkpoint-minutes is for off-policy (ddpg, td3, sac) presets; "
            "a PPO run saves every --checkpoint-every iterations"
        )
    if args.processes > settings["envs"]:
        raise UserError(f"--processes {args.processes} is more than the run's {settings['envs']} environments")
    return _run_ppo(args, settings)


def _run_ppo(args: argparse.Namespace, settings: dict) -> int:
    """PPO with the near-miss advantage: ``warehouse_mj_train.trainer``."""
    from tqdm import tqdm

    from warehouse_mj_train.runlog import RunLogger
    from warehouse_mj_train.trainer import ONNX_FILE, Trainer

    checkpoint_every = args.checkpoint_every or DEFAULT_CHECKPOINT_EVERY
    trainer = Trainer(settings, args.out, resume=args.resume, processes=args.processes)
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
        if args.no_progress and (stats.iteration + 1) % checkpoint_every == 0:
            print(
                f"iteration {stats.iteration + 1}/{total}: success {_pct(rolling['success'])} "
                f"collision {_pct(rolling['collision'])} near-miss/ep {rolling['near_misses']:.2f} "
                f"lambda {stats.near_miss_lambda:.3f} {rate:,.0f} env-steps/s",
                flush=True,
            )

    def on_round(row: dict) -> None:  # the distillation stage, before PPO (presets with ``distill``)
        tqdm.write(
            f"distill round {row['round']} ({row['driver']} drove): success {_pct(_rate(row['success']))} "
            f"collision {_pct(_rate(row['collision']))} teacher overrode DWA in {_pct(row['override_share'])} "
            f"of steps, loss {row['loss']:.4f}, {row['samples']:,} samples, {row['minutes']:.1f} min"
        )

    try:
        last = trainer.train(total, checkpoint_every, on_iteration, on_round=on_round, on_stage_end=logger.add_minutes)
    finally:
        bar.close()
        logger.close()
        trainer.close()
    print(f"trained {settings['preset']} to iteration {total}: {last} and {args.out / ONNX_FILE}")
    return 0


def _run_off_policy(args: argparse.Namespace, settings: dict) -> int:
    """The binary off-policy baselines (Stable-Baselines3 DDPG, TD3, SAC): ``warehouse_mj_train.off_policy``."""
    if args.iterations is not None:
        raise UserError(f"--iterations counts PPO iterations; a {settings['algorithm']} preset's budget is --minutes")
    from tqdm import tqdm

    from warehouse_mj_train.off_policy import ONNX_FILE, OffPolicyTrainer

    trainer = OffPolicyTrainer(settings, args.out, resume=args.resume)
    total_s = float(settings["minutes"]) * 60.0
    step_budget = settings.get("env_steps")

    def done_so_far(trainer: OffPolicyTrainer) -> int:
        """The bar's position: env steps when the preset budgets them (the usual end), else seconds."""
        if step_budget:
            return min(trainer.env_steps, step_budget)
        return min(round(trainer.elapsed_s), round(total_s))

    bar = tqdm(
        total=step_budget or round(total_s),
        initial=done_so_far(trainer),
        unit="env step" if step_budget else "s",
        disable=args.no_progress,
        dynamic_ncols=True,
    )

    def on_progress(line: dict, trainer: OffPolicyTrainer, at_checkpoint: bool) -> None:
        bar.update(max(done_so_far(trainer) - bar.n, 0))
        summary = (
            f"success {_pct(line['rolling/success'])} collision {_pct(line['rolling/collision'])} "
            f"near-miss/ep {line['rolling/near_misses']:.2f} {line['perf/env_steps_per_s']:,.0f} env-steps/s "
            f"{line['perf/gradient_steps_per_s']:,.0f} gradient-steps/s"
        )
        bar.set_postfix_str(f"{trainer.env_steps:,} env steps {summary}")
        if args.no_progress and at_checkpoint:
            print(f"{trainer.elapsed_s / 60:.1f}/{total_s / 60:g} min, {trainer.env_steps:,} env steps: {summary}")

    try:
        last = trainer.train(on_progress)
    finally:
        bar.close()
        trainer.close()
    print(
        f"trained {settings['preset']} for {trainer.elapsed_s / 60:.1f} min ({trainer.env_steps:,} env steps, "
        f"{trainer.gradient_steps:,} gradient steps): {last} and {args.out / ONNX_FILE}"
    )
    return 0


def _rate(rate: float | None) -> float:
    """A share that is None when no episode ended, as NaN (printed as a dash)."""
    return math.nan if rate is None else rate


def _pct(rate: float) -> str:
    return "  -  " if math.isnan(rate) else f"{100 * rate:4.1f}%"
