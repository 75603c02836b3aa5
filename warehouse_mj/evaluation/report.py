"""Reports of an evaluation: summary.json, table.md (laid out like the paper's Table 2) and plots/.

Everything here is computed from episodes.jsonl records, so a report can be rebuilt from the
episodes at any time and several runs can be merged (``--compare``). Rows are per policy,
randomization preset, people behaviour and density. Besides the headline table, table.md splits
the collisions by what the robot hit and whether it was moving. When runs of one policy differ
only by randomization preset, the table adds the change of each metric against the run with the
``nominal`` preset: the reality-gap view; when they differ only by people behaviour, the change
against the default ``mixed`` people: the people view.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from warehouse_mj.densities import DEFAULT_PEOPLE_BEHAVIOUR
from warehouse_mj.evaluation.metrics import (
    VIEW_BINS,
    density_rank,
    people_behaviour_of,
    randomization_of,
    summarize,
)
from warehouse_mj.fileio import write_bytes_atomic, write_text_atomic
from warehouse_mj.interface import COLLISION_KINDS, UNKNOWN_COLLISION_KIND

SUMMARY_FILE = "summary.json"
TABLE_FILE = "table.md"
PLOTS_DIR = "plots"
COLLISIONS_BY_KIND_PLOT = "collisions_by_kind.png"

# Column titles of the collision kinds in table.md and the plot legend.
_KIND_TITLES = {"person": "Person", "agv": "AGV", "debris": "Debris", "static": "Static", "unknown": "Unknown"}


def _pct(value: float | None, ci: list[float] | None) -> str:
    if value is None:
        return "-"
    return f"{100 * value:.1f} [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]"


def _num(value: float | None, ci: list[float] | None, digits: int = 2) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}f} [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"


def _person_clearance(row: dict) -> str:
    """The mean least clearance to people with its interval, and the episodes it is of when not all of them."""
    text = _num(row["mean_min_person_clearance_m"], row["mean_min_person_clearance_m_ci"])
    used = row["min_person_clearance_episodes"]
    return text if used in (0, row["episodes"]) else f"{text} (of {used})"


def _has_unknown_collisions(rows: list[dict]) -> bool:
    return any(UNKNOWN_COLLISION_KIND in r["collisions_by_kind"] for r in rows)


def table_markdown(rows: list[dict]) -> str:
    """The comparison table, one block per density, percentages with 95% intervals, then the collision split.

    After the headline blocks come the collisions by what was hit, then the reality gap and the
    people view when the rows allow them.
    """
    lines = [
        "# Evaluation",
        "",
        "Success, collision and timeout rates in % with 95% Wilson intervals; near-misses per episode and",
        "mean transit time of successful episodes with 95% bootstrap intervals. A near-miss is ground-truth",
        "clearance (robot footprint to obstacle surface) below 0.3 m without a collision, once per entry.",
        "People: how the simulated people react to the robot (mixed, attentive or oblivious); runs recorded",
        "before the choice existed had everybody oblivious.",
        "Min clearance to people: each episode's least ground-truth distance from the robot to a person",
        "(distance sensors, at most 5 m: 5 means at least 5 m), averaged with a 95% bootstrap interval over",
        "the episodes with people; (of K) when only K episodes of the row recorded it; - without any.",
        "",
    ]
    densities = list(dict.fromkeys(r["density"] for r in rows))
    for density in densities:
        block = [r for r in rows if r["density"] == density]
        lines += [
            f"## Density: {density}",
            "",
            "| Navigation strategy | Randomization | People | Episodes | Success rate (%) | Collision rate (%) "
            "| Timeout rate (%) | Near-miss rate (per episode) | Average transit time (s) "
            "| Min clearance to people (m) |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in block:
            lines.append(
                f"| {r['policy']} | {r['randomization']} | {r['people']} | {r['episodes']} "
                f"| {_pct(r['success_rate'], r['success_rate_ci'])} "
                f"| {_pct(r['collision_rate'], r['collision_rate_ci'])} "
                f"| {_pct(r['timeout_rate'], r['timeout_rate_ci'])} "
                f"| {_num(r['near_misses_per_episode'], r['near_misses_per_episode_ci'])} "
                f"| {_num(r['transit_time_s'], r['transit_time_s_ci'], 1)} "
                f"| {_person_clearance(r)} |"
            )
        lines.append("")
    lines += _collision_split_markdown(rows)
    lines += _collision_visibility_markdown(rows)
    lines += _near_miss_split_markdown(rows)
    gaps = reality_gap(rows)
    if gaps:
        lines += [
            "## Reality gap: change against the nominal randomization",
            "",
            "| Navigation strategy | Density | Randomization | People | Success (pp) | Collision (pp) "
            "| Near-misses per episode | Transit time (s) |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for g in gaps:
            transit = "-" if g["transit_time_s"] is None else f"{g['transit_time_s']:+.1f}"
            lines.append(
                f"| {g['policy']} | {g['density']} | {g['randomization']} | {g['people']} "
                f"| {100 * g['success_rate']:+.1f} | {100 * g['collision_rate']:+.1f} "
                f"| {g['near_misses_per_episode']:+.2f} | {transit} |"
            )
        lines.append("")
    effects = people_effect(rows)
    if effects:
        lines += [
            f"## People: change against the default mix ({DEFAULT_PEOPLE_BEHAVIOUR})",
            "",
            "Each people behaviour against the run with the default mix of the same strategy, randomization",
            "and density, in percentage points; the moving-collision change is left out (-) where either run",
            "has collisions recorded without attribution.",
            "",
            "| Navigation strategy | Randomization | Density | People | Success (pp) | Collision (pp) "
            "| Moving collision (pp) | Near-misses per episode |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for e in effects:
            moving = "-" if e["moving_collision_rate"] is None else f"{100 * e['moving_collision_rate']:+.1f}"
            lines.append(
                f"| {e['policy']} | {e['randomization']} | {e['density']} | {e['people']} "
                f"| {100 * e['success_rate']:+.1f} | {100 * e['collision_rate']:+.1f} | {moving} "
                f"| {e['near_misses_per_episode']:+.2f} |"
            )
        lines.append("")
    return "\n".join(lines)


def _collision_split_markdown(rows: list[dict]) -> list[str]:
    """The "Collisions by what was hit" section: one line per row, in % of all its episodes."""
    kinds = [*COLLISION_KINDS, UNKNOWN_COLLISION_KIND] if _has_unknown_collisions(rows) else list(COLLISION_KINDS)
    lines = [
        "## Collisions by what was hit",
        "",
        "Every contact counts in the headline collision rate; this table splits it by what the robot",
        "touched and whether it was moving, each in % of all episodes of the row (the kinds add up to",
        "Collisions). Robot standing: the robot was below the standing speed (0.1 m/s) when the contact's",
        "control period began, stopped for long or just braked; robot moving: every other attributed",
        "collision; both with 95% Wilson intervals.",
        "Median closing speed: over the attributed collisions.",
    ]
    if UNKNOWN_COLLISION_KIND in kinds:
        lines.append(
            "Unknown: collisions recorded before they were attributed; they count in neither moving nor standing"
            " (- where no collision of the row was attributed)."
        )
    lines += [
        "",
        "| Navigation strategy | Randomization | People | Density | Collisions (%) | "
        + " | ".join(f"{_KIND_TITLES[k]} (%)" for k in kinds)
        + " | Robot moving (%) | Robot standing (%) | Median closing speed (m/s) |",
        "|" + "---|" * (4 + 1 + len(kinds) + 3),
    ]
    for r in rows:
        by_kind = r["collisions_by_kind"]
        shares = " | ".join(f"{100 * by_kind[k]['rate']:.1f}" if k in by_kind else "0.0" for k in kinds)
        closing = r["median_closing_speed_mps"]
        moving = _pct(r["moving_collision_rate"], r["moving_collision_rate_ci"])
        standing = _pct(r["standing_collision_rate"], r["standing_collision_rate_ci"])
        motion_unknown = UNKNOWN_COLLISION_KIND in by_kind and r["moving_collision_rate"] == 0.0
        if motion_unknown and r["standing_collision_rate"] == 0.0:
            moving = standing = "-"  # only unattributed collisions: 0 would claim what is not known
        lines.append(
            f"| {r['policy']} | {r['randomization']} | {r['people']} | {r['density']} "
            f"| {100 * r['collision_rate']:.1f} | {shares} | {moving} | {standing} "
            f"| {'-' if closing is None else f'{closing:.2f}'} |"
        )
    lines.append("")
    return lines


def _collision_visibility_markdown(rows: list[dict]) -> list[str]:
    """The "Why the collisions happened" section: collisions with moving things and debris by time in view."""
    measured = [r for r in rows if r.get("collision_visibility")]
    if not measured:
        return []
    lines = [
        "## Why the collisions happened: how long the collider was in view",
        "",
        "For each collision with a person, an AGV or debris: how long the collider had been continuously in",
        "the lidar's line of sight before contact (rays in the lidar's plane from its origin, against the",
        "static geometry, within its range; other moving things do not occlude), in counts of collisions.",
        "Avoidable by braking: the robot replayed braking straight ahead from first sight (a control period",
        "plus the episode's latencies at the speed then, then its deceleration limit) keeps more than 0.1 m",
        "from the collider's recorded path up to the real contact's time; what the collider would have done",
        "after that is unknown (an AGV keeps to its track), so the share is an upper bound.",
        "",
        "| Navigation strategy | Randomization | People | Density | Hit | Collisions | "
        + " | ".join(VIEW_BINS)
        + " | Median time in view (s) | Avoidable by braking (%) |",
        "|" + "---|" * (6 + len(VIEW_BINS) + 2),
    ]
    for r in measured:
        for kind, v in r["collision_visibility"].items():
            bins = " | ".join(str(v["bins"][name]) for name in VIEW_BINS)
            lines.append(
                f"| {r['policy']} | {r['randomization']} | {r['people']} | {r['density']} | {_KIND_TITLES[kind]} "
                f"| {v['collisions']} | {bins} | {v['median_in_view_s']:.1f} | {100 * v['avoidable_share']:.0f} |"
            )
    lines.append("")
    return lines


def _near_miss_split_markdown(rows: list[dict]) -> list[str]:
    """The "Near-misses by what was nearest" section, with the spawn visits that are not counted."""
    split = [r for r in rows if r.get("near_misses_by_kind_per_episode") is not None]
    if not split:
        return []
    lines = [
        "## Near-misses by what was nearest",
        "",
        "Near-misses per episode by what was nearest at the visit's least clearance. Spawn visits: the",
        "robot started inside the event zone (it was put there); they are not near-misses, and the robot's",
        "next visit after leaving the zone is.",
        "",
        "| Navigation strategy | Randomization | People | Density | Near-misses / ep | "
        + " | ".join(_KIND_TITLES[k] for k in COLLISION_KINDS)
        + " | Spawn visits / ep |",
        "|" + "---|" * (5 + len(COLLISION_KINDS) + 1),
    ]
    for r in split:
        by_kind = r["near_misses_by_kind_per_episode"]
        spawn = r.get("spawn_visits_per_episode")
        lines.append(
            f"| {r['policy']} | {r['randomization']} | {r['people']} | {r['density']} "
            f"| {r['near_misses_per_episode']:.2f} | "
            + " | ".join(f"{by_kind[k]:.2f}" for k in COLLISION_KINDS)
            + f" | {'-' if spawn is None else f'{spawn:.2f}'} |"
        )
    lines.append("")
    return lines


def reality_gap(rows: list[dict]) -> list[dict]:
    """For each policy, people behaviour and density with a nominal run, each other run's change against it.

    People behaviour is part of the match: a gap must come from the randomization alone.
    """
    nominal = {(r["policy"], r["people"], r["density"]): r for r in rows if r["randomization"] == "nominal"}
    out = []
    for r in rows:
        base = nominal.get((r["policy"], r["people"], r["density"]))
        if base is None or r["randomization"] == "nominal":
            continue
        transit = None
        if r["transit_time_s"] is not None and base["transit_time_s"] is not None:
            transit = r["transit_time_s"] - base["transit_time_s"]
        out.append(
            {
                "policy": r["policy"],
                "density": r["density"],
                "randomization": r["randomization"],
                "people": r["people"],
                "success_rate": r["success_rate"] - base["success_rate"],
                "collision_rate": r["collision_rate"] - base["collision_rate"],
                "near_misses_per_episode": r["near_misses_per_episode"] - base["near_misses_per_episode"],
                "transit_time_s": transit,
            }
        )
    return out


def people_effect(rows: list[dict]) -> list[dict]:
    """For each policy, randomization and density with a default-mix run, each other behaviour's change.

    The mirror of ``reality_gap`` for the people: how much of a strategy's figures comes from
    people who react to the robot. The moving-collision change is None when either run has
    collisions without attribution (old records): its moving rate would be short by those.
    """
    default = {
        (r["policy"], r["randomization"], r["density"]): r for r in rows if r["people"] == DEFAULT_PEOPLE_BEHAVIOUR
    }
    out = []
    for r in rows:
        base = default.get((r["policy"], r["randomization"], r["density"]))
        if base is None or r["people"] == DEFAULT_PEOPLE_BEHAVIOUR:
            continue
        moving = None
        if not _has_unknown_collisions([r, base]):
            moving = r["moving_collision_rate"] - base["moving_collision_rate"]
        out.append(
            {
                "policy": r["policy"],
                "randomization": r["randomization"],
                "density": r["density"],
                "people": r["people"],
                "success_rate": r["success_rate"] - base["success_rate"],
                "collision_rate": r["collision_rate"] - base["collision_rate"],
                "moving_collision_rate": moving,
                "near_misses_per_episode": r["near_misses_per_episode"] - base["near_misses_per_episode"],
            }
        )
    return out


def write_report(records: list[dict], out_dir: Path) -> list[dict]:
    """Write summary.json, table.md and plots/ for these records; returns the summary rows."""
    out_dir = Path(out_dir)
    rows = summarize(records)
    summary = {"rows": rows, "reality_gap": reality_gap(rows), "people_effect": people_effect(rows)}
    write_text_atomic(out_dir / SUMMARY_FILE, json.dumps(summary, indent=1) + "\n")
    write_text_atomic(out_dir / TABLE_FILE, table_markdown(rows))
    write_plots(records, rows, out_dir / PLOTS_DIR)
    return rows


# ----- plots ------------------------------------------------------------------------------------
# One run of rows: a policy under one randomization preset with one people behaviour.
Label = tuple[str, str, str]

# Colours of the collision kinds: people stand out, the rest recede.
_KIND_COLOURS = {
    "person": "tab:red",
    "agv": "tab:blue",
    "debris": "tab:olive",
    "static": "tab:gray",
    "unknown": "lightgray",
}


def _label_of(row: dict) -> Label:
    return row["policy"], row["randomization"], row["people"]


def _label_text(label: Label) -> str:
    policy, randomization, people = label
    return f"{policy} ({randomization}, {people})"


def _file_part(name: str) -> str:
    """A name made safe for a file name: anything but letters, digits, dot, dash and underscore becomes a dash."""
    return re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.") or "-"


def write_plots(records: list[dict], rows: list[dict], plots_dir: Path) -> None:
    """Rates against density (with intervals), the collisions by kind, and trajectory heatmaps on a shared layout.

    A line, bar or heatmap is one (policy, randomization, people) run, so runs that differ only by
    how the people react to the robot are told apart.
    """
    plt = pyplot()
    plots_dir.mkdir(parents=True, exist_ok=True)
    labels = list(dict.fromkeys(_label_of(r) for r in rows))
    densities = sorted({r["density"] for r in rows}, key=density_rank)
    for metric, title, scale in (
        ("success_rate", "Success rate (%)", 100.0),
        ("collision_rate", "Collision rate (%)", 100.0),
        ("near_misses_per_episode", "Near-misses per episode", 1.0),
    ):
        fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
        for label in labels:
            mine = {r["density"]: r for r in rows if _label_of(r) == label}
            xs = [d for d in densities if d in mine]
            ys = np.array([mine[d][metric] * scale for d in xs])
            ci = np.array([mine[d][f"{metric}_ci"] for d in xs]) * scale
            ax.errorbar(
                xs,
                ys,
                yerr=np.clip([ys - ci[:, 0], ci[:, 1] - ys], 0.0, None),
                marker="o",
                capsize=4,
                label=_label_text(label),
            )
        ax.set_xlabel("obstacle density")
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        save_png(fig, plots_dir / f"{metric}_vs_density.png")
        plt.close(fig)
    _collisions_by_kind_plot(rows, labels, densities, plots_dir, plt)
    _heatmaps(records, labels, plots_dir, plt)


def _collisions_by_kind_plot(rows: list[dict], labels: list[Label], densities: list[str], plots_dir: Path, plt) -> None:
    """One stacked bar per run and density: the collision rate split by kind, a thin bar beside it the moving share.

    Stacking keeps the headline rate readable as the bar's height while showing what it is made
    of; the thin black bar is the rate with the robot moving, so the rest of the stack's height
    is contact with a standing robot or of unknown motion.
    """
    kinds = [*COLLISION_KINDS, UNKNOWN_COLLISION_KIND] if _has_unknown_collisions(rows) else list(COLLISION_KINDS)
    by_run = {(_label_of(r), r["density"]): r for r in rows}
    bars: list[tuple[float, dict, str]] = []  # x position, row, tick text
    position = 0.0
    for density in densities:
        for label in labels:
            row = by_run.get((label, density))
            if row is not None:
                bars.append((position, row, f"{_label_text(label)}\n{density}"))
                position += 1.0
        position += 0.6  # a gap between densities
    xs = np.array([x for x, _, _ in bars])
    fig, ax = plt.subplots(figsize=(max(7.0, 2.6 + 0.7 * len(bars)), 4.8), dpi=100)
    bottom = np.zeros(len(bars))
    for kind in kinds:
        heights = np.array([100 * row["collisions_by_kind"].get(kind, {"rate": 0.0})["rate"] for _, row, _ in bars])
        ax.bar(xs, heights, width=0.6, bottom=bottom, color=_KIND_COLOURS[kind], label=_KIND_TITLES[kind])
        bottom += heights
    moving = np.array([100 * row["moving_collision_rate"] for _, row, _ in bars])
    ax.bar(xs + 0.38, moving, width=0.12, color="black", label="Robot moving")
    ax.set_xticks(xs, [text for _, _, text in bars], rotation=30, ha="right", fontsize=7)
    ax.set_ylim(0.0, max(1.0, float(bottom.max(initial=0.0))) * 1.1)  # room above the tallest stack
    ax.set_ylabel("collisions (% of episodes)")
    ax.set_title("Collisions by what was hit", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the bars, never over them
    fig.tight_layout()
    save_png(fig, plots_dir / COLLISIONS_BY_KIND_PLOT)
    plt.close(fig)


def _heatmaps(records: list[dict], labels: list[Label], plots_dir: Path, plt) -> None:
    """Trajectory density of every run on the layout and density shared by the most episodes."""
    from warehouse_mj.layout import PRESETS, generate_layout
    from warehouse_mj.layout.mapimage import map_extent_m, render_map

    keys: dict[tuple[int, str, str], set] = {}
    for r in records:
        keys.setdefault((r["layout_seed"], r["layout_preset"], r["density"]), set()).add(
            (r["policy"], randomization_of(r), people_behaviour_of(r))
        )
    if not keys:
        return
    (seed, preset, density), _ = max(keys.items(), key=lambda kv: (len(kv[1]), kv[0][2] == "high"))
    layout = generate_layout(PRESETS[preset], seed, preset=preset)
    background = render_map(layout)[:, :, ::-1]
    xmin, ymin, xmax, ymax = layout.bounds_m
    for label in labels:
        policy, randomization, people = label
        points = [
            np.asarray(r["trajectory"])[:, 1:3]
            for r in records
            if r["layout_seed"] == seed
            and r["density"] == density
            and (r["policy"], randomization_of(r), people_behaviour_of(r)) == label
        ]
        if not points:
            continue
        xy = np.concatenate(points)
        fig, ax = plt.subplots(figsize=(7, 7 * (ymax - ymin) / (xmax - xmin) + 0.6), dpi=110)
        ax.imshow(background, extent=map_extent_m(layout), alpha=0.55)
        hist, _, _ = np.histogram2d(
            xy[:, 0],
            xy[:, 1],
            bins=[int((xmax - xmin) / 0.25), int((ymax - ymin) / 0.25)],
            range=[[xmin, xmax], [ymin, ymax]],
        )
        masked = np.ma.masked_where(hist.T == 0, hist.T)
        ax.imshow(masked, origin="lower", extent=(xmin, xmax, ymin, ymax), cmap="inferno", alpha=0.85)
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_title(f"{_label_text(label)}: {len(points)} episodes, layout {seed}, density {density}", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        fig.tight_layout()
        name = "_".join(_file_part(part) for part in (policy, randomization, people))
        save_png(fig, plots_dir / f"heatmap_{name}.png")
        plt.close(fig)


def pyplot():
    """matplotlib.pyplot on the Agg backend: files only, so plotting needs no display (imported late, as it is slow)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: Path) -> None:
    """Write a figure as PNG atomically, without the Software tag, so its bytes do not follow matplotlib's version."""
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    write_bytes_atomic(path, buffer.getvalue())
