"""What each policy loses from nominal to the reality gap, and whether one loses less, episode by episode.

Issue 23's bar compares what policies lose under ``reality_gap``: the near-miss policy must lose
less than the binary ablation and both DWA rows, with the paired difference's interval clear of
zero. Every evaluation of the seed-0 set runs the same seeded episodes, so a policy's loss on one
episode is its success there under nominal minus its success there under the gap (1, 0 or -1),
and two policies' losses compare episode by episode: the mean of (loss of A - loss of B) over
the episodes all four folders share, with a 95% bootstrap interval (``evaluation.metrics``).

Each ``--policy NAME NOMINAL_DIR GAP_DIR`` names a policy and its two finished evaluation folders
(``episodes.jsonl`` in each); the first is the one compared with every other. Prints a Markdown
table: success under both, the loss, and the paired difference of losses against the first.

``--pair A B`` (names given with ``--policy``) adds a second table: A's success minus B's under
each condition, episode by episode, with its interval: what a layer wrapped around a policy
(``field:POLICY`` against POLICY) gains, nominal and under the gap.

    .venv/bin/python tools/transfer_loss.py --policy near_miss runs/a/nominal runs/a/gap
        --policy dwa runs/d/nominal runs/d/gap [--pair near_miss dwa] [--out results/transfer.md]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from warehouse_mj.errors import UserError
from warehouse_mj.evaluation.metrics import episode_key, mean_difference
from warehouse_mj.evaluation.runner import EPISODES_FILE, read_episodes
from warehouse_mj.fileio import write_text_atomic


def success_by_episode(folder: Path) -> dict[tuple[int, int, int], int]:
    """1 or 0 per seeded episode of a finished evaluation folder; UserError if it holds none."""
    records = read_episodes(folder / EPISODES_FILE)
    if not records:
        raise UserError(f"{folder} holds no {EPISODES_FILE}: give a finished evaluation folder")
    return {episode_key(r): int(r["outcome"] == "success") for r in records}


def _paired_points(a: list[int], b: list[int]) -> str:
    """mean(a - b) in points with its 95% bootstrap interval, as "+x.x [+lo, +hi]"."""
    diff = mean_difference([x - y for x, y in zip(a, b, strict=True)])
    low, high = diff["ci"]
    return f"{100 * diff['mean']:+.1f} [{100 * low:+.1f}, {100 * high:+.1f}]"


def transfer_table(policies: list[tuple[str, Path, Path]], pairs: list[tuple[str, str]] = ()) -> str:
    """The Markdown tables of the module docstring."""
    runs = [(name, success_by_episode(nominal), success_by_episode(gap)) for name, nominal, gap in policies]
    names = [name for name, _, _ in runs]
    for pair in pairs:
        if unknown := [n for n in pair if n not in names]:
            raise UserError(f"--pair names {', '.join(unknown)}, not given with --policy ({', '.join(names)})")
    shared = set.intersection(*(set(nominal) & set(gap) for _, nominal, gap in runs))
    if not shared:
        raise UserError("the folders share no episode: evaluate every policy on the same set (--seed, --layout)")
    keys = sorted(shared)
    losses = {name: [nominal[k] - gap[k] for k in keys] for name, nominal, gap in runs}
    first = runs[0][0]
    lines = [
        f"{len(keys)} episodes shared by every folder; loss = success under nominal minus under reality_gap "
        f"(points); the paired difference is {first}'s loss minus the row's, episode by episode, "
        "with a 95% bootstrap interval (negative: the first loses less).",
        "",
        f"| policy | success nominal % | success reality_gap % | loss (points) | {first}'s loss minus this (points) |",
        "|---|---|---|---|---|",
    ]
    for name, nominal, gap in runs:
        nominal_pct = 100.0 * sum(nominal[k] for k in keys) / len(keys)
        gap_pct = 100.0 * sum(gap[k] for k in keys) / len(keys)
        paired = "-" if name == first else _paired_points(losses[first], losses[name])
        lines.append(f"| {name} | {nominal_pct:.1f} | {gap_pct:.1f} | {nominal_pct - gap_pct:.1f} | {paired} |")
    if pairs:
        by_name = {name: (nominal, gap) for name, nominal, gap in runs}
        lines += [
            "",
            "Success of the first of each pair minus the second's, episode by episode (points, 95% bootstrap interval)",
            "",
            "| pair | nominal | reality_gap |",
            "|---|---|---|",
        ]
        for a, b in pairs:
            (a_nominal, a_gap), (b_nominal, b_gap) = by_name[a], by_name[b]
            nominal = _paired_points([a_nominal[k] for k in keys], [b_nominal[k] for k in keys])
            gap = _paired_points([a_gap[k] for k in keys], [b_gap[k] for k in keys])
            lines.append(f"| {a} minus {b} | {nominal} | {gap} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", nargs=3, action="append", required=True, metavar=("NAME", "NOMINAL_DIR", "GAP_DIR"))
    parser.add_argument(
        "--pair", nargs=2, action="append", default=[], metavar=("A", "B"), help="also A's success minus B's"
    )
    parser.add_argument("--out", type=Path, help="write the table here as well (atomically)")
    args = parser.parse_args(argv)
    try:
        if len(args.policy) < 2:
            raise UserError("give at least two --policy entries: the first is compared with the others")
        policies = [(name, Path(nominal), Path(gap)) for name, nominal, gap in args.policy]
        table = transfer_table(policies, [tuple(pair) for pair in args.pair])
        if args.out:
            write_text_atomic(args.out, table)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(table, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
