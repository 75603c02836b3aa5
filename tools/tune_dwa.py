r"""Sweep the DWA baseline's weights and horizon on training layouts; results as JSON lines and a Markdown table.

Every configuration drives the same episodes: for each training layout, a WarehouseNavBatch of
that layout alone runs with auto-reset until its episodes 0 .. K-1 have all finished (later ones,
started meanwhile, are not counted), so that the configurations are compared on identical starts,
goals, obstacles and randomization draws. Only training layouts (seeds below 1,000,000; those at
or above are reserved for evaluation). Settings not swept are SWEEP_BASE's, written out here so
that a table stays reproducible after DWAConfig's defaults have become the sweep's winner.

    .venv/bin/python tools/tune_dwa.py --grid stage1 --out runs/dwa/stage1.jsonl
    .venv/bin/python tools/tune_dwa.py --grid stage2 --from runs/dwa/stage1.jsonl --out runs/dwa/stage2.jsonl
    .venv/bin/python tools/tune_dwa.py --grid confirm --from runs/dwa/stage1.jsonl,runs/dwa/stage2.jsonl \
        --episodes 100 --out runs/dwa/confirm_high.jsonl
    .venv/bin/python tools/tune_dwa.py --grid one --from runs/dwa/confirm_high.jsonl --density medium \
        --episodes 100 --out runs/dwa/confirm_medium.jsonl
    .venv/bin/python tools/tune_dwa.py --table runs/dwa/stage1.jsonl
    .venv/bin/python tools/tune_dwa.py --time 16 --from runs/dwa/confirm_high.jsonl   # act() cost

The output is appended to and configurations already in it are skipped, so a sweep can be
interrupted and resumed. Run one sweep at a time on a shared machine (it uses one MuJoCo thread).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import statistics
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from warehouse_mj.cli.argtypes import output_file
from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.planners import DWAConfig, DWAPolicy

EVALUATION_SEEDS_FROM = 1_000_000  # layout seeds at or above are the evaluation set's: never tune on them
TRAINING_SEEDS = (0, 1, 2, 3, 4)
# The starting point of the sweep: Nav2 DWB's horizon and sampling, this repository's first guesses.
SWEEP_BASE = {
    "sim_time_s": 1.7,
    "sim_step_s": 0.1,
    "v_samples": 20,
    "w_samples": 20,
    "weight_clearance": 1.0,
    "weight_progress": 2.0,
    "weight_heading": 0.5,
    "weight_speed": 0.5,
    "weight_smoothness": 0.1,
    "safety_margin_m": 0.1,
    "clearance_cap_m": 0.3,
    "braking_admissibility": True,
    "reaction_time_s": 0.2,
    "decel_fraction": 0.8,
    "contact_margin_m": 0.03,
}


def stage1_grid() -> list[dict]:
    """Horizon x clearance weight x heading/progress weights x safety margin: 3 x 2 x 2 x 2 = 24."""
    grid = []
    for sim_time, clearance, (heading, progress), margin in itertools.product(
        (1.0, 1.7, 2.5), (0.5, 1.5), ((0.5, 2.0), (1.5, 1.0)), (0.05, 0.15)
    ):
        grid.append(
            {
                "sim_time_s": sim_time,
                "weight_clearance": clearance,
                "weight_heading": heading,
                "weight_progress": progress,
                "safety_margin_m": margin,
            }
        )
    return grid


def stage2_grid(base: dict) -> list[dict]:
    """One knob at a time around stage 1's best: horizon, weights, clearance cap, admissibility, reaction, speed."""
    horizon = base.get("sim_time_s", SWEEP_BASE["sim_time_s"])
    clearance = base.get("weight_clearance", SWEEP_BASE["weight_clearance"])
    variants = [
        {},
        {"sim_time_s": round(0.7 * horizon, 2)},
        {"sim_time_s": round(1.3 * horizon, 2)},
        {"weight_clearance": 0.0},
        {"weight_clearance": 2.0 * clearance},
        {"clearance_cap_m": 0.2},
        {"clearance_cap_m": 0.6},
        {"braking_admissibility": False},
        {"reaction_time_s": 0.4},
        {"weight_speed": 0.0},
        {"weight_speed": 1.0},
        {"weight_smoothness": 0.0},
        {"weight_smoothness": 0.5},
        {"max_speed_fraction": 0.8},
        {"max_speed_fraction": 0.67},
    ]
    return [{**base, **v} for v in variants]


