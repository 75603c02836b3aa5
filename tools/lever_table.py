r"""The levers tried toward a bar: each training run's checkpoint sweep against a reference run's.

Issue 12 asks, if the near-miss policy falls short of its bar, for what was tried (lambda
schedule, MSD settings, network, budget, people mix). Each lever is one training run whose preset
differs from the reference preset in one block, its checkpoints measured on the **training
layouts** by ``tools/select_checkpoint.py``; the evaluation set stays untouched until a lever wins.
This tool tabulates those runs from what their folders hold, so nothing in the table is typed:

- what the lever changed: every setting of ``RUN/settings.json`` that differs from the reference
  run's (dotted keys; the description, preset name and budget are left out: the budget has its own
  column, the iterations the run trained, from ``progress.jsonl``);
- the best checkpoint of ``RUN/selection.json`` (the selection's rule) with its success,
  collision and near-miss figures, and its success against the reference's best, in points;
- the plateau: the median success over the checkpoints measured from ``--plateau-from``
  iterations on, since one best-of-many pick on 200 episodes flatters by a few points;
- the last checkpoint's success, the logged training minutes, the median env-steps/s, and the
  commits of ``RUN/run_info.json``.

Every run must have been swept on the reference's harness (the same episodes), or the comparison
means nothing: a different harness is refused.

    .venv/bin/python tools/lever_table.py runs/issue12/near_miss runs/issue12/near_miss_net256 ... \
        --out results/levers.md

Writes the Markdown file and a ``.json`` beside it, atomically; bad input is one line and exit 2.
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from warehouse_mj.errors import UserError
from warehouse_mj.fileio import read_json, run_report_tool
from warehouse_mj_train.runlog import PROGRESS_FILE, read_progress, read_run_info

# settings that name or describe a run, or set its budget (its own column), not what it learns with
NOT_A_LEVER = ("description", "preset", "iterations")
# what the table reads of every measured checkpoint in selection.json
CHECKPOINT_FIGURES = ("checkpoint", "iterations", "success_rate", "near_misses_per_episode")


def flatten(settings: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested settings as dotted keys (``ppo.desired_kl``); lists stay values."""
    flat: dict[str, Any] = {}
    for key, value in settings.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def _setting(flat: Mapping[str, Any], key: str) -> str:
    return json.dumps(flat[key]) if key in flat else "default"


def changes_against(settings: Mapping[str, Any], reference: Mapping[str, Any]) -> list[str]:
    """Each setting that differs from the reference's, as ``key: reference -> this``.

    A key one side lacks reads "default": the run took the code's default for it.
    """
    mine = {k: v for k, v in flatten(settings).items() if k not in NOT_A_LEVER}
    theirs = {k: v for k, v in flatten(reference).items() if k not in NOT_A_LEVER}
    return [
        f"{key}: {_setting(theirs, key)} -> {_setting(mine, key)}"
        for key in sorted(set(mine) | set(theirs))
        if mine.get(key, ...) != theirs.get(key, ...)
    ]


def _progress(run: Path) -> list[dict[str, Any]]:
    """The run's training log (``runlog.read_progress``: whole lines only); one-line error if it is empty."""
    rows = read_progress(run / PROGRESS_FILE)
    if not rows or not isinstance(rows[-1].get("iteration"), int | float):
        raise UserError(f"{run / PROGRESS_FILE}: no training log there (or an empty one)")
    return rows


def _commits(run: Path) -> list[str]:
    """The commit of each training stretch, from ``RUN/run_info.json`` (none for older runs)."""
    stretches = [s for s in read_run_info(run)["stretches"] if isinstance(s, dict)]
    return [str(s.get("sha", "unknown"))[:7] + ("-dirty" if s.get("dirty") else "") for s in stretches]


def lever_row(run: Path, plateau_from: int) -> dict[str, Any]:
    """One run's facts: settings, training log, commits and its checkpoint sweep's best, plateau and last."""
    settings = read_json(run / "settings.json", "training run settings (settings.json)")
    selection = read_json(run / "selection.json", "checkpoint sweep (selection.json, tools/select_checkpoint.py)")
    if not isinstance(settings, dict) or not isinstance(selection, dict):
        raise UserError(f"{run}: settings.json and selection.json must each hold a JSON object")
    checkpoints = selection.get("checkpoints") or []
    for checkpoint in checkpoints:
        missing = [k for k in CHECKPOINT_FIGURES if not isinstance(checkpoint, dict) or k not in checkpoint]
        if missing:
            raise UserError(f"{run / 'selection.json'}: a measured checkpoint lacks {', '.join(missing)}")
    checkpoints = sorted(checkpoints, key=lambda c: c["iterations"])
    best = [c for c in checkpoints if c.get("checkpoint") == selection.get("best")]
    if not best:
        raise UserError(f"{run / 'selection.json'}: its best checkpoint is not among its measured ones")
    plateau = [c["success_rate"] for c in checkpoints if c["iterations"] >= plateau_from]
    progress = _progress(run)
    speeds = [r["perf/env_steps_per_s"] for r in progress if r.get("perf/env_steps_per_s")]
    return {
        "run": str(run),
        "description": settings.get("description", ""),
        "settings": settings,
        "harness": selection.get("harness"),
        "iterations_trained": int(progress[-1]["iteration"]),
        "iterations_budget": settings.get("iterations"),
        "training_minutes": progress[-1].get("minutes"),
        "median_env_steps_per_s": statistics.median(speeds) if speeds else None,
        "commits": _commits(run),
        "best": best[0],
        "plateau_success_rate": statistics.median(plateau) if plateau else None,
        "plateau_checkpoints": len(plateau),
        "last": checkpoints[-1],
    }


