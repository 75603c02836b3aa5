"""``warehouse-mj replay``: a recorded ROS 2 bag through an exported policy, its commands beside the recorded ones.

Reads the bag's LaserScan and Odometry (and the subgoal, from a topic or a fixed --goal in the
odometry frame), runs the ONNX policy on the torch-free deploy runner at its control period, and
writes ``DIR/commands.csv``, ``DIR/commands.png`` and ``DIR/bag`` (``/cmd_vel`` recorded,
``/cmd_vel_policy``). How time, scan rates and latency are handled: warehouse_mj/bags/replay.py.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from warehouse_mj.cli.argtypes import output_dir, positive_seconds


def _goal(text: str) -> tuple[float, float]:
    import math

    parts = text.split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--goal must be X,Y in metres, got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f"--goal must be finite, got {text!r}")
    return x, y


def _onnx(text: str) -> Path:
    path = Path(text)
    if path.suffix.lower() != ".onnx":
        raise argparse.ArgumentTypeError(f"{text!r} is not an exported policy (.onnx): replay runs the deploy runner")
    return path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``warehouse-mj replay``."""
    parser.add_argument("bag", type=Path, metavar="BAG", help="a ROS 2 bag: its folder, or its .mcap file")
    parser.add_argument("--policy", type=_onnx, required=True, help="an exported policy (.onnx)")
    parser.add_argument("--out", type=output_dir, required=True, metavar="DIR", help="a new (or empty) folder")
    parser.add_argument("--scan-topic", default="/scan", help="sensor_msgs/LaserScan topic (default: /scan)")
    parser.add_argument("--odom-topic", default="/odom", help="nav_msgs/Odometry topic (default: /odom)")
    parser.add_argument(
        "--subgoal-topic",
        default="/subgoal",
        help="geometry_msgs/PointStamped topic of the subgoal, in base_link or odom (default: /subgoal)",
    )
    parser.add_argument(
        "--goal", type=_goal, metavar="X,Y", help="a fixed goal in the odometry frame instead of --subgoal-topic"
    )
    parser.add_argument(
        "--cmd-topic", default="/cmd_vel", help="geometry_msgs/Twist topic of the recorded commands (default: /cmd_vel)"
    )
    parser.add_argument(
        "--period",
        type=positive_seconds,
        metavar="S",
        help="the policy's control period in seconds (default: the environment's, 0.1)",
    )


def run(args: argparse.Namespace) -> int:
    """Replay the bag and report how far the policy's commands lie from the recorded ones."""
    from warehouse_mj.bags.replay import ReplayTopics, replay_bag

    topics = ReplayTopics(
        scan=args.scan_topic,
        odom=args.odom_topic,
        subgoal=None if args.goal is not None else args.subgoal_topic,
        cmd_vel=args.cmd_topic,
    )
    result = replay_bag(args.bag, args.policy, args.out, topics, goal_xy_m=args.goal, control_period_s=args.period)
    print(f"replayed {result.steps} scans of {args.bag} through {args.policy}: {args.out}/commands.csv, "
          f"commands.png and bag/")  # fmt: skip
    if result.compared:
        dv, dw = result.max_abs_difference
        print(f"  {result.compared} steps with a recorded command: largest difference {dv:.4f} m/s, {dw:.4f} rad/s")
    else:
        print(f"  no recorded commands on {args.cmd_topic} to compare with")
    return 0
