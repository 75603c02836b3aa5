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


def tuning_row(policy: str, harness: dict, workers: int) -> dict:
    """The harness's one summary row for ``policy`` (dwa, .pt or .onnx), reduced to the tuning figures.

    ``harness`` holds episodes, density, people, randomization, layout_seeds and seed: the keys
    ``tools/select_checkpoint.py`` records beside its figures so that a resumed sweep can tell
    whether they still apply.
    """
    spec = EvalSpec(
        policy=policy,
        episodes=harness["episodes"],
        densities=(harness["density"],),
        randomization=harness["randomization"],
        seed=harness["seed"],
        people=harness["people"],
    )
    tasks = training_layout_tasks(spec, harness["layout_seeds"])
    (row,) = summarize(list(task_records(tasks, workers, harness["episodes"], False)))
    return {
        "success_rate": row["success_rate"],
        "collision_rate": row["collision_rate"],
        "timeout_rate": row["timeout_rate"],
        "near_misses_per_episode": row["near_misses_per_episode"],
        "transit_time_s": row["transit_time_s"],
        "collisions_by_kind": {k: v["rate"] for k, v in row["collisions_by_kind"].items()},
        "moving_collision_rate": row["moving_collision_rate"],
    }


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
    harness = {
        "episodes": args.episodes,
        "density": args.density,
        "people": args.people,
        "randomization": args.randomization,
        "layout_seeds": args.layout_seeds,
        "seed": args.seed,
    }
    start = time.perf_counter()
    row = tuning_row(args.policy, harness, args.workers)
    out = {"policy": args.policy, "people": args.people, "density": args.density, "episodes": args.episodes}
    out.update(row)
    out["wall_s"] = round(time.perf_counter() - start, 1)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