def lever_table(reference: Path, runs: list[Path], plateau_from: int) -> list[dict[str, Any]]:
    """The reference's row first, then each run's, with its changes and its best against the reference's."""
    rows = [lever_row(run, plateau_from) for run in [reference, *runs]]
    base = rows[0]
    for row in rows:
        if row["harness"] != base["harness"]:
            raise UserError(
                f"{row['run']}: its checkpoints were measured on other episodes than {base['run']}'s "
                "(selection.json harness differs), so they cannot be compared"
            )
        row["changes"] = changes_against(row["settings"], base["settings"])
        row["best_success_vs_reference_points"] = 100 * (row["best"]["success_rate"] - base["best"]["success_rate"])
    return rows


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f}"


def markdown(rows: list[dict[str, Any]], plateau_from: int) -> str:
    """The table of levers as Markdown, the reference first."""
    harness = rows[0]["harness"] or {}
    lines = [
        "# Levers toward the bar, on the training layouts",
        "",
        f"Every run's checkpoints measured by `tools/select_checkpoint.py` on the same "
        f"{harness.get('episodes', '?')} episodes (layouts {harness.get('layout_seeds', '?')}, environment seed "
        f"{harness.get('seed', '?')}, {harness.get('density', '?')} density, {harness.get('randomization', '?')} "
        f"randomization, {harness.get('people', '?')} people); the evaluation set was not used. Plateau: the "
        f"median success over the checkpoints measured from iteration {plateau_from} on.",
        "",
        "| run | changed against the reference | iterations | best checkpoint | success % | collision % "
        "| near-misses / ep | best vs reference (points) | plateau success % (checkpoints) | last checkpoint % "
        "| training min (logged) | env-steps/s | commits |",
        "|" + "---|" * 13,
    ]
    for index, row in enumerate(rows):
        best, last = row["best"], row["last"]
        same_budget = row["iterations_budget"] == rows[0]["iterations_budget"]
        unchanged = "no setting (the commits differ)" if same_budget else "the budget only"
        changes = "; ".join(f"`{c}`" for c in row["changes"]) or unchanged
        changed = "the reference" if index == 0 else changes
        budget = row["iterations_budget"]
        iterations = f"{row['iterations_trained']}" + (
            f" of {budget}" if budget is not None and budget != row["iterations_trained"] else ""
        )
        speed, minutes = row["median_env_steps_per_s"], row["training_minutes"]
        versus = "-" if index == 0 else f"{row['best_success_vs_reference_points']:+.1f}"
        cells = [
            f"`{Path(row['run']).name}`",
            changed,
            iterations,
            str(best["iterations"]),
            _pct(best["success_rate"]),
            _pct(best.get("collision_rate")),
            f"{best['near_misses_per_episode']:.2f}",
            versus,
            f"{_pct(row['plateau_success_rate'])} ({row['plateau_checkpoints']})",
            f"{_pct(last['success_rate'])} (at {last['iterations']})",
            "-" if minutes is None else f"{minutes:.1f}",
            "-" if speed is None else f"{speed:,.0f}",
            ", ".join(row["commits"]) or "not recorded",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("reference", type=Path, help="the reference training run (the preset the levers change)")
    parser.add_argument("runs", type=Path, nargs="+", help="training runs, one lever each")
    parser.add_argument("--plateau-from", type=int, default=400, help="first iteration in the plateau median")
    parser.add_argument("--out", type=Path, required=True, help="the Markdown file (a .json is written beside it)")
    args = parser.parse_args(argv)

    def build() -> tuple[str, dict[str, Any]]:
        if args.plateau_from < 0:
            raise UserError(f"--plateau-from must be a non-negative iteration, got {args.plateau_from}")
        rows = lever_table(args.reference, args.runs, args.plateau_from)
        kept = [{k: v for k, v in row.items() if k != "settings"} for row in rows]
        document = {"plateau_from": args.plateau_from, "reference": str(args.reference), "runs": kept}
        return markdown(rows, args.plateau_from), document

    return run_report_tool(args.out, build)


if __name__ == "__main__":
    raise SystemExit(main())
