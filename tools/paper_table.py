"""Set our high-density evaluation beside the paper's Table 2, check issue 12's bar, and tabulate transfer.

Reads the ``summary.json`` of finished evaluation folders (``warehouse-mj eval`` or ``eval
--compare``) and writes one Markdown file with three parts:

1. **Table 2, side by side**: the paper's rows (section 4.2: high density, 1000 episodes) and
   ours at high density, nominal randomization, the default people mix, each with its 95%
   interval. Our DDPG baseline stands beside the paper's binary-reward DRL; the binary PPO, the
   reward-shaped PPO and the other advantage mode are extra rows the paper has no number for.
2. **The bar** (issue 12): the near-miss policy's success >= 94.8%, collisions <= 3.2% and
   near-misses <= 1.1 per episode, and its 95% intervals on collision rate and near-miss rate
   clear of (entirely below) DWA's and both binary baselines'. Each check says pass or fail.
3. **Transfer**: each policy's success at high density under nominal and ``reality_gap``
   randomization, and the change.
4. **Paired differences** (with ``--paired``, folders holding ``episodes.jsonl``): every policy
   ran the same seeded episodes, so the near-miss policy's difference from each other policy is
   measured episode by episode (collision, near-misses), with a 95% bootstrap interval of the
   mean difference: tighter than comparing two separate intervals.

    .venv/bin/python tools/paper_table.py runs/final/*/ --out results/paper_table2.md
        [--near-miss near_miss] [--dwa dwa] [--binary binary ddpg_binary] [--paired runs/final/*/nominal]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from warehouse_mj.cli.argtypes import output_file
from warehouse_mj.errors import UserError
from warehouse_mj.evaluation.metrics import mean_difference, paired_episodes
from warehouse_mj.evaluation.runner import EPISODES_FILE, read_episodes
from warehouse_mj.fileio import write_text_atomic

# The paper's Table 2 (section 4.2, "Comparative Evaluation Metrics in High-Density Simulation"):
# success %, collision %, near-misses per episode, average transit time s. Reference data, not a setting.
PAPER_TABLE2 = {
    "Standard DWA Planner": (76.5, 12.0, 4.8, 45.2),
    "Baseline DRL (Binary Reward)": (82.3, 17.7, 6.2, 34.5),
    "Near-Miss Driven DRL (Proposed)": (94.8, 3.2, 1.1, 38.7),
}
BAR_SUCCESS, BAR_COLLISION, BAR_NEAR_MISSES = PAPER_TABLE2["Near-Miss Driven DRL (Proposed)"][:3]


def load_rows(paths: list[Path]) -> list[dict]:
    """Every summary row of the given folders (or summary.json files); later duplicates win."""
    rows: dict[tuple, dict] = {}
    for path in paths:
        summary = path / "summary.json" if path.is_dir() else path
        if not summary.is_file():
            raise UserError(f"{path}: no summary.json (is the evaluation finished?)")
        try:
            document = json.loads(summary.read_text())
            found = document["rows"]
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise UserError(f"{summary}: not an evaluation summary ({exc})") from None
        for row in found:
            rows[(row["policy"], row["randomization"], row["people"], row["density"])] = row
    return list(rows.values())


def find(rows: list[dict], policy: str, randomization: str = "nominal", people: str = "mixed") -> dict | None:
    """The high-density row of ``policy`` under ``randomization`` and ``people``, if evaluated."""
    for row in rows:
        if (row["policy"], row["randomization"], row["people"], row["density"]) == (
            policy,
            randomization,
            people,
            "high",
        ):
            return row
    return None


def _pct(row: dict, key: str) -> str:
    low, high = row[f"{key}_ci"]
    return f"{100 * row[key]:.1f} [{100 * low:.1f}, {100 * high:.1f}]"


def _num(row: dict, key: str, digits: int) -> str:
    value = row.get(key)
    if value is None:
        return "-"
    interval = row.get(f"{key}_ci")
    if not interval or interval[0] is None:
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} [{interval[0]:.{digits}f}, {interval[1]:.{digits}f}]"


def side_by_side(rows: list[dict], ours: dict[str, str], extra: list[str]) -> list[str]:
    """Table 2's rows, each followed by ours; then our policies the paper has no row for."""
    lines = [
        "| Navigation strategy | Source | Episodes | Success (%) | Collision (%) | Near-misses / episode"
        " | Transit time (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, (success, collision, near_misses, transit) in PAPER_TABLE2.items():
        lines.append(f"| {name} | paper | 1000 | {success} | {collision} | {near_misses} | {transit} |")
        policy = ours.get(name)
        row = find(rows, policy) if policy else None
        lines.append(_our_line(policy or "-", row))
    for policy in extra:
        lines.append(_our_line(policy, find(rows, policy)))
    return lines


def _our_line(policy: str, row: dict | None) -> str:
    if row is None:
        return f"| {policy} | ours | not evaluated | | | | |"
    return (
        f"| {policy} | ours | {row['episodes']} | {_pct(row, 'success_rate')} | {_pct(row, 'collision_rate')}"
        f" | {_num(row, 'near_misses_per_episode', 2)} | {_num(row, 'transit_time_s', 1)} |"
    )


def bar_checks(rows: list[dict], near_miss: str, others: list[str]) -> list[str]:
    """Issue 12's bar, one line per check, each ending in pass or fail (or 'not evaluated')."""
    row = find(rows, near_miss)
    if row is None:
        return [f"- {near_miss}: not evaluated at high density, nominal, mixed people"]
    lines = [
        _check(f"success {100 * row['success_rate']:.1f}% >= {BAR_SUCCESS}%", 100 * row["success_rate"] >= BAR_SUCCESS),
        _check(
            f"collisions {100 * row['collision_rate']:.1f}% <= {BAR_COLLISION}%",
            100 * row["collision_rate"] <= BAR_COLLISION,
        ),
        _check(
            f"near-misses {row['near_misses_per_episode']:.2f} per episode <= {BAR_NEAR_MISSES}",
            row["near_misses_per_episode"] <= BAR_NEAR_MISSES,
        ),
    ]
    for other in others:
        theirs = find(rows, other)
        if theirs is None:
            lines.append(f"- intervals clear of {other}: not evaluated")
            continue
        for key, label in (("collision_rate", "collision rate"), ("near_misses_per_episode", "near-miss rate")):
            ours_high, theirs_low = row[f"{key}_ci"][1], theirs[f"{key}_ci"][0]
            lines.append(
                _check(
                    f"{label} interval clear of {other}'s: upper {ours_high:.3f} < their lower {theirs_low:.3f}",
                    ours_high < theirs_low,
                )
            )
    return lines


def _check(text: str, passed: bool) -> str:
    return f"- {text}: **{'pass' if passed else 'fail'}**"


def transfer(rows: list[dict], policies: list[str]) -> list[str]:
    """Success at high density, nominal against reality_gap, per policy, and the change in points."""
    lines = [
        "| Policy | Success nominal (%) | Success reality_gap (%) | Change (points) | Collision reality_gap (%) |",
        "|---|---|---|---|---|",
    ]
    for policy in policies:
        nominal, gap = find(rows, policy), find(rows, policy, "reality_gap")
        if nominal is None or gap is None:
            lines.append(
                f"| {policy} | {'-' if nominal is None else _pct(nominal, 'success_rate')} | not evaluated | | |"
            )
            continue
        change = 100 * (gap["success_rate"] - nominal["success_rate"])
        lines.append(
            f"| {policy} | {_pct(nominal, 'success_rate')} | {_pct(gap, 'success_rate')} | {change:+.1f}"
            f" | {_pct(gap, 'collision_rate')} |"
        )
    return lines


def paired_differences(folders: list[Path], near_miss: str) -> list[str]:
    """Per-episode differences near_miss - other at high density, nominal, mixed people, on shared episodes."""
    records_of: dict[str, list[dict]] = {}
    for folder in folders:
        path = folder / EPISODES_FILE
        if not path.is_file():
            raise UserError(f"--paired {folder}: no {EPISODES_FILE} there")
        for record in read_episodes(path):
            key = (record["density"], record["randomization_preset"], record.get("people_behaviour", "oblivious"))
            if key == ("high", "nominal", "mixed"):
                records_of.setdefault(record["policy"], []).append(record)
    ours = records_of.get(near_miss)
    if not ours:
        raise UserError(f"--paired: no high-density nominal episodes of {near_miss} in the folders")
    lines = [
        f"| {near_miss} minus | Paired episodes | Success (points) | Collision (points) | Near-misses / episode |",
        "|---|---|---|---|---|",
    ]
    for other, theirs in sorted(records_of.items()):
        if other == near_miss:
            continue
        pairs = paired_episodes(ours, theirs)
        if not pairs:
            continue
        success, collision = (
            mean_difference([100 * (float(a["outcome"] == kind) - float(b["outcome"] == kind)) for a, b in pairs])
            for kind in ("success", "collision")
        )
        near_misses = mean_difference([float(a["near_misses"]) - float(b["near_misses"]) for a, b in pairs])
        cells = []
        for difference, digits in ((success, 1), (collision, 1), (near_misses, 2)):
            low, high = difference["ci"]
            cells.append(f"{difference['mean']:+.{digits}f} [{low:+.{digits}f}, {high:+.{digits}f}]")
        lines.append(f"| {other} | {len(pairs)} | {' | '.join(cells)} |")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", type=Path, nargs="+", help="evaluation folders or summary.json files")
    parser.add_argument("--out", type=output_file, required=True, help="the Markdown file to write")
    parser.add_argument("--near-miss", default="near_miss", help="our policy in the paper's proposed row")
    parser.add_argument("--dwa", default="dwa")
    parser.add_argument("--ddpg", default="ddpg_binary", help="our policy in the paper's binary-reward DRL row")
    parser.add_argument("--binary", nargs="*", default=["binary"], help="further binary baselines for the bar")
    parser.add_argument("--extra", nargs="*", default=["binary", "reward_shaped", "near_miss_gae"])
    parser.add_argument("--paired", type=Path, nargs="*", default=[], help="evaluation folders with episodes.jsonl")
    args = parser.parse_args()
    try:
        rows = load_rows(args.folders)
        ours = {
            "Standard DWA Planner": args.dwa,
            "Baseline DRL (Binary Reward)": args.ddpg,
            "Near-Miss Driven DRL (Proposed)": args.near_miss,
        }
        policies = [args.near_miss, *args.extra, args.ddpg, args.dwa]
        text = "\n".join(
            [
                "# Our benchmark beside the paper's Table 2",
                "",
                "High density, nominal randomization, the default people mix, the seed-0 evaluation set",
                "(layouts from seed 1,000,000). Ours with 95% intervals (Wilson for rates, bootstrap for",
                "means). The paper's transit times are in its own, larger, Gazebo warehouse.",
                "",
                *side_by_side(rows, ours, [p for p in args.extra if p not in ours.values()]),
                "",
                "## Issue 12's bar for the near-miss policy",
                "",
                *bar_checks(rows, args.near_miss, [args.dwa, args.ddpg, *args.binary]),
                "",
                "## Transfer: success at high density, nominal against reality_gap",
                "",
                *transfer(rows, policies),
                "",
            ]
        )
        if args.paired:
            text += "\n".join(
                [
                    "",
                    "## Paired differences on the same episodes (high density, nominal, mixed people)",
                    "",
                    "Mean per-episode difference with a 95% bootstrap interval; positive success and negative",
                    "collisions or near-misses: the near-miss policy did better on the same episodes.",
                    "",
                    *paired_differences(args.paired, args.near_miss),
                    "",
                ]
            )
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    write_text_atomic(args.out, text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
