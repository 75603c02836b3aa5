"""``warehouse-mj bag``: evaluation episodes as ROS 2 bags (MCAP) to open in Foxglove or rviz.

The episodes are the ones ``warehouse-mj eval`` runs (and ``render`` shows) for the same --seed,
--density and --episode, driven by --policy; one bag per episode, ``DIR/episode_<K>/`` (a rosbag2
folder: ``metadata.yaml`` and ``episode_<K>.mcap``, the file Foxglove opens). The topics are listed
in warehouse_mj/bags/writer.py and the README. Every argument is checked before the first episode
runs; a bag that exists is refused, not overwritten.
"""

from __future__ import annotations

import argparse

from warehouse_mj.cli.argtypes import output_dir, positive_int
from warehouse_mj.cli.episode_args import add_episode_arguments, episode_base_config, episode_policy


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``warehouse-mj bag``."""
    add_episode_arguments(parser, seed_required=True)
    parser.add_argument(
        "--count",
        type=positive_int,
        default=1,
        metavar="N",
        help="episodes --episode .. --episode + N - 1 (default: 1)",
    )
    parser.add_argument("--out", type=output_dir, required=True, metavar="DIR", help="folder of the bags")


def run(args: argparse.Namespace) -> int:
    """Run each episode under the policy and write its bag."""
    from warehouse_mj.bags.episode_log import log_episode
    from warehouse_mj.bags.writer import write_episode_bag
    from warehouse_mj.errors import UserError
    from warehouse_mj.fileio import check_output_dir
    from warehouse_mj.render.recorder import eval_episode, eval_episode_env
    from warehouse_mj.robot import load_robot_spec

    check_output_dir(args.out)
    episodes = range(args.episode, args.episode + args.count)
    eval_episode(args.seed, args.density, episodes[-1])  # every number exists before the first runs
    targets = {k: args.out / f"episode_{k}" for k in episodes}
    for target in targets.values():
        if target.exists():
            raise UserError(f"{target} already exists: bags are never overwritten")
    base = episode_base_config(args)
    robot = load_robot_spec()
    for k, target in targets.items():
        policy, config = episode_policy(args, base)
        env = eval_episode_env(args.seed, args.density, k, config)
        try:
            log = log_episode(env, policy)
        finally:
            env.close()
        mcap = write_episode_bag(log, target, robot)
        outcome = log.summary["outcome"] if log.summary else "unfinished"
        print(f"wrote {mcap}: episode {k} of seed {args.seed} at {args.density} density, {outcome} at "
              f"{log.time_s(len(log.xy_m) - 1):.1f} s, {log.steps} steps")  # fmt: skip
    print("open a .mcap file in Foxglove (Open local file); topics: /scan /odom /cmd_vel /tf /obstacles /route ...")
    return 0
