"""Clearance to people against transit time, one point per evaluation folder: the operator presets' trade-off.

Issue 12 trains the near-miss policy with the ``default``, ``day_shift`` and ``night_shift``
operator presets (``warehouse_mj/presets/nearmiss/``): a preset that keeps the robot farther from
people should cost transit time, and this plot shows how much. Each EVAL_DIR is one evaluation
(``warehouse-mj eval --out EVAL_DIR``); its point is the mean least clearance to people (y, m)
against the mean transit time of its successful episodes (x, s), both with the 95% bootstrap
intervals of the evaluation's summary (``evaluation.metrics.summarize``), at one density.

The tool reads only what the folders hold: whichever near-miss preset each evaluation counted its
events with (the same one for all, or each policy its own), the label names it, from the records'
``near_miss_preset``. A clearance is at most the distance sensors' 5 m cutoff ("at least 5 m"), and
episodes without people do not count in its mean (see ``summarize``).

    .venv/bin/python tools/operator_tradeoff.py EVAL_DIR [EVAL_DIR ...] --out PATH.png [--density high]
        [--labels A,B,C]

Every point after the first also carries ``paired``: its per-episode differences from the first
folder on the episodes both ran (the same seeded episode set), each a mean with a 95% bootstrap
interval: transit time on the episodes both finished, least clearance to people where both
recorded one, and collisions. Paired, a preset's effect is measured on the same episodes rather
than read off two overlapping intervals.

Writes PATH.png and PATH.json (the points) atomically, and prints one JSON line per point.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from warehouse_mj.cli.argtypes import output_file
from warehouse_mj.errors import UserError
from warehouse_mj.evaluation.metrics import mean_difference, near_miss_preset_of, paired_episodes, summarize
from warehouse_mj.evaluation.report import pyplot, save_png
from warehouse_mj.evaluation.runner import EPISODES_FILE, read_episodes
from warehouse_mj.fileio import write_text_atomic


def folder_records(folder: Path) -> list[dict]:
    """The episode records of one evaluation folder; one-line UserError for a missing or empty one."""
    if not folder.is_dir():
        raise UserError(f"{folder} is not an evaluation folder (no such folder)")
    records = read_episodes(folder / EPISODES_FILE)
    if not records:
        raise UserError(f"{folder} holds no episodes ({EPISODES_FILE} missing or empty)")
    return records


def tradeoff_point(folder: Path, records: list[dict], density: str | None) -> dict:
    """One folder's point: its summary row at ``density`` (the folder's only density by default)."""
    densities = sorted({r["density"] for r in records})
    if density is None:
        if len(densities) > 1:
            raise UserError(f"{folder} holds densities {', '.join(densities)}: choose one with --density")
        density = densities[0]
    mine = [r for r in records if r["density"] == density]
    if not mine:
        raise UserError(f"{folder} holds no episodes at density {density} (it has {', '.join(densities)})")
    rows = summarize(mine)
    if len(rows) > 1:
        runs = "; ".join(f"{r['policy']} {r['randomization']} {r['people']}" for r in rows)
        raise UserError(f"{folder} holds {len(rows)} runs at density {density} ({runs}): one point is one run")
    (row,) = rows
    if row["transit_time_s"] is None:
        raise UserError(f"{folder}: no successful episode at density {density}, so no transit time")
    if row["mean_min_person_clearance_m"] is None:
        raise UserError(f"{folder}: no episode at density {density} recorded a clearance to people")
    presets = sorted({near_miss_preset_of(r) for r in mine})
    return {
        "folder": str(folder),
        "label": f"{row['policy']} (near-miss {'+'.join(presets)})",
        "policy": row["policy"],
        "near_miss_preset": "+".join(presets),
        "randomization": row["randomization"],
        "people": row["people"],
        "density": density,
        "episodes": row["episodes"],
        "successes": sum(r["outcome"] == "success" for r in mine),
        "transit_time_s": row["transit_time_s"],
        "transit_time_s_ci": row["transit_time_s_ci"],
        "mean_min_person_clearance_m": row["mean_min_person_clearance_m"],
        "mean_min_person_clearance_m_ci": row["mean_min_person_clearance_m_ci"],
        "min_person_clearance_episodes": row["min_person_clearance_episodes"],
    }


def paired_differences(records: list[dict], baseline: list[dict], density: str) -> dict:
    """Per-episode differences ``records`` minus ``baseline`` at ``density``, on the episodes both ran."""
    pairs = paired_episodes(
        (r for r in records if r["density"] == density), (r for r in baseline if r["density"] == density)
    )
    if not pairs:
        raise UserError(f"no episode at density {density} is shared with the first folder, so nothing to pair")
    finished = [(a, b) for a, b in pairs if a["outcome"] == b["outcome"] == "success"]
    cleared = [
        (a, b) for a, b in pairs if None not in (a.get("min_person_clearance_m"), b.get("min_person_clearance_m"))
    ]
    return {
        "episodes": len(pairs),
        "transit_time_s": mean_difference([a["time_s"] - b["time_s"] for a, b in finished]),
        "min_person_clearance_m": mean_difference(
            [a["min_person_clearance_m"] - b["min_person_clearance_m"] for a, b in cleared]
        ),
        "collision_rate": mean_difference(
            [float(a["outcome"] == "collision") - float(b["outcome"] == "collision") for a, b in pairs]
        ),
    }


def plot(points: list[dict], path: Path) -> None:
    """Clearance to people (y) against transit time (x), each point with both intervals, named in the legend."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=100)
    for point in points:
        x, (x_low, x_high) = point["transit_time_s"], point["transit_time_s_ci"]
        y, (y_low, y_high) = point["mean_min_person_clearance_m"], point["mean_min_person_clearance_m_ci"]
        ax.errorbar(
            [x],
            [y],
            xerr=[[max(x - x_low, 0.0)], [max(x_high - x, 0.0)]],
            yerr=[[max(y - y_low, 0.0)], [max(y_high - y, 0.0)]],
            marker="o",
            capsize=4,
            label=point["label"],
        )
    densities = sorted({p["density"] for p in points})
    ax.set_xlabel("mean transit time of successful episodes (s)")
    ax.set_ylabel("mean minimum clearance to people (m)")
    ax.set_title(
        f"Clearance to people against transit time, density {', '.join(densities)} (95% intervals)", fontsize=9
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, path)
    plt.close(fig)


