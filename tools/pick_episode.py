"""Print the number of the first episode of an evaluation with a given outcome, to render or view it.

Reads ``DIR/episodes.jsonl`` (``warehouse-mj eval --out DIR``) and prints the lowest episode number
whose outcome (and density, seed and policy, when given) matches, on stdout alone, so a shell can
take it: ``K=$(python tools/pick_episode.py demo/eval/dwa --outcome collision --density high)``.
The same seed, density and number name the same episode in ``render`` and ``view``; ``make demo``
renders the shipped policy on an episode where DWA collided.

No matching episode is one ``error: ...`` line and exit code 1; with ``--fallback K`` it is a
``note: ...`` line on stderr and K is printed instead (exit 0), so a demo goes on. Bad input (no
episodes file) is exit code 2.

    .venv/bin/python tools/pick_episode.py DIR --outcome collision [--density high] [--seed 0] [--fallback 0]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from warehouse_mj.densities import DENSITY_NAMES
from warehouse_mj.errors import UserError
from warehouse_mj.evaluation.metrics import OUTCOMES
from warehouse_mj.evaluation.runner import EPISODES_FILE, read_episodes


def first_episode(
    records: Sequence[dict],
    outcome: str,
    density: str | None = None,
    seed: int | None = None,
    policy: str | None = None,
) -> dict | None:
    """The matching record with the lowest (seed, episode), or None."""
    found = [
        r
        for r in records
        if r["outcome"] == outcome
        and (density is None or r["density"] == density)
        and (seed is None or r.get("seed") == seed)
        and (policy is None or r["policy"] == policy)
    ]
    return min(found, key=lambda r: (r.get("seed", 0), r["episode"])) if found else None


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, metavar="DIR", help="an evaluation folder (warehouse-mj eval --out)")
    parser.add_argument("--outcome", required=True, choices=OUTCOMES)
    parser.add_argument("--density", choices=DENSITY_NAMES)
    parser.add_argument("--seed", type=int)
    parser.add_argument("--policy", help="the policy's name in the table (dwa, or the file's stem)")
    parser.add_argument("--fallback", type=int, metavar="K", help="print K, with a note, when no episode matches")
    args = parser.parse_args(argv)
    try:
        path = args.folder / EPISODES_FILE
        if not path.is_file():
            raise UserError(f"no {EPISODES_FILE} in {args.folder} (made by warehouse-mj eval --out)")
        record = first_episode(read_episodes(path), args.outcome, args.density, args.seed, args.policy)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if record is None:
        where = " ".join(f"{k} {v}" for k, v in (("density", args.density), ("seed", args.seed)) if v is not None)
        what = f"no {args.outcome} episode{' at ' + where if where else ''} in {path}"
        if args.fallback is None:
            print(f"error: {what}", file=sys.stderr)
            return 1
        print(f"note: {what}; using episode {args.fallback}", file=sys.stderr)
        print(args.fallback)
        return 0
    print(record["episode"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
