"""A run's learning curve from its ``progress.jsonl``: success, collision and near-misses against minutes and env steps.

Reads the per-iteration lines ``warehouse-mj train`` writes and prints, at every ``--every``
minutes of training wall time, the rolling figures (the last 200 finished episodes), lambda and
the env steps so far, as a markdown table (``--json`` for JSON instead). A DDPG baseline run
(``ddpg_binary``) has no lambda (``-``); its lines also hold ``gradient_steps`` (``--json``).

    .venv/bin/python tools/learning_curve.py runs/NAME [--every 2] [--json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def curve(run_dir: Path, every_min: float) -> list[dict]:
    """One row per ``every_min`` minutes: the last iteration logged by then."""
    lines = [json.loads(line) for line in (run_dir / "progress.jsonl").read_text().splitlines() if line.strip()]
    rows, mark = [], every_min
    for line, following in zip(lines, [*lines[1:], None], strict=True):
        if following is None or following["minutes"] > mark:
            if line["minutes"] >= mark - every_min:
                rows.append(line)
            while following is not None and following["minutes"] > mark:
                mark += every_min
    return rows


def _pct(value: float | None) -> str:
    """A rolling share in %; "-" before any episode finished (logged as null)."""
    return "-" if value is None else f"{100 * value:.1f}"


def _num(value: float | None, digits: int = 2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _lambda(row: dict) -> str:
    """The near-miss weight of a PPO run's line; "-" for a run without one (the DDPG baseline)."""
    value = row.get("near_miss/lambda")
    return "-" if value is None else f"{value:.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--every", type=float, default=2.0, help="minutes between rows (default 2)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = curve(args.run, args.every)
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print(
        "| minutes | iteration | env steps | success % | collision % | near-misses / episode | lambda | env-steps/s |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['minutes']:.1f} | {r['iteration']} | {r['env_steps'] / 1e6:.2f}M | {_pct(r['rolling/success'])} "
            f"| {_pct(r['rolling/collision'])} | {_num(r['rolling/near_misses'])} | {_lambda(r)} "
            f"| {_num(r['perf/env_steps_per_s'], 0)} |"
        )


if __name__ == "__main__":
    main()
