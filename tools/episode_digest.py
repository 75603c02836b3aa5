"""Digest of a fixed rollout: proves a refactor left every episode bit-identical.

Runs a batch (default 16 environments, high density, sim2real randomization, two layouts) for a
number of control steps with a fixed steering rule computed from the observation alone, and
hashes every observation, reward, termination flag, near-miss output and finished-episode
summary. Run it before and after a change on the same machine: equal digests mean equal
episodes. Prints JSON: the digest, the steps, and the outcomes seen.

    .venv/bin/python tools/episode_digest.py [--envs 16] [--steps 400] [--density high] [--people mixed]
        [--without-issue-11-keys]

Summary keys added after the digests were recorded, which change no episode, are left out of the
hash (``UNHASHED_SUMMARY_KEYS``), so the recorded digests still hold: with the defaults
``60efdce881292424ab0baedadc86495e``, with ``--people oblivious`` ``8e9d1b90c1c13469354344c542878375``.
Issue 11's keys (how the people behaved, what was hit) are hashed, as they were when those were
recorded; ``--without-issue-11-keys`` leaves them out too, and then ``--people oblivious`` gives
the digest recorded before issue 11, ``6efa1085f4945190479686e826a2725c`` (oblivious people walk
as everybody walked then).
"""

from __future__ import annotations

import argparse
import hashlib
import json

import numpy as np

from warehouse_mj.env import EnvConfig, WarehouseNavBatch

# Issue 12's clearance to people: added after the digests above were recorded.
UNHASHED_SUMMARY_KEYS = ("min_person_clearance_m",)
# Issue 11's summary keys, absent from the episodes hashed before issue 11.
ISSUE_11_SUMMARY_KEYS = ("people_behaviour", "attentive_fraction", "collision")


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
    parser.add_argument(
        "--without-issue-11-keys",
        action="store_true",
        help="leave issue 11's summary keys out of the hash too (oblivious people: the digest before issue 11)",
    )
    args = parser.parse_args()
    unhashed = UNHASHED_SUMMARY_KEYS + (ISSUE_11_SUMMARY_KEYS if args.without_issue_11_keys else ())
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
            hashed = {k: v for k, v in episode.items() if k not in unhashed}
            digest.update(json.dumps(hashed, sort_keys=True).encode())
            outcomes[episode["outcome"]] = outcomes.get(episode["outcome"], 0) + 1
    env.close()
    result = {"digest": digest.hexdigest()[:32], "steps": args.steps, "envs": args.envs, "people": args.people}
    if args.without_issue_11_keys:
        result["without_issue_11_keys"] = True
    print(json.dumps({**result, "outcomes": outcomes}))


if __name__ == "__main__":
    main()
