"""Metrics of an evaluation: per-episode figures from trajectories, rates and means with 95% intervals.

Rates (success, collision, timeout) get Wilson score intervals, which stay inside [0, 1] and
behave at 0% and 100%; means (near-misses per episode, transit time of successful episodes, the
least clearance to people) get percentile bootstrap intervals from a fixed-seed resampling, so
the same episodes always give the same interval. Both come from scipy.stats rather than being
written here: the Wilson interval from ``binomtest(...).proportion_ci``, the bootstrap from
``bootstrap``. The percentile method keeps the intervals the hand-written version gave (same
generator, same resample indices); BCa would move them and warns on degenerate samples.

A summary row is one (policy, randomization, people behaviour, density). Its headline collision
rate counts every contact; the row also splits the collisions by what was hit (person, AGV,
debris, static) and by whether the robot was moving, from the attribution the environment
records with each collision. Records written before that attribution, or before the people
behaviour was recorded, still count: as kind "unknown", and as people "oblivious" (the only
behaviour there was then).

The mean least clearance to people is over the episodes that had people and recorded it: an
episode without people (None) and a record written before the figure existed (no key) are left
out, and the row says how many episodes the mean is of. Each episode's figure is at most the
distance sensors' cutoff (5 m), which means "at least 5 m", so a mean over episodes that never
came that close to anybody understates how far away the people stayed.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from scipy import stats

from warehouse_mj.densities import DENSITY_NAMES, PEOPLE_BEHAVIOURS
from warehouse_mj.interface import COLLISION_KINDS, UNKNOWN_COLLISION_KIND
from warehouse_mj.nearmiss import NearMissConfig, NearMissEvents

CONFIDENCE_LEVEL = 0.95
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 20261213

# what an evaluation record's outcome can be (a fault is recorded as a timeout)
OUTCOMES = ("success", "collision", "timeout")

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


def episode_key(record: dict) -> tuple[int, int, int]:
    """The seeded episode a record ran: (layout seed, evaluation seed, episode index)."""
    return (record["layout_seed"], record["seed"], record["episode"])


def paired_episodes(ours: Iterable[dict], theirs: Iterable[dict]) -> list[tuple[dict, dict]]:
    """The records of the episodes both evaluations ran, matched one to one, in episode order.

    Two policies on the same seeded episode meet the same layout, start, goal and traffic, so a
    per-episode difference cancels the episode's difficulty: its interval is tighter than two
    separate intervals compared by eye.
    """
    mine = {episode_key(record): record for record in ours}
    other = {episode_key(record): record for record in theirs}
    return [(mine[key], other[key]) for key in sorted(set(mine) & set(other))]


def mean_difference(differences: Sequence[float]) -> dict | None:
    """The mean of paired differences with its 95% bootstrap interval and count; None without any."""
    if not differences:
        return None
    low, high = bootstrap_interval(differences)
    return {"mean": float(np.mean(differences)), "ci": [low, high], "episodes": len(differences)}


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


# ----- what a record says about its people and its collision ------------------------------------
# The behaviours (default mix first: the others are compared against it) and what a collision can
# be attributed to come from their one definition (densities.py, interface.py); a record without
# attribution (written before collisions were attributed) has kind UNKNOWN_COLLISION_KIND.
# Records written before the people could notice the robot had everybody oblivious.
PEOPLE_BEHAVIOUR_OF_OLD_RECORDS = "oblivious"
# Records written before `eval --near-miss` counted their events with the default settings.
NEAR_MISS_PRESET_OF_OLD_RECORDS = "default"


def randomization_of(record: dict) -> str:
    """The record's randomization preset; records older than the presets ran nominal."""
    return record.get("randomization_preset", "nominal")


def near_miss_preset_of(record: dict) -> str:
    """The near-miss preset the record's events were counted with; records older than the choice used the default."""
    return record.get("near_miss_preset", NEAR_MISS_PRESET_OF_OLD_RECORDS)


def people_behaviour_of(record: dict) -> str:
    """How the record's people reacted to the robot; old records lacking the key had everybody oblivious."""
    return record.get("people_behaviour", PEOPLE_BEHAVIOUR_OF_OLD_RECORDS)


def min_person_clearance_of(record: dict) -> float | None:
    """The episode's least clearance to people (m); None without people or in records older than the figure."""
    value = record.get("min_person_clearance_m")
    return None if value is None else float(value)