def best_rows(paths: list[Path], top: int) -> list[dict]:
    """The ``top`` best result rows of the files (success first, then fewer collisions), distinct settings."""
    rows = sorted((r for p in paths for r in read_rows(p)), key=lambda r: (-r["success_pct"], r["collision_pct"]))
    seen, out = set(), []
    for r in rows:
        key = config_key(r["settings"])
        if key not in seen:
            seen.add(key)
            out.append(r)
    return out[:top]


def confirm_grid(paths: list[Path], top: int) -> list[dict]:
    """The leaders of the earlier stages, within noise of each other on 150 episodes, re-run on more.

    With the sweep's starting point ({}: SWEEP_BASE itself) for reference.
    """
    return [r["settings"] for r in best_rows(paths, top)] + [{}]


def config_key(settings: dict) -> str:
    """A stable name for a configuration: its settings that differ from DWAConfig's defaults at the time."""
    return json.dumps(settings, sort_keys=True)


def run_config(settings: dict, env_config: EnvConfig, envs_per_layout: int, episodes_per_layout: int) -> dict:
    """Drive episodes 0..K-1 of every layout with the DWA of SWEEP_BASE + ``settings``; outcomes and cost."""
    config = DWAConfig(**{**SWEEP_BASE, **settings})
    done: list[dict] = []
    act_s: list[float] = []
    steps = faults = 0
    start = time.perf_counter()
    for seed in env_config.layout_seeds:
        env = WarehouseNavBatch(env_config.replace(layout_seeds=(seed,)), num_envs=envs_per_layout)
        policy = DWAPolicy(env.robot, envs_per_layout, env.control_period_s, config)
        obs = env.reset()
        finished: dict[int, dict] = {}
        while len(finished) < episodes_per_layout:  # every episode ends: success, collision or timeout
            t0 = time.perf_counter()
            actions = policy.act(obs)
            act_s.append((time.perf_counter() - t0) / envs_per_layout)
            obs, _, terminated, truncated, info = env.step(actions)
            policy.reset(terminated | truncated)
            steps += 1
            for episode in info.get("episodes", ()):
                if episode["episode"] < episodes_per_layout:
                    finished[episode["episode"]] = episode
        faults += env.fault_count
        env.close()
        done.extend(finished.values())
    wall_s = time.perf_counter() - start
    outcomes = [e["outcome"] for e in done]
    n = len(done)
    success_times = [e["time_s"] for e in done if e["outcome"] == "success"]
    return {
        "settings": settings,
        "config": dataclasses.asdict(config),
        "episodes": n,
        "success_pct": 100.0 * outcomes.count("success") / n,
        "collision_pct": 100.0 * outcomes.count("collision") / n,
        "timeout_pct": 100.0 * outcomes.count("timeout") / n,
        "fault_pct": 100.0 * outcomes.count("fault") / n,
        "near_misses_per_episode": sum(e["near_misses"] for e in done) / n,
        "success_time_s": statistics.fmean(success_times) if success_times else None,
        "steps": steps,
        "faults": faults,
        "act_ms_per_env_median": 1e3 * statistics.median(act_s),
        "wall_s": wall_s,
    }


def time_act(env_config: EnvConfig, num_envs: int, steps: int, settings: dict) -> dict:
    """Median and quartiles of DWAPolicy.act's wall time in the environment's loop (one batch of num_envs)."""
    env = WarehouseNavBatch(env_config, num_envs=num_envs)
    policy = DWAPolicy(env.robot, num_envs, env.control_period_s, DWAConfig(**{**SWEEP_BASE, **settings}))
    obs = env.reset()
    act_s = []
    for _ in range(steps):
        t0 = time.perf_counter()
        actions = policy.act(obs)
        act_s.append(time.perf_counter() - t0)
        obs, _, terminated, truncated, _ = env.step(actions)
        policy.reset(terminated | truncated)
    env.close()
    q1, median, q3 = statistics.quantiles(act_s[10:], n=4)  # the first steps warm caches up
    return {
        "num_envs": num_envs,
        "steps": steps,
        "act_ms_median": 1e3 * median,
        "act_ms_quartiles": [1e3 * q1, 1e3 * q3],
        "act_ms_per_env_median": 1e3 * median / num_envs,
    }


