"""Digest of a fixed rollout: proves a refactor left every episode bit-identical.

Runs a batch (default 16 environments, high density, sim2real randomization, two layouts) for a
number of control steps with a fixed steering rule computed from the observation alone, and
hashes every observation, reward, termination flag, near-miss output and finished-episode
summary. Run it before and after a change on the same machine: equal digests mean equal
episodes. Prints JSON: the digest, the steps, and the outcomes seen.

    .venv/bin/python tools/episode_digest.py [--envs 16] [--steps 400] [--density high] [--people mixed]
"""

from __future__ import annotations

import argparse
import hashlib
import json

import numpy as np

from warehouse_mj.env import EnvConfig, WarehouseNavBatch


def steer(obs: dict[str, np.ndarray]) -> np.ndarray:
    """Toward the subgoal, slower when the front of the last scan is close (observation only)."""
    heading = obs["proprio"][:, 3].astype(np.float64)
    scan = obs["scan"][:, -1].astype(np.float64)
    front = np.concatenate([scan[:, :30], scan[:, -30:]], axis=1).min(axis=1) * 12.0
    v = np.clip(0.8 * (front - 0.6), 0.0, 1.2) * (np.abs(heading) < 0.8)
    return np.stack([v, np.clip(2.0 * heading, -2.0, 2.0)], axis=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=16)
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--density", default="high")
    parser.add_argument("--randomization", default="sim2real")
    parser.add_argument("--people", default="mixed", help="people's behaviour (oblivious: as before issue 11)")
    args = parser.parse_args()
    config = EnvConfig(
        layout_preset="small",
        layout_seeds=(3, 4),
        density=args.density,
        randomization=args.randomization,
        people_behaviour=args.people,
        threads=1,
    )
    env = WarehouseNavBatch(config, args.envs)
    digest = hashlib.sha256()
    outcomes: dict[str, int] = {}
    obs = env.reset()
    for _ in range(args.steps):
        obs, reward, terminated, truncated, info = env.step(steer(obs))
        for array in (obs["scan"], obs["proprio"], reward, terminated, truncated, info["clearance_m"]):
            digest.update(np.ascontiguousarray(array).tobytes())
        for key in sorted(info["near_miss"]):
            digest.update(np.ascontiguousarray(info["near_miss"][key]).tobytes())
        for episode in info.get("episodes", ()):
            digest.update(json.dumps(episode, sort_keys=True).encode())
            outcomes[episode["outcome"]] = outcomes.get(episode["outcome"], 0) + 1
    env.close()
    result = {"digest": digest.hexdigest()[:32], "steps": args.steps, "envs": args.envs, "people": args.people}
    print(json.dumps({**result, "outcomes": outcomes}))


if __name__ == "__main__":
    main()
