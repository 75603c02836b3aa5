"""The options that pick one evaluation episode, shared by ``render`` and ``view``.

Both show the episode ``warehouse-mj eval`` runs for a --seed, --density and --episode number,
in the environment eval builds (--layout, --randomization, --near-miss, --people): one definition of those
options and of the environment they make, so the two commands can never pick different episodes.
"""

from __future__ import annotations

import argparse

from warehouse_mj.cli.argtypes import non_negative_int
from warehouse_mj.cli.layout import add_layout_option
from warehouse_mj.densities import DEFAULT_PEOPLE_BEHAVIOUR, DENSITY_NAMES, PEOPLE_BEHAVIOURS


def add_episode_arguments(parser: argparse.ArgumentParser, *, seed_required: bool) -> None:
    """--policy, --seed, --density, --episode, --layout, --randomization, --near-miss and --people."""
    parser.add_argument(
        "--policy",
        required=True,
        help="'dwa', 'dwa_worst_case' (DWA configured for the robot's specified worst case)"
        ", 'tracked_dwa' (DWA checked against lidar-tracked people and AGVs)"
        ", 'privileged_dwa' (reads ground truth), a training checkpoint (.pt) or an exported policy (.onnx)"
        "; 'field:POLICY' runs any of them inside the robot's worst-case protective field",
    )
    seed_help = "evaluation seed: the same episodes as `eval --seed`" + ("" if seed_required else " (default: 0)")
    parser.add_argument("--seed", type=non_negative_int, required=seed_required, default=0, help=seed_help)
    parser.add_argument(
        "--density", choices=DENSITY_NAMES, default="high", help="obstacle density (default: %(default)s)"
    )
    parser.add_argument(
        "--episode", type=non_negative_int, default=0, metavar="K", help="episode number in the set (default: 0)"
    )
    add_layout_option(parser, "layout preset, as `eval --layout`")
    parser.add_argument(
        "--randomization", default="nominal", help="randomization preset or YAML, as in eval (default: nominal)"
    )
    parser.add_argument(
        "--near-miss",
        default="default",
        help="near-miss operator preset or YAML: the MSD and event threshold (default: default, as eval)",
    )
    add_people_option(parser)


def add_people_option(parser: argparse.ArgumentParser) -> None:
    """--people: how the simulated people react to the robot (eval, render, view)."""
    parser.add_argument(
        "--people",
        choices=PEOPLE_BEHAVIOURS,
        default=DEFAULT_PEOPLE_BEHAVIOUR,
        help="how people react to the robot: mixed (three in four attentive), oblivious (nobody reacts, "
        "the worst case) or attentive (everybody) (default: %(default)s)",
    )


def episode_base_config(args: argparse.Namespace):
    """The validated environment config the chosen episode runs in (one MuJoCo thread, as eval's workers)."""
    from warehouse_mj.env.config import EnvConfig
    from warehouse_mj.policies import reads_privileged

    base = EnvConfig(
        layout_preset=args.layout,
        randomization=args.randomization,
        near_miss=args.near_miss,
        people_behaviour=args.people,
        threads=1,
        privileged=reads_privileged(args.policy),
    )
    base.validate(args.command)
    return base


def episode_policy(args: argparse.Namespace, base):
    """The --policy for one environment at the config's control rate, and the config with the observation it reads.

    One-line UserError if the policy is unloadable.
    """
    from warehouse_mj.errors import UserError
    from warehouse_mj.policies import env_config_for, load_policy
    from warehouse_mj.robot import load_robot_spec

    try:
        policy = load_policy(args.policy, 1, load_robot_spec(), 1.0 / base.control_hz)
    except ImportError as exc:
        raise UserError(f"policy {args.policy!r} cannot be loaded here: {exc}") from None
    return policy, env_config_for(policy, base)
