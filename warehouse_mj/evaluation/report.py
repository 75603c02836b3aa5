"""Reports of an evaluation: summary.json, table.md (laid out like the paper's Table 2) and plots/.

Everything here is computed from episodes.jsonl records, so a report can be rebuilt from the
episodes at any time and several runs can be merged (``--compare``). When runs of one policy
differ only by randomization preset, the table adds the change of each metric against the
run with the ``nominal`` preset: the reality-gap view.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from warehouse_mj.evaluation.metrics import summarize
from warehouse_mj.fileio import write_bytes_atomic, write_text_atomic

SUMMARY_FILE = "summary.json"
TABLE_FILE = "table.md"
PLOTS_DIR = "plots"


def _pct(value: float | None, ci: list[float] | None) -> str:
    if value is None:
        return "-"
    return f"{100 * value:.1f} [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]"


def _num(value: float | None, ci: list[float] | None, digits: int = 2) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}f} [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"


def table_markdown(rows: list[dict]) -> str:
    """The comparison table, one block per density, percentages with 95% intervals."""
    lines = [
        "# Evaluation",
        "",
        "Success, collision and timeout rates in % with 95% Wilson intervals; near-misses per episode and",
        "mean transit time of successful episodes with 95% bootstrap intervals. A near-miss is ground-truth",
        "clearance (robot footprint to obstacle surface) below 0.3 m without a collision, once per entry.",
        "",
    ]
    densities = list(dict.fromkeys(r["density"] for r in rows))
    for density in densities:
        block = [r for r in rows if r["density"] == density]
        lines += [
            f"## Density: {density}",
            "",
            "| Navigation strategy | Randomization | Episodes | Success rate (%) | Collision rate (%) "
            "| Timeout rate (%) | Near-miss rate (per episode) | Average transit time (s) |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in block:
            lines.append(
                f"| {r['policy']} | {r['randomization']} | {r['episodes']} "
                f"| {_pct(r['success_rate'], r['success_rate_ci'])} "
                f"| {_pct(r['collision_rate'], r['collision_rate_ci'])} "
                f"| {_pct(r['timeout_rate'], r['timeout_rate_ci'])} "
                f"| {_num(r['near_misses_per_episode'], r['near_misses_per_episode_ci'])} "
                f"| {_num(r['transit_time_s'], r['transit_time_s_ci'], 1)} |"
            )
        lines.append("")
    gaps = reality_gap(rows)
    if gaps:
        lines += [
            "## Reality gap: change against the nominal randomization",
            "",
            "| Navigation strategy | Density | Randomization | Success (pp) | Collision (pp) | Near-misses per episode "
            "| Transit time (s) |",
            "|---|---|---|---|---|---|---|",
        ]
        for g in gaps:
            transit = "-" if g["transit_time_s"] is None else f"{g['transit_time_s']:+.1f}"
            lines.append(
                f"| {g['policy']} | {g['density']} | {g['randomization']} | {100 * g['success_rate']:+.1f} "
                f"| {100 * g['collision_rate']:+.1f} | {g['near_misses_per_episode']:+.2f} | {transit} |"
            )
        lines.append("")
    return "\n".join(lines)


def reality_gap(rows: list[dict]) -> list[dict]:
    """For each policy and density with a nominal run, each other run's change against it."""
    nominal = {(r["policy"], r["density"]): r for r in rows if r["randomization"] == "nominal"}
    out = []
    for r in rows:
        base = nominal.get((r["policy"], r["density"]))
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
                "success_rate": r["success_rate"] - base["success_rate"],
                "collision_rate": r["collision_rate"] - base["collision_rate"],
                "near_misses_per_episode": r["near_misses_per_episode"] - base["near_misses_per_episode"],
                "transit_time_s": transit,
            }
        )
    return out


def write_report(records: list[dict], out_dir: Path) -> list[dict]:
    """Write summary.json, table.md and plots/ for these records; returns the summary rows."""
    out_dir = Path(out_dir)
    rows = summarize(records)
    summary = {"rows": rows, "reality_gap": reality_gap(rows)}
    write_text_atomic(out_dir / SUMMARY_FILE, json.dumps(summary, indent=1) + "\n")
    write_text_atomic(out_dir / TABLE_FILE, table_markdown(rows))
    write_plots(records, rows, out_dir / PLOTS_DIR)
    return rows


# ----- plots ------------------------------------------------------------------------------------
def write_plots(records: list[dict], rows: list[dict], plots_dir: Path) -> None:
    """Rates against density (with intervals) and one trajectory heatmap per policy on a shared layout."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plots_dir.mkdir(parents=True, exist_ok=True)
    labels = list(dict.fromkeys((r["policy"], r["randomization"]) for r in rows))
    order = {"none": 0, "low": 1, "medium": 2, "high": 3}
    densities = sorted({r["density"] for r in rows}, key=lambda d: order.get(d, 9))
    for metric, title, scale in (
        ("success_rate", "Success rate (%)", 100.0),
        ("collision_rate", "Collision rate (%)", 100.0),
        ("near_misses_per_episode", "Near-misses per episode", 1.0),
    ):
        fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
        for policy, randomization in labels:
            mine = {r["density"]: r for r in rows if r["policy"] == policy and r["randomization"] == randomization}
            xs = [d for d in densities if d in mine]
            ys = np.array([mine[d][metric] * scale for d in xs])
            ci = np.array([mine[d][f"{metric}_ci"] for d in xs]) * scale
            ax.errorbar(
                xs,
                ys,
                yerr=np.clip([ys - ci[:, 0], ci[:, 1] - ys], 0.0, None),
                marker="o",
                capsize=4,
                label=f"{policy} ({randomization})",
            )
        ax.set_xlabel("obstacle density")
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        _save(fig, plots_dir / f"{metric}_vs_density.png")
        plt.close(fig)
    _heatmaps(records, labels, plots_dir, plt)


def _heatmaps(records: list[dict], labels: list[tuple[str, str]], plots_dir: Path, plt) -> None:
    """Trajectory density of every policy on the layout and density shared by the most episodes."""
    from warehouse_mj.layout import PRESETS, generate_layout
    from warehouse_mj.layout.mapimage import map_extent_m, render_map

    keys: dict[tuple[int, str, str], set] = {}
    for r in records:
        keys.setdefault((r["layout_seed"], r["layout_preset"], r["density"]), set()).add(
            (r["policy"], r["randomization_preset"])
        )
    if not keys:
        return
    (seed, preset, density), _ = max(keys.items(), key=lambda kv: (len(kv[1]), kv[0][2] == "high"))
    layout = generate_layout(PRESETS[preset], seed, preset=preset)
    background = render_map(layout)[:, :, ::-1]
    xmin, ymin, xmax, ymax = layout.bounds_m
    for policy, randomization in labels:
        points = [
            np.asarray(r["trajectory"])[:, 1:3]
            for r in records
            if r["layout_seed"] == seed
            and r["density"] == density
            and r["policy"] == policy
            and r["randomization_preset"] == randomization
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
        ax.set_title(
            f"{policy} ({randomization}): {len(points)} episodes, layout {seed}, density {density}", fontsize=9
        )
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        fig.tight_layout()
        _save(fig, plots_dir / f"heatmap_{policy}_{randomization}.png")
        plt.close(fig)


def _save(fig, path: Path) -> None:
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    write_bytes_atomic(path, buffer.getvalue())
