"""Evaluate a policy on the training layouts: the numbers to tune by, never the evaluation set's.

The evaluation set (layouts from seed 1,000,000, ``eval --seed 0``) is for final tables only.
This runs the same harness (``evaluation.runner``: deterministic policies, the same records and
summary rows) on the training layouts instead, with its own environment seed (default 1000, so
its episodes differ from those a training run with seed 0 sees), and prints the summary rows as
JSON lines: success, collision (split by what was hit), near-misses per episode, transit time.

    .venv/bin/python tools/tune_eval.py POLICY [--episodes 200] [--density high] [--people mixed]
        [--layout-seeds 0 1 2 3] [--seed 1000] [--randomization nominal] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import time

from warehouse_mj.evaluation.episode_set import EvalEpisode
from warehouse_mj.evaluation.metrics import summarize
from warehouse_mj.evaluation.runner import TASK_EPISODES, EvalSpec, Task, task_records


def training_layout_tasks(spec: EvalSpec, layout_seeds: list[int]) -> list[Task]:
    """Episode k of the set runs on training layout k mod L as that layout's episode k // L."""
    tasks = []
    for density in spec.densities:
        by_layout: dict[int, list[EvalEpisode]] = {}
        for k in range(spec.episodes):
            seed = layout_seeds[k % len(layout_seeds)]
            by_layout.setdefault(seed, []).append(EvalEpisode(k, density, seed, k // len(layout_seeds)))
        for episodes in by_layout.values():
            for start in range(0, len(episodes), TASK_EPISODES):
                tasks.append(Task(spec, tuple(episodes[start : start + TASK_EPISODES])))
    return tasks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--density", default="high")
    parser.add_argument("--people", default="mixed")
    parser.add_argument("--randomization", default="nominal")
    parser.add_argument("--layout-seeds", type=int, nargs="+", default=[0, 1, 2, 3])
    parser.add_argument("--seed", type=int, default=1000, help="environment seed of the tuning episodes")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    spec = EvalSpec(
        policy=args.policy,
        episodes=args.episodes,
        densities=(args.density,),
        randomization=args.randomization,
        seed=args.seed,
        people=args.people,
    )
    start = time.perf_counter()
    records = list(task_records(training_layout_tasks(spec, args.layout_seeds), args.workers, args.episodes, False))
    for row in summarize(records):
        keep = ("success_rate", "collision_rate", "timeout_rate", "near_misses_per_episode", "transit_time_s")
        out = {"policy": args.policy, "people": row["people"], "density": row["density"], "episodes": row["episodes"]}
        out.update({k: row[k] for k in keep})
        out["collisions_by_kind"] = {k: v["rate"] for k, v in row["collisions_by_kind"].items()}
        out["moving_collision_rate"] = row["moving_collision_rate"]
        out["wall_s"] = round(time.perf_counter() - start, 1)
        print(json.dumps(out))


if __name__ == "__main__":
    main()
