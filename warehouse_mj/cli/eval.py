"""``warehouse-mj eval``: a policy over the seeded episode set, or ``--compare`` of finished runs."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from warehouse_mj.cli.argtypes import choice_list, non_negative_int, output_dir, positive_int
from warehouse_mj.cli.episode_args import add_people_option
from warehouse_mj.cli.layout import add_layout_option
from warehouse_mj.densities import DENSITY_NAMES
from warehouse_mj.layout.params import DEFAULT_PRESET
from warehouse_mj.presets import NEAR_MISS, RANDOMIZATION


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``warehouse-mj eval``."""
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument(
        "--policy",
        help="dwa, dwa_worst_case (DWA configured for the robot's specified worst case)"
        ", tracked_dwa (DWA checked against lidar-tracked people and AGVs)"
        ", privileged_dwa (reads ground truth: an upper bound), a training checkpoint (.pt) or an ONNX policy"
        "; field:POLICY runs any of them inside the robot's worst-case protective field",
    )
    what.add_argument("--compare", nargs="+", type=Path, metavar="DIR", help="merge finished evaluation folders")
    parser.add_argument(
        "--out", type=output_dir, required=True, metavar="DIR", help="folder for episodes.jsonl and reports"
    )
    parser.add_argument(
        "--episodes", type=positive_int, default=1000, help="episodes per density (default: %(default)s)"
    )
    parser.add_argument(
        "--density",
        type=choice_list(DENSITY_NAMES),
        default=("low", "medium", "high"),
        help="comma list of densities (default: low,medium,high)",
    )
    parser.add_argument(
        "--randomization",
        default="nominal",
        help=f"randomization preset ({', '.join(RANDOMIZATION.names())}) or YAML file (default: %(default)s)",
    )
    parser.add_argument(
        "--near-miss",
        default="default",
        help=f"near-miss operator preset ({', '.join(NEAR_MISS.names())}) or YAML file: the event threshold "
        "the near-miss counts use (default: %(default)s)",
    )
    add_people_option(parser)
    parser.add_argument("--seed", type=non_negative_int, default=0, help="evaluation seed (default: %(default)s)")
    parser.add_argument("--resume", action="store_true", help="finish an interrupted run in --out")
    parser.add_argument(
        "--workers", type=positive_int, default=os.cpu_count() or 1, help="worker processes (default: the CPU count)"
    )
    parser.add_argument("--envs-per-worker", type=positive_int, default=16, help="environments per worker batch")
    add_layout_option(parser, "layout preset of the evaluation layouts")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Run or merge evaluations and write summary.json, table.md and plots/."""
    from warehouse_mj.errors import UserError
    from warehouse_mj.evaluation.report import write_report
    from warehouse_mj.evaluation.runner import EPISODES_FILE, EvalSpec, read_episodes, run_evaluation

    if args.compare:
        records, layouts = [], {}
        for folder in args.compare:
            path = folder / EPISODES_FILE
            if not path.is_file():
                raise UserError(f"--compare {folder}: no {EPISODES_FILE} there")
            found = read_episodes(path)
            for preset in {str(r.get("layout_preset", DEFAULT_PRESET)) for r in found}:
                layouts.setdefault(preset, folder)
            records += found
        if not records:
            raise UserError("--compare: the folders hold no episodes")
        _refuse_mixed_layouts(layouts)
        args.out.mkdir(parents=True, exist_ok=True)
        rows = write_report(records, args.out)
        print(f"merged {len(records)} episodes of {len(args.compare)} runs into {args.out}/ ({len(rows)} rows)")
        print((args.out / "table.md").read_text())
        return 0
    _check_inputs(args)
    spec = EvalSpec(
        policy=args.policy,
        episodes=args.episodes,
        densities=args.density,
        randomization=args.randomization,
        seed=args.seed,
        layout_preset=args.layout,
        near_miss=args.near_miss,
        people=args.people,
        envs_per_worker=args.envs_per_worker,
    )
    import time

    start = time.perf_counter()
    path = run_evaluation(spec, args.out, resume=args.resume, workers=args.workers, progress=not args.no_progress)
    elapsed = time.perf_counter() - start
    records = read_episodes(path)
    write_report(records, args.out)
    print(f"{len(records)} episodes in {path} ({elapsed:.0f} s this run); reports in {args.out}/")
    print((args.out / "table.md").read_text())
    return 0


def _refuse_mixed_layouts(layouts: dict[str, Path]) -> None:
    """Refuse a comparison over more than one layout preset (``layouts``: each preset, a folder holding it).

    A row is (policy, randomization, people, density): episodes of the small and the medium
    layouts would be pooled into one row without a word.
    """
    from warehouse_mj.errors import UserError

    if len(layouts) > 1:
        held = " and ".join(f"{folder} the {preset}" for preset, folder in sorted(layouts.items()))
        raise UserError(
            f"--compare: {held} layouts' episodes; a row does not say its layout, so compare the folders "
            "of one layout preset at a time"
        )


def _check_inputs(args: argparse.Namespace) -> None:
    """Fail fast, in the parent, on a bad policy, randomization or near-miss preset: nothing is written."""
    from warehouse_mj.env.config import EnvConfig
    from warehouse_mj.nearmiss import NearMissConfig
    from warehouse_mj.policies import load_policy
    from warehouse_mj.randomization import RandomizationPreset
    from warehouse_mj.robot import load_robot_spec

    RandomizationPreset.load(args.randomization)
    NearMissConfig.load(args.near_miss)
    EnvConfig(
        layout_preset=args.layout,
        randomization=args.randomization,
        near_miss=args.near_miss,
        people_behaviour=args.people,
    ).validate("eval")
    load_policy(args.policy, 1, load_robot_spec(), 0.1)
