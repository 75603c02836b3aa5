"""Evaluate a policy on the training layouts: the numbers to tune by, never the evaluation set's.

The evaluation set (layouts from seed 1,000,000, ``eval --seed 0``) is for final tables only.
This runs the same harness (``evaluation.runner``: deterministic policies, the same records and
summary rows) on the training layouts instead, with its own environment seed (default 1000, so
its episodes differ from those a training run with seed 0 sees), and prints the summary rows as
JSON lines: success, collision (split by what was hit), near-misses per episode, transit time.

    .venv/bin/python tools/tune_eval.py POLICY [--episodes 200] [--density high] [--people mixed]
        [--layout-seeds 0 1 2 3] [--seed 1000] [--randomization nominal] [--workers 2]
        [--records runs/tune/dwa.jsonl]

``--records`` also writes every episode's record (the evaluation's own, collisions with their
visibility), to read a policy's failures on the training layouts rather than on the evaluation set.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from warehouse_mj.errors import UserError
from warehouse_mj.evaluation.episode_set import EPISODE_SET_VERSION, EvalEpisode
from warehouse_mj.evaluation.metrics import summarize
from warehouse_mj.evaluation.runner import TASK_EPISODES, EvalSpec, Task, task_records
from warehouse_mj.fileio import write_text_atomic


def training_layout_tasks(spec: EvalSpec, layout_seeds: list[int]) -> list[Task]:
    """Episode k of the set runs on training layout k mod L with episode index k, as in the evaluation set.

    The index is unique in the set, so every episode draws its own start, goal and traffic. (As
    layout k mod L's episode k // L, before the harness's ``episode_set_version`` 2, the training
    layouts, which differ by small offsets, replayed one scenario L times: 200 episodes were 50.)
    """
    tasks = []
    for density in spec.densities:
        by_layout: dict[int, list[EvalEpisode]] = {}
        for k in range(spec.episodes):
            seed = layout_seeds[k % len(layout_seeds)]
            by_layout.setdefault(seed, []).append(EvalEpisode(k, density, seed, k))
        for episodes in by_layout.values():
            for start in range(0, len(episodes), TASK_EPISODES):
                tasks.append(Task(spec, tuple(episodes[start : start + TASK_EPISODES])))
    return tasks


def tuning_row(policy: str, harness: dict, workers: int, records_path: str | None = None) -> dict:
    """The harness's one summary row for ``policy`` (dwa, .pt or .onnx), reduced to the tuning figures.

    ``harness`` holds episodes, density, people, randomization, layout_seeds, seed and the
    episode_set_version: the keys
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
    records = sorted(task_records(tasks, workers, harness["episodes"], False), key=lambda r: r["episode"])
    if records_path is not None:
        write_text_atomic(Path(records_path), "".join(json.dumps(r) + "\n" for r in records))
    (row,) = summarize(records)
    return {
        "success_rate": row["success_rate"],
        "collision_rate": row["collision_rate"],
        "timeout_rate": row["timeout_rate"],
        "near_misses_per_episode": row["near_misses_per_episode"],
        "transit_time_s": row["transit_time_s"],
        "collisions_by_kind": {k: v["rate"] for k, v in row["collisions_by_kind"].items()},
        "moving_collision_rate": row["moving_collision_rate"],
    }


def add_harness_arguments(parser: argparse.ArgumentParser, workers: int = 1) -> None:
    """The tuning harness's options, the same in every tool that tunes on the training layouts."""
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--density", default="high")
    parser.add_argument("--people", default="mixed")
    parser.add_argument("--randomization", default="nominal")
    parser.add_argument("--layout-seeds", type=int, nargs="+", default=[0, 1, 2, 3])
    parser.add_argument("--seed", type=int, default=1000, help="environment seed of the tuning episodes")
    parser.add_argument("--workers", type=int, default=workers)


def harness_of(args: argparse.Namespace) -> dict:
    """The harness settings of parsed options; a UserError for the evaluation set's seeds or layouts.

    The evaluation set (layouts from seed 1,000,000, environment seed 0) is for final tables only,
    so a tuning tool refuses it rather than let a choice be made on it.
    """
    if args.episodes < 1:
        raise UserError("--episodes must be positive")
    if args.seed == 0:
        raise UserError("--seed 0 is the evaluation set's seed: tune on another")
    if any(seed >= 1_000_000 for seed in args.layout_seeds):
        raise UserError("layout seeds from 1,000,000 are the evaluation set's: tune on training layouts")
    keys = ("episodes", "density", "people", "randomization", "layout_seeds", "seed")
    # the numbering too: figures measured under another are re-measured (select_checkpoint's resume)
    return {**{key: getattr(args, key) for key in keys}, "episode_set_version": EPISODE_SET_VERSION}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy")
    parser.add_argument("--records", help="also write every episode's record to this JSON-lines file")
    add_harness_arguments(parser, workers=2)
    args = parser.parse_args()
    try:
        harness = harness_of(args)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    row = tuning_row(args.policy, harness, args.workers, args.records)
    out = {"policy": args.policy, "people": args.people, "density": args.density, "episodes": args.episodes}
    out.update(row)
    out["wall_s"] = round(time.perf_counter() - start, 1)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