def collision_attribution(record: dict) -> dict | None:
    """The record's collision details (what was hit, speeds, who moved), None without a collision or details."""
    if record["outcome"] != "collision":
        return None
    details = record.get("collision")
    return details if isinstance(details, dict) else None


def collision_kind(record: dict) -> str | None:
    """What the robot hit: one of COLLISION_KINDS, "unknown" without attribution, None without a collision."""
    if record["outcome"] != "collision":
        return None
    details = collision_attribution(record)
    kind = None if details is None else details.get("with")
    return kind if kind in COLLISION_KINDS else UNKNOWN_COLLISION_KIND


def _rate_entry(count: int, episodes: int) -> dict:
    return {"count": count, "rate": count / episodes, "rate_ci": list(wilson_interval(count, episodes))}


def _mean_if_all(group: Sequence[dict], key: str) -> float | None:
    """The mean of ``key`` over the group's records, None unless every record has it."""
    values = [r.get(key) for r in group]
    return float(np.mean(values)) if values and all(v is not None for v in values) else None


def _median_or_none(values: list[float]) -> float | None:
    return float(np.median(values)) if values else None


def collision_split(group: Sequence[dict]) -> dict:
    """The collisions of one group of episodes split by what was hit and by whether the robot moved.

    Every rate is of all episodes in the group, so the kinds add up to the headline collision
    rate, which keeps every contact (comparable with other benchmarks). "unknown" appears only
    when some collision lacks attribution (records written before it existed) or names a kind
    this version does not know. Collisions without attribution count in neither the moving nor
    the standing rate, as whether the robot moved is not known: moving + standing can then fall
    short of the headline rate. "Standing" is the environment's judgement (the robot stayed below
    the standing speed for the time before contact that the environment's config sets), so the
    other came to a robot at rest. The medians are over attributed collisions, None without any.
    """
    episodes = len(group)
    kinds = [kind for kind in (collision_kind(r) for r in group) if kind is not None]
    kind_names = list(COLLISION_KINDS)
    if UNKNOWN_COLLISION_KIND in kinds:
        kind_names.append(UNKNOWN_COLLISION_KIND)
    attributed = [details for details in (collision_attribution(r) for r in group) if details is not None]
    standing = sum(d.get("robot_standing") is True for d in attributed)
    moving = sum(d.get("robot_standing") is False for d in attributed)
    closing_mps = [float(d["closing_speed_mps"]) for d in attributed if d.get("closing_speed_mps") is not None]
    robot_mps = [float(d["robot_speed_mps"]) for d in attributed if d.get("robot_speed_mps") is not None]
    return {
        "collisions_by_kind": {name: _rate_entry(kinds.count(name), episodes) for name in kind_names},
        "moving_collision_rate": moving / episodes,
        "moving_collision_rate_ci": list(wilson_interval(moving, episodes)),
        "standing_collision_rate": standing / episodes,
        "standing_collision_rate_ci": list(wilson_interval(standing, episodes)),
        "median_closing_speed_mps": _median_or_none(closing_mps),
        "median_robot_speed_at_collision_mps": _median_or_none(robot_mps),
    }


# The bins of the report's collision table, by how long the collider was in view before contact.
VIEW_BINS: tuple[str, ...] = ("in view >= 1 s", "0.3-1 s", "< 0.3 s", "never in view")


def view_bin(visibility: dict | None) -> str | None:
    """Which ``VIEW_BINS`` entry a collision's visibility falls in (None when it was not measured)."""
    if not visibility:
        return None
    if not visibility.get("ever_in_view"):
        return VIEW_BINS[3]
    seconds = float(visibility.get("in_view_s") or 0.0)
    if seconds >= 1.0 - 1e-9:
        return VIEW_BINS[0]
    if seconds >= 0.3 - 1e-9:
        return VIEW_BINS[1]
    return VIEW_BINS[2]


def near_miss_split(group: Sequence[dict]) -> dict:
    """Near-misses per episode by what was nearest at the visit's least clearance, and spawn visits per episode.

    A spawn visit is the event zone already on at the episode's first step (the robot was put
    there): it is not a near-miss. Both are None for records written before they were recorded.
    """
    split = [r.get("near_misses_by_kind") for r in group]
    by_kind = None
    if split and all(s is not None for s in split):
        by_kind = {k: float(np.mean([s.get(k, 0) for s in split])) for k in COLLISION_KINDS}
    return {"near_misses_by_kind_per_episode": by_kind, "spawn_visits_per_episode": _mean_if_all(group, "spawn_visits")}


