"""A run's learning curve from its ``progress.jsonl``: success, collision and near-misses against minutes and env steps.

Reads the per-iteration lines ``warehouse-mj train`` writes and prints, at every ``--every``
minutes of training wall time (or, with ``--by env_steps``, every ``--every`` environment steps:
how runs of different speeds and algorithms are compared on the same experience), the rolling
figures (the last 200 finished episodes), lambda and the env steps so far, as a markdown table
(``--json`` for JSON instead). An off-policy run (``ddpg_binary``, ``td3_binary``,
``sac_binary``) has no lambda (``-``); its lines also hold ``gradient_steps`` (``--json``).

    .venv/bin/python tools/learning_curve.py runs/NAME [--every 2] [--by minutes|env_steps] [--json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def curve(run_dir: Path, every: float, by: str = "minutes") -> list[dict]:
    """One row per ``every`` of ``by`` (``minutes`` or ``env_steps``): the last line logged by then."""
    path = run_dir / "progress.jsonl"
    try:
        lines = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    except (OSError, ValueError) as exc:
        raise SystemExit(f"learning_curve: cannot read {path}: {exc}") from None
    rows, mark = [], every
    for line, following in zip(lines, [*lines[1:], None], strict=True):
        if following is None or following[by] > mark:
            if line[by] >= mark - every:
                rows.append(line)
            while following is not None and following[by] > mark:
                mark += every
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
    parser.add_argument("--every", type=float, default=2.0, help="minutes or env steps (--by) between rows (default 2)")
    parser.add_argument("--by", choices=("minutes", "env_steps"), default="minutes", help="what --every counts")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if not args.every > 0:
        raise SystemExit(f"learning_curve: --every must be positive, got {args.every:g}")
    rows = curve(args.run, args.every, args.by)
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
