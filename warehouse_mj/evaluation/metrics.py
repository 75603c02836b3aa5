"""Metrics of an evaluation: per-episode figures from trajectories, rates and means with 95% intervals.

Rates (success, collision, timeout) get Wilson score intervals, which stay inside [0, 1] and
behave at 0% and 100%; means (near-misses per episode, transit time of successful episodes)
get percentile bootstrap intervals from a fixed-seed resampling, so the same episodes always
give the same interval. Both come from scipy.stats rather than being written here: the Wilson
interval from ``binomtest(...).proportion_ci``, the bootstrap from ``bootstrap``. The percentile
method keeps the intervals the hand-written version gave (same generator, same resample
indices); BCa would move them and warns on degenerate samples.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from scipy import stats

from warehouse_mj.densities import DENSITY_NAMES
from warehouse_mj.nearmiss import NearMissConfig, NearMissEvents

CONFIDENCE_LEVEL = 0.95
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 20261213

# columns of a trajectory row
TRAJECTORY_COLUMNS = ("t", "x", "y", "yaw", "v", "w", "clearance")


def wilson_interval(successes: int, trials: int) -> tuple[float, float]:
    """95% Wilson score interval of a proportion; (0, 1) when there are no trials (nothing is known)."""
    if trials <= 0:
        return 0.0, 1.0
    interval = stats.binomtest(successes, trials).proportion_ci(confidence_level=CONFIDENCE_LEVEL, method="wilson")
    return float(interval.low), float(interval.high)


def bootstrap_interval(values: Sequence[float], resamples: int = BOOTSTRAP_RESAMPLES) -> tuple[float, float] | None:
    """95% percentile bootstrap interval of the mean; None without values.

    One value, or all values equal, give the point interval directly: every resample has the same
    mean, and scipy would otherwise warn about a degenerate distribution.
    """
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        return None
    if data.size == 1 or np.all(data == data[0]):
        return float(data[0]), float(data[0])
    result = stats.bootstrap(
        (data,),
        np.mean,
        n_resamples=resamples,
        confidence_level=CONFIDENCE_LEVEL,
        method="percentile",
        vectorized=True,
        rng=np.random.default_rng(BOOTSTRAP_SEED),
    )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def near_miss_entries(clearance_m: Sequence[float], collided: Sequence[bool], config: NearMissConfig) -> int:
    """Near-miss events of one clearance series: entries below the threshold that end without collision."""
    events = NearMissEvents(1, config)
    for clearance, hit in zip(clearance_m, collided, strict=True):
        events.update(np.array([clearance]), np.array([hit]))
    events.finish(np.array([0]))
    return int(events.counts[0])


def path_length_m(xy: np.ndarray) -> float:
    """Length of a (T, 2) path."""
    xy = np.asarray(xy, dtype=float)
    if len(xy) < 2:
        return 0.0
    step = np.diff(xy, axis=0)
    return float(np.sum(np.hypot(step[:, 0], step[:, 1])))


def mean_abs_yaw_accel_radps2(yaw_rate_radps: Sequence[float], dt_s: float) -> float:
    """Smoothness: the mean absolute angular acceleration of a yaw-rate series (lower is smoother)."""
    w = np.asarray(yaw_rate_radps, dtype=float)
    if len(w) < 2:
        return 0.0
    return float(np.mean(np.abs(np.diff(w))) / dt_s)


def heading_oscillations(yaw_rate_radps: Sequence[float], threshold_radps: float = 0.1) -> int:
    """Smoothness: sign changes of the yaw rate between turns larger than the threshold."""
    w = np.asarray(yaw_rate_radps, dtype=float)
    turning = w[np.abs(w) > threshold_radps]
    if len(turning) < 2:
        return 0
    return int(np.count_nonzero(np.diff(np.sign(turning)) != 0))


def summarize(records: Iterable[dict]) -> list[dict]:
    """One row per (policy, randomization, density) with rates, means and their 95% intervals."""
    groups: dict[tuple[str, str, str], list[dict]] = {}
    for record in records:
        key = (record["policy"], record.get("randomization_preset", "nominal"), record["density"])
        groups.setdefault(key, []).append(record)
    rows = []
    for (policy, randomization, density), group in sorted(groups.items(), key=_row_order):
        # Episode order, not the order the workers finished in: the seeded bootstrap resamples by
        # position, so an unsorted group gave intervals that moved in the last digit between runs.
        group = sorted(group, key=lambda r: (r.get("seed", 0), r.get("episode", 0)))
        n = len(group)
        counts = {o: sum(r["outcome"] == o for r in group) for o in ("success", "collision", "timeout")}
        near = [r["near_misses"] for r in group]
        transit = [r["time_s"] for r in group if r["outcome"] == "success"]
        row = {
            "policy": policy,
            "randomization": randomization,
            "density": density,
            "episodes": n,
            "success_rate": counts["success"] / n,
            "success_rate_ci": list(wilson_interval(counts["success"], n)),
            "collision_rate": counts["collision"] / n,
            "collision_rate_ci": list(wilson_interval(counts["collision"], n)),
            "timeout_rate": counts["timeout"] / n,
            "timeout_rate_ci": list(wilson_interval(counts["timeout"], n)),
            "near_misses_per_episode": float(np.mean(near)),
            "near_misses_per_episode_ci": list(bootstrap_interval(near)),
            "transit_time_s": float(np.mean(transit)) if transit else None,
            "transit_time_s_ci": list(bootstrap_interval(transit)) if transit else None,
            "min_clearance_m": float(np.mean([r["min_clearance_m"] for r in group])),
            "smoothness_mean_abs_yaw_accel_radps2": float(
                np.mean([r["smoothness_mean_abs_yaw_accel_radps2"] for r in group])
            ),
            "faults": sum(bool(r.get("fault")) for r in group),
        }
        rows.append(row)
    return rows


_DENSITY_ORDER = {name: rank for rank, name in enumerate(DENSITY_NAMES)}


def _row_order(item: tuple[tuple[str, str, str], list[dict]]) -> tuple:
    (policy, randomization, density), _ = item
    return policy, randomization != "nominal", randomization, _DENSITY_ORDER.get(density, 9), density