def table(rows: list[dict]) -> str:
    """Markdown table of result rows, best first (success, then fewer collisions)."""
    rows = sorted(rows, key=lambda r: (-r["success_pct"], r["collision_pct"]))
    varied = sorted({k for r in rows for k in r["settings"]})
    short = {
        "sim_time_s": "T (s)",
        "weight_clearance": "w_clear",
        "weight_heading": "w_head",
        "weight_progress": "w_prog",
        "weight_speed": "w_speed",
        "weight_smoothness": "w_smooth",
        "safety_margin_m": "margin (m)",
        "clearance_cap_m": "cap (m)",
        "braking_admissibility": "braking",
        "reaction_time_s": "t_r (s)",
        "max_speed_fraction": "v_max share",
    }
    head = [short.get(k, k) for k in varied] + [
        "episodes",
        "success %",
        "collision %",
        "timeout %",
        "near-misses / ep",
        "success time (s)",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        values = [r["config"][k] for k in varied]
        cells = [str(v) for v in values] + [
            str(r["episodes"]),
            f"{r['success_pct']:.1f}",
            f"{r['collision_pct']:.1f}",
            f"{r['timeout_pct']:.1f}",
            f"{r['near_misses_per_episode']:.2f}",
            "-" if r["success_time_s"] is None else f"{r['success_time_s']:.1f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def read_rows(path: Path) -> list[dict]:
    """Result rows of a JSON-lines file (none if it does not exist)."""
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", choices=("stage1", "stage2", "confirm", "one"), default="stage1")
    parser.add_argument("--base", default="{}", help="JSON settings: stage 2's centre, or the one configuration")
    parser.add_argument("--from", dest="sources", help="comma-separated results files: --base becomes their best")
    parser.add_argument("--top", type=int, default=6, help="confirm: how many of the --from files' best to re-run")
    parser.add_argument("--density", default="high")
    parser.add_argument("--randomization", default="nominal")
    parser.add_argument("--layout", default="medium", help="layout preset (default: %(default)s)")
    parser.add_argument("--seeds", default=",".join(map(str, TRAINING_SEEDS)), help="training layout seeds")
    parser.add_argument(
        "--episodes", type=int, default=30, help="per layout: episodes 0..N-1, the same for every config"
    )
    parser.add_argument("--envs", type=int, default=8, help="environments per layout")
    parser.add_argument("--out", type=output_file, help="JSON-lines results file (appended; done configs skipped)")
    parser.add_argument("--table", type=Path, help="print the Markdown table of a results file and exit")
    parser.add_argument("--time", type=int, metavar="N", help="time act() with N environments (--base settings)")
    parser.add_argument("--time-steps", type=int, default=400)
    args = parser.parse_args(argv)

    if args.table:
        print(table(read_rows(args.table)))
        return 0
    seeds = tuple(int(s) for s in args.seeds.split(","))
    if any(s >= EVALUATION_SEEDS_FROM for s in seeds):
        parser.error(f"layout seeds >= {EVALUATION_SEEDS_FROM} are reserved for evaluation")
    base = json.loads(args.base)
    sources = [Path(p) for p in args.sources.split(",")] if args.sources else []
    if sources and args.grid != "confirm":
        base = best_rows(sources, 1)[0]["settings"]
    if args.time:
        timing_config = EnvConfig(
            layout_preset=args.layout, layout_seeds=seeds, density=args.density, randomization=args.randomization
        )
        print(json.dumps(time_act(timing_config.replace(threads=1), args.time, args.time_steps, base)))
        return 0
    if args.out is None:
        parser.error("--out is required")
    grid = {
        "stage1": stage1_grid,
        "stage2": lambda: stage2_grid(base),
        "confirm": lambda: confirm_grid(sources, args.top),
        "one": lambda: [base],
    }[args.grid]()
    env_config = EnvConfig(
        layout_preset=args.layout,
        layout_seeds=seeds,
        density=args.density,
        randomization=args.randomization,
        threads=1,
    )
    done = {config_key(r["settings"]) for r in read_rows(args.out)}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    header = {
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(sys.argv),
        "env": {k: v for k, v in dataclasses.asdict(env_config).items() if k != "reward_weights"},
        "envs": args.envs,
        "sweep_base": SWEEP_BASE,
    }
    print(json.dumps(header), flush=True)
    for settings in grid:
        if config_key(settings) in done:
            continue
        row = run_config(settings, env_config, args.envs, args.episodes)
        row["run"] = {k: header[k] for k in ("date", "command", "env", "envs")}
        with args.out.open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(
            f"{config_key(settings)}: success {row['success_pct']:.1f}% collision {row['collision_pct']:.1f}% "
            f"timeout {row['timeout_pct']:.1f}% ({row['episodes']} episodes, {row['wall_s']:.0f} s, "
            f"act {row['act_ms_per_env_median']:.3f} ms/env)",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
