"""Issue 23's term-group table: each policy's success / collision / timeout under every group of the gap.

``tools/reality_gap_terms.py --write-presets DIR`` writes one randomization preset per group of
terms (nominal with that group at ``reality_gap``'s range); ``warehouse-mj eval --randomization
DIR/gap_GROUP.yaml --seed 0 ... --out ROOT/gap_GROUP`` runs each on the seed-0 set. This reads
those evaluation folders, so nothing in the table is typed: for each ``--policy NAME ROOT``, the
first row of ``ROOT/COLUMN/summary.json`` for every column (``nominal``, ``gap_GROUP`` ...,
``reality_gap``), as ``success / collision / timeout`` in %, ``-`` where that folder has no
finished evaluation. Every folder must hold the same number of episodes, or the cells would not
compare: a mismatch is refused.

    .venv/bin/python tools/term_group_table.py --policy anchored runs/i23/eval/anchored \
        --policy dwa runs/i23/eval/dwa [--groups drive_latency drive ...] [--out results/issue23/terms.md]

Bad input is one line and exit 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from reality_gap_terms import GROUPS

from warehouse_mj.errors import UserError
from warehouse_mj.fileio import read_json, write_text_atomic

SUMMARY_FILE = "summary.json"


def cell(folder: Path) -> tuple[str, int] | None:
    """``success / collision / timeout`` (%) of a finished evaluation folder and its episodes; None if absent."""
    path = folder / SUMMARY_FILE
    if not path.is_file():
        return None
    rows = read_json(path, "an evaluation summary").get("rows")
    if not isinstance(rows, list) or not rows:
        raise UserError(f"{path}: no rows")
    row = rows[0]
    try:
        figures = [100.0 * float(row[k]) for k in ("success_rate", "collision_rate", "timeout_rate")]
        return " / ".join(f"{v:.1f}" for v in figures), int(row["episodes"])
    except (KeyError, TypeError, ValueError):
        raise UserError(f"{path}: not an evaluation summary (no success, collision and timeout rates)") from None


def table(policies: list[tuple[str, Path]], columns: list[str]) -> str:
    """The Markdown table, one row a policy, one column an evaluation folder name."""
    lines = ["| policy | " + " | ".join(columns) + " |", "|---" * (len(columns) + 1) + "|"]
    episodes: set[int] = set()
    for name, root in policies:
        if not root.is_dir():
            raise UserError(f"--policy {name}: {root} is not a folder")
        cells = []
        for column in columns:
            found = cell(root / column)
            if found is None:
                cells.append("-")
                continue
            cells.append(found[0])
            episodes.add(found[1])
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    if len(episodes) > 1:
        counts = sorted(episodes)
        raise UserError(f"the folders hold different numbers of episodes ({counts}): the cells would not compare")
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", nargs=2, action="append", metavar=("NAME", "ROOT"), required=True)
    parser.add_argument(
        "--groups", nargs="*", default=list(GROUPS), help="term groups, in column order (none: nominal and the gap)"
    )
    parser.add_argument("--out", type=Path, help="write the table here (atomically) as well as printing it")
    args = parser.parse_args()
    try:
        unknown = [g for g in args.groups if g not in GROUPS]
        if unknown:
            raise UserError(f"--groups: unknown group {unknown[0]!r}; known: {', '.join(GROUPS)}")
        columns = ["nominal", *(f"gap_{g}" for g in args.groups), "reality_gap"]
        text = table([(name, Path(root)) for name, root in args.policy], columns)
        print(text, end="")
        if args.out is not None:
            write_text_atomic(args.out, text)
    except (UserError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
