r"""The spread over training seeds: each seed's evaluation row, and the mean, spread and range per preset.

Issue 12 trains ``near_miss`` and ``binary`` at seeds 0, 1 and 2 and asks for the spread at high
density. Give the evaluation folders (``warehouse-mj eval --out``) of every seed's chosen policy;
each policy's run is found from the ``policy_spec`` its records carry (``RUN/best.onnx``,
``RUN/policy.onnx`` or a checkpoint), and the run's ``settings.json`` says its preset and seed, so
the grouping never leans on folder names. The checkpoint column reads ``RUN/selection.json``
(``tools/select_checkpoint.py``) for a ``best.onnx``.

    .venv/bin/python tools/seed_spread.py runs/final/near_miss/nominal runs/final/seeds/*/ \\
        --density high --out results/seed_spread.md

Writes the Markdown file and a ``.json`` beside it, atomically; bad input is one line and exit 2.
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path
from typing import Any

from warehouse_mj.errors import UserError
from warehouse_mj.evaluation.runner import EPISODES_FILE, read_episodes
from warehouse_mj.fileio import read_json, run_report_tool

FIGURES = (  # summary key, column title, percent?
    ("success_rate", "success %", True),
    ("collision_rate", "collision %", True),
    ("near_misses_per_episode", "near-misses / ep", False),
)


def seed_row(folder: Path, density: str, randomization: str, people: str) -> dict[str, Any]:
    """One evaluation folder's row at ``density``, with the preset, seed and checkpoint of its run."""
    records = read_episodes(folder / EPISODES_FILE)
    if not records:
        raise UserError(f"{folder}: no {EPISODES_FILE} (is it an evaluation folder?)")
    specs = {r.get("policy_spec") for r in records}
    if len(specs) != 1 or not isinstance(next(iter(specs)), str):
        raise UserError(f"{folder}: its records do not name one policy file")
    policy = Path(next(iter(specs)))
    if policy.suffix not in (".onnx", ".pt"):
        raise UserError(f"{folder}: its policy {str(policy)!r} is not a trained run's file")
    run = policy.parent
    settings = read_json(run / "settings.json", "training run settings (settings.json) beside the policy")
    if not isinstance(settings, dict) or "preset" not in settings or "seed" not in settings:
        raise UserError(f"{run / 'settings.json'}: not a training run's settings")
    checkpoint = policy.name
    if policy.name == "best.onnx" and (run / "selection.json").is_file():
        checkpoint = str(read_json(run / "selection.json", "checkpoint selection").get("best", policy.name))
    rows = read_json(folder / "summary.json", "evaluation summary (summary.json)")
    found = [
        row
        for row in (rows.get("rows", []) if isinstance(rows, dict) else [])
        if (row.get("density"), row.get("randomization"), row.get("people")) == (density, randomization, people)
    ]
    if len(found) != 1:
        raise UserError(f"{folder}: no single {density} / {randomization} / {people} row in summary.json")
    return {
        "preset": settings["preset"],
        "seed": int(settings["seed"]),
        "run": str(run),
        "checkpoint": checkpoint,
        "episodes": found[0]["episodes"],
        **{key: found[0][key] for key, _, _ in FIGURES},
        **{f"{key}_ci": found[0][f"{key}_ci"] for key, _, _ in FIGURES},
    }


def spread(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per preset: the seeds, and per figure the mean, sample standard deviation and range over them."""
    presets: dict[str, dict[str, Any]] = {}
    for preset in sorted({r["preset"] for r in rows}):
        mine = sorted((r for r in rows if r["preset"] == preset), key=lambda r: r["seed"])
        seeds = [r["seed"] for r in mine]
        if len(set(seeds)) != len(seeds):
            raise UserError(f"preset {preset}: seed {statistics.mode(seeds)} is given twice")
        figures = {}
        for key, _, _ in FIGURES:
            values = [r[key] for r in mine]
            figures[key] = {
                "mean": statistics.fmean(values),
                "sd": statistics.stdev(values) if len(values) > 1 else None,
                "min": min(values),
                "max": max(values),
            }
        presets[preset] = {"seeds": seeds, "figures": figures}
    return presets


def _cell(value: float, percent: bool) -> str:
    return f"{100 * value:.1f}" if percent else f"{value:.2f}"


def markdown(rows: list[dict[str, Any]], presets: dict[str, dict[str, Any]], density: str) -> str:
    """The per-seed table and the per-preset spread, as Markdown."""
    head = "| preset | seed | checkpoint | episodes | " + " | ".join(t for _, t, _ in FIGURES) + " |"
    lines = [
        f"# Spread over training seeds ({density} density, seed-0 evaluation set)",
        "",
        "Each seed's policy is its run's checkpoint chosen on the training layouts; intervals are 95%",
        "(Wilson for rates, bootstrap for means) over that seed's episodes. The spread rows give the",
        "mean over seeds, the sample standard deviation and the range: what a retrained policy may land at.",
        "",
        head,
        "|" + "---|" * (4 + len(FIGURES)),
    ]
    for r in sorted(rows, key=lambda r: (r["preset"], r["seed"])):
        cells = [f"{_cell(r[k], p)} [{_cell(r[f'{k}_ci'][0], p)}, {_cell(r[f'{k}_ci'][1], p)}]" for k, _, p in FIGURES]
        lines.append(
            f"| {r['preset']} | {r['seed']} | {r['checkpoint']} | {r['episodes']} | " + " | ".join(cells) + " |"
        )
    lines += ["", "| preset | seeds | " + " | ".join(f"{t}: mean ± sd (range)" for _, t, _ in FIGURES) + " |"]
    lines.append("|" + "---|" * (2 + len(FIGURES)))
    for preset, facts in presets.items():
        cells = []
        for key, _, percent in FIGURES:
            f = facts["figures"][key]
            sd = "n/a" if f["sd"] is None else _cell(f["sd"], percent)
            cells.append(f"{_cell(f['mean'], percent)} ± {sd} ({_cell(f['min'], percent)}-{_cell(f['max'], percent)})")
        lines.append(f"| {preset} | {', '.join(map(str, facts['seeds']))} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", type=Path, nargs="+", help="evaluation folders, one per seed's policy")
    parser.add_argument("--density", default="high")
    parser.add_argument("--randomization", default="nominal")
    parser.add_argument("--people", default="mixed")
    parser.add_argument("--out", type=Path, required=True, help="the Markdown file (a .json is written beside it)")
    args = parser.parse_args(argv)

    def build() -> tuple[str, dict[str, Any]]:
        rows = [seed_row(folder, args.density, args.randomization, args.people) for folder in args.folders]
        presets = spread(rows)
        document = {"density": args.density, "randomization": args.randomization, "people": args.people}
        return markdown(rows, presets, args.density), {**document, "seeds": rows, "spread": presets}

    return run_report_tool(args.out, build)


if __name__ == "__main__":
    raise SystemExit(main())