def collision_visibility_split(group: Sequence[dict]) -> dict:
    """The collisions with people, AGVs and debris by how long the collider was in the lidar's view before contact.

    Per kind: the collisions whose line of sight was measured (``visibility.collision_visibility``),
    their counts in each ``VIEW_BINS`` bin, the median time in view (s) and the share that braking
    at first sight would have avoided (of the measured collisions of the kind; one never seen
    counts as not avoidable). Kinds without a measured collision are left out.
    """
    out: dict[str, dict] = {}
    for kind in ("person", "agv", "debris"):
        measured = [
            d["visibility"]
            for d in (collision_attribution(r) for r in group)
            if d is not None and d.get("with") == kind and d.get("visibility")
        ]
        if not measured:
            continue
        bins = [view_bin(v) for v in measured]
        avoidable = sum(v.get("avoidable_by_braking") is True for v in measured)
        out[kind] = {
            "collisions": len(measured),
            "bins": {name: bins.count(name) for name in VIEW_BINS},
            "median_in_view_s": float(np.median([v["in_view_s"] for v in measured])),
            "avoidable_by_braking": avoidable,
            "avoidable_share": avoidable / len(measured),
        }
    return {"collision_visibility": out}


def summarize(records: Iterable[dict]) -> list[dict]:
    """One row per (policy, randomization, people, density) with rates, means and their 95% intervals.

    People behaviours are rows of their own: attentive people react to the robot and oblivious ones
    do not, so pooling them would blur what each behaviour gives. Besides the headline rates each
    row splits the collisions by what was hit and whether the robot moved (``collision_split``);
    collisions of records without attribution count in the headline rate and as kind "unknown",
    but in neither the moving nor the standing rate. ``mean_min_person_clearance_m`` is over the
    ``min_person_clearance_episodes`` episodes that recorded a clearance to people (None if none did).
    ``field_cut_share`` is the mean share of an episode's steps in which a protective field capped
    the command, ``field_brake_share`` of those in which it capped it below the robot's speed
    (None for a policy without a field).
    """
    groups: dict[tuple[str, str, str, str], list[dict]] = {}
    for record in records:
        key = (record["policy"], randomization_of(record), people_behaviour_of(record), record["density"])
        groups.setdefault(key, []).append(record)
    rows = []
    for (policy, randomization, people, density), group in sorted(groups.items(), key=_row_order):
        # Episode order, not the order the workers finished in: the seeded bootstrap resamples by
        # position, so an unsorted group gave intervals that moved in the last digit between runs.
        group = sorted(group, key=lambda r: (r.get("seed", 0), r.get("episode", 0)))
        n = len(group)
        counts = {o: sum(r["outcome"] == o for r in group) for o in OUTCOMES}
        near = [r["near_misses"] for r in group]
        transit = [r["time_s"] for r in group if r["outcome"] == "success"]
        person_clearance = [c for c in (min_person_clearance_of(r) for r in group) if c is not None]
        row = {
            "policy": policy,
            "randomization": randomization,
            "people": people,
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
            "mean_min_person_clearance_m": float(np.mean(person_clearance)) if person_clearance else None,
            "mean_min_person_clearance_m_ci": list(bootstrap_interval(person_clearance)) if person_clearance else None,
            "min_person_clearance_episodes": len(person_clearance),
            "smoothness_mean_abs_yaw_accel_radps2": float(
                np.mean([r["smoothness_mean_abs_yaw_accel_radps2"] for r in group])
            ),
            "faults": sum(bool(r.get("fault")) for r in group),
            "field_cut_share": _mean_if_all(group, "field_cut_share"),
            "field_brake_share": _mean_if_all(group, "field_brake_share"),
            **collision_split(group),
            **near_miss_split(group),
            **collision_visibility_split(group),
        }
        rows.append(row)
    return rows


_DENSITY_ORDER = {name: rank for rank, name in enumerate(DENSITY_NAMES)}
_PEOPLE_ORDER = {name: rank for rank, name in enumerate(PEOPLE_BEHAVIOURS)}


def density_rank(density: str) -> int:
    """Where a density is listed: sparsest first, unknown names last."""
    return _DENSITY_ORDER.get(density, len(_DENSITY_ORDER))


def _row_order(item: tuple[tuple[str, str, str, str], list[dict]]) -> tuple:
    (policy, randomization, people, density), _ = item
    return (
        policy,
        randomization != "nominal",
        randomization,
        _PEOPLE_ORDER.get(people, len(_PEOPLE_ORDER)),
        people,
        density_rank(density),
        density,
    )
