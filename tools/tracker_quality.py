"""How well the lidar tracker sees people and AGVs: its moving tracks against the simulator's ground truth.

``tracked_dwa`` acts on ``ScanTracker.moving()``; this check measures that input, so a change of the
tracker's settings can be judged before a planner is evaluated on it. DWA drives N robots on the
training layouts (never the evaluation set) while a tracker follows their scans and odometry;
every step each reported moving track is matched to the nearest true person, AGV or piece of
debris (``NavBatch.obstacles``, in the robot frame) within ``--match-m``. Printed as JSON:

- ``reported``: moving tracks reported over all steps and robots; ``ghost_share``: the share with
  no true obstacle within ``--match-m`` (a standing rack corner taken for a walker);
- ``true_moving``: true people and AGVs faster than 0.3 m/s within 6 m of a robot, summed over
  steps; ``tracked_share``: the share of them with a reported track within ``--match-m`` (hidden
  ones count as missed, so it is a lower bound of what a sensor could see);
- ``velocity_error_mps``: median and 90th percentile of |estimated - true velocity| of matched tracks.

    python tools/tracker_quality.py [--envs 16] [--steps 600] [--density high] [--randomization nominal] [KEY=VALUE ...]

KEY=VALUE pairs override ``TrackerConfig`` fields (``min_age=5``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys

import numpy as np

from warehouse_mj.errors import UserError

TRUE_MOVING_SPEED_MPS = 0.3
TRUE_RANGE_M = 6.0


def tracker_quality(
    envs: int, steps: int, density: str, randomization: str, overrides: dict, match_m: float = 0.8
) -> dict:
    """The figures of the module docstring for one run."""
    from warehouse_mj.env import WarehouseNavBatch
    from warehouse_mj.env.config import EnvConfig
    from warehouse_mj.planners.dwa import DWAPolicy
    from warehouse_mj.planners.scan_tracks import ScanTracker, TrackerConfig

    try:
        config = TrackerConfig(**overrides)
    except (TypeError, ValueError) as exc:
        raise UserError(f"tracker settings: {exc}") from None
    env = WarehouseNavBatch(EnvConfig(layout_seeds=(0, 1, 2, 3), density=density, randomization=randomization), envs)
    try:
        robot = env.robot
        driver = DWAPolicy(robot, envs, env.control_period_s)
        tracker = ScanTracker(robot, envs, env.control_period_s, config)
        obs = env.reset()
        reported = ghosts = true_moving = tracked = 0
        errors: list[float] = []
        for _ in range(steps):
            state = env.state()
            proprio = np.asarray(obs["proprio"], dtype=np.float64)
            tracker.update(
                np.asarray(obs["scan"])[:, -1] * robot.lidar_range_max_m,
                proprio[:, 0] * driver.v_max_mps,
                proprio[:, 1] * driver.w_max_radps,
            )
            position, velocity, _, present = tracker.moving()
            for e in range(envs):
                truth = env.obstacles(e)
                to_robot = np.exp(-1j * state.yaw_rad[e])
                where = (truth.xy_m @ [1, 1j] - state.xy_m[e] @ [1, 1j]) * to_robot
                moves = (truth.velocity_mps @ [1, 1j]) * to_robot
                mine = np.flatnonzero(present[e])
                reported += len(mine)
                if len(where) == 0:
                    ghosts += len(mine)
                    continue
                gap = np.abs(position[e, mine, None] - where[None])  # (tracks, obstacles)
                nearest = gap.argmin(axis=1)
                matched = gap[np.arange(len(mine)), nearest] < match_m
                ghosts += int((~matched).sum())
                errors += np.abs(velocity[e, mine[matched]] - moves[nearest[matched]]).tolist()
                wanted = (np.abs(moves) > TRUE_MOVING_SPEED_MPS) & (np.abs(where) < TRUE_RANGE_M)
                true_moving += int(wanted.sum())
                if len(mine):
                    tracked += int((wanted & (gap.min(axis=0) < match_m)).sum())
            obs, _, terminated, truncated, _ = env.step(driver.act(obs, state))
            done = np.asarray(terminated) | np.asarray(truncated)
            if done.any():
                driver.reset(done)
                tracker.reset(done)
    finally:
        env.close()
    return {
        "envs": envs,
        "steps": steps,
        "density": density,
        "randomization": randomization,
        "tracker": dataclasses.asdict(config),
        "reported": reported,
        "ghost_share": ghosts / reported if reported else None,
        "true_moving": true_moving,
        "tracked_share": tracked / true_moving if true_moving else None,
        "velocity_error_mps": {
            "median": float(np.median(errors)) if errors else None,
            "p90": float(np.percentile(errors, 90)) if errors else None,
        },
    }


def _override(text: str) -> tuple[str, float | int]:
    key, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        number: float | int = int(value) if value.lstrip("-").isdigit() else float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{key}: not a number: {value!r}") from None
    return key, number


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=16)
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--density", default="high")
    parser.add_argument("--randomization", default="nominal")
    parser.add_argument("overrides", nargs="*", type=_override, help="TrackerConfig KEY=VALUE")
    args = parser.parse_args(argv)
    try:
        if args.envs < 1 or args.steps < 1:
            raise UserError("--envs and --steps must be positive")
        result = tracker_quality(args.envs, args.steps, args.density, args.randomization, dict(args.overrides))
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