def _labels(text: str | None, count: int) -> list[str] | None:
    if text is None:
        return None
    labels = [label.strip() for label in text.split(",")]
    if len(labels) != count or not all(labels):
        raise UserError(f"--labels needs {count} non-empty comma-separated labels, one per EVAL_DIR, got {text!r}")
    return labels


def run(folders: list[Path], out: Path, density: str | None, labels: str | None) -> list[dict]:
    """The points of ``folders``, plotted to ``out`` and written beside it as JSON; returns them."""
    if out.suffix.lower() != ".png":
        raise UserError(f"--out must name a .png file, got {out}")
    names = _labels(labels, len(folders))
    records = [folder_records(folder) for folder in folders]
    points = [tradeoff_point(folder, mine, density) for folder, mine in zip(folders, records, strict=True)]
    for point, mine in zip(points[1:], records[1:], strict=True):
        point["paired"] = {"against": points[0]["folder"], **paired_differences(mine, records[0], point["density"])}
    if names is not None:
        for point, name in zip(points, names, strict=True):
            point["label"] = name
    plot(points, out)
    write_text_atomic(out.with_suffix(".json"), json.dumps({"points": points}, indent=1) + "\n")
    return points


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", type=Path, nargs="+", metavar="EVAL_DIR", help="evaluation folders, one point each")
    parser.add_argument(
        "--out", type=output_file, required=True, help="the plot (.png); the points go beside it as .json"
    )
    parser.add_argument("--density", help="the density to plot (default: the folders' only one)")
    parser.add_argument("--labels", help="comma-separated point labels, one per EVAL_DIR (default: policy and preset)")
    args = parser.parse_args()
    try:
        points = run(args.folders, args.out, args.density, args.labels)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for point in points:
        print(json.dumps(point))
    return 0


if __name__ == "__main__":
    sys.exit(main())
