"""Metric code on synthetic data with known answers."""

from __future__ import annotations

import math
import random
import warnings

import numpy as np
import pytest

from warehouse_mj.evaluation.metrics import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    bootstrap_interval,
    heading_oscillations,
    mean_abs_yaw_accel_radps2,
    mean_difference,
    near_miss_entries,
    paired_episodes,
    path_length_m,
    summarize,
    wilson_interval,
)
from warehouse_mj.nearmiss import NearMissConfig


def test_wilson_interval_known_values():
    low, high = wilson_interval(765, 1000)
    assert low == pytest.approx(0.7375, abs=5e-4) and high == pytest.approx(0.7904, abs=5e-4)
    low, high = wilson_interval(0, 50)
    assert low >= 0.0
    assert low == pytest.approx(0.0, abs=1e-12) and high == pytest.approx(0.0713, abs=5e-4)
    low, high = wilson_interval(50, 50)
    assert high == pytest.approx(1.0) and low == pytest.approx(0.9287, abs=5e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_bootstrap_interval_contains_the_mean_and_shrinks_with_data():
    rng = np.random.default_rng(0)
    small = rng.normal(5.0, 2.0, 50)
    large = rng.normal(5.0, 2.0, 2000)
    lo_s, hi_s = bootstrap_interval(small)
    lo_l, hi_l = bootstrap_interval(large)
    assert lo_s < small.mean() < hi_s and lo_l < large.mean() < hi_l
    assert (hi_l - lo_l) < (hi_s - lo_s)
    # close to the normal approximation 1.96 sigma / sqrt(n)
    assert (hi_l - lo_l) / 2 == pytest.approx(1.96 * large.std() / math.sqrt(len(large)), rel=0.15)
    assert bootstrap_interval([]) is None
    assert bootstrap_interval([3.0, 3.0]) == (3.0, 3.0)
    assert bootstrap_interval(small) == bootstrap_interval(small)  # fixed seed: reproducible


def test_bootstrap_interval_edge_cases_need_no_resampling():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # scipy warns on degenerate data; these never reach it
        assert bootstrap_interval([4.2]) == (4.2, 4.2)
        assert bootstrap_interval([3.0] * 50) == (3.0, 3.0)
        assert bootstrap_interval(np.array([], dtype=float)) is None
        assert bootstrap_interval([1.0, 2.0]) is not None


def test_bootstrap_interval_is_the_seeded_percentile_interval():
    """scipy's bootstrap draws the same resamples the hand-written one did, so tables keep their digits."""
    values = np.random.default_rng(3).poisson(2.3, 400).astype(float)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    means = values[rng.integers(0, values.size, size=(BOOTSTRAP_RESAMPLES, values.size))].mean(axis=1)
    expected = np.percentile(means, [2.5, 97.5])
    assert bootstrap_interval(values) == pytest.approx(tuple(expected), abs=1e-12)


def test_near_miss_entries_on_a_scripted_pass():
    cfg = NearMissConfig.load("default")
    clearance = [1.0, 0.5, 0.25, 0.2, 0.28, 0.32, 0.4, 0.25, 0.5, 1.0]
    assert near_miss_entries(clearance, [False] * len(clearance), cfg) == 2
    wobble = [0.5, 0.29, 0.31, 0.29, 0.31, 0.6]  # inside the hysteresis band: one entry
    assert near_miss_entries(wobble, [False] * len(wobble), cfg) == 1
    crash = [0.5, 0.25, 0.1, 0.0]
    assert near_miss_entries(crash, [False, False, False, True], cfg) == 0
    ends_inside = [0.5, 0.2, 0.2]
    assert near_miss_entries(ends_inside, [False] * 3, cfg) == 1


def test_path_length_and_smoothness():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    assert path_length_m(square) == pytest.approx(3.0)
    assert path_length_m(square[:1]) == 0.0
    assert mean_abs_yaw_accel_radps2([0.0, 0.5, 0.0, 0.5], 0.1) == pytest.approx(5.0)
    assert mean_abs_yaw_accel_radps2([0.3] * 10, 0.1) == 0.0
    assert heading_oscillations([0.5, -0.5, 0.5, 0.05, -0.02]) == 2
    assert heading_oscillations([0.5, 0.6, 0.4]) == 0


def _record(policy, density, outcome, time_s=30.0, near=0, randomization="nominal"):
    return {
        "policy": policy,
        "density": density,
        "outcome": outcome,
        "time_s": time_s,
        "near_misses": near,
        "randomization_preset": randomization,
        "min_clearance_m": 0.5,
        "smoothness_mean_abs_yaw_accel_radps2": 1.0,
        "fault": False,
    }


def test_summarize_rates_means_and_intervals():
    records = (
        [_record("dwa", "high", "success", time_s=40.0, near=2)] * 6
        + [_record("dwa", "high", "collision", time_s=10.0, near=1)] * 3
        + [_record("dwa", "high", "timeout", time_s=90.0, near=4)]
        + [_record("dwa", "low", "success", time_s=20.0)] * 4
    )
    rows = summarize(records)
    assert [(r["policy"], r["density"]) for r in rows] == [("dwa", "low"), ("dwa", "high")]
    assert {r["people"] for r in rows} == {"oblivious"}  # records without the key: everybody was oblivious
    high = rows[1]
    assert high["episodes"] == 10
    assert high["success_rate"] == pytest.approx(0.6) and high["collision_rate"] == pytest.approx(0.3)
    assert high["timeout_rate"] == pytest.approx(0.1)
    assert high["near_misses_per_episode"] == pytest.approx((6 * 2 + 3 * 1 + 4) / 10)
    assert high["transit_time_s"] == pytest.approx(40.0)  # successful episodes only
    for key in ("success_rate", "collision_rate", "timeout_rate", "near_misses_per_episode"):
        low, hi = high[f"{key}_ci"]
        assert low <= high[key] <= hi
    assert rows[0]["success_rate"] == 1.0 and rows[0]["timeout_rate_ci"][0] == 0.0


def test_summaries_do_not_depend_on_the_order_episodes_finished_in():
    """Workers append records as they finish; the seeded bootstrap must see them in episode order."""
    rng = np.random.default_rng(5)
    records = []
    for k in range(200):
        record = _record("dwa", "high", "success" if k % 3 else "collision", time_s=float(rng.uniform(10, 30)))
        records.append({**record, "episode": k, "near_misses": int(rng.integers(0, 6))})
    shuffled = list(records)
    random.Random(3).shuffle(shuffled)
    assert summarize(shuffled) == summarize(records)


def test_mean_clearance_to_people_leaves_out_episodes_without_people_and_old_records():
    from warehouse_mj.evaluation.report import table_markdown

    with_people = [0.4, 1.2, 0.8, 2.0]
    records = [
        {**_record("dwa", "high", "success"), "episode": k, "min_person_clearance_m": c}
        for k, c in enumerate(with_people)
    ]
    records.append({**_record("dwa", "high", "success"), "episode": 4, "min_person_clearance_m": None})  # nobody
    records.append({**_record("dwa", "high", "collision"), "episode": 5})  # written before the figure existed
    (row,) = summarize(records)
    assert row["episodes"] == 6 and row["min_person_clearance_episodes"] == 4
    assert row["mean_min_person_clearance_m"] == pytest.approx(np.mean(with_people))
    assert row["mean_min_person_clearance_m_ci"] == list(bootstrap_interval(with_people))
    low, high = row["mean_min_person_clearance_m_ci"]
    assert low < row["mean_min_person_clearance_m"] < high
    table = table_markdown([row])
    assert "| Min clearance to people (m) |" in table
    assert f"| {row['mean_min_person_clearance_m']:.2f} [{low:.2f}, {high:.2f}] (of 4) |" in table


def test_rows_without_any_clearance_to_people_say_none():
    from warehouse_mj.evaluation.report import table_markdown

    old = [{**_record("dwa", "low", "success"), "episode": 0}]  # no key at all
    nobody = [{**_record("dwa", "none", "success"), "episode": 0, "min_person_clearance_m": None}]
    rows = summarize(old + nobody)
    for row in rows:
        assert row["mean_min_person_clearance_m"] is None and row["mean_min_person_clearance_m_ci"] is None
        assert row["min_person_clearance_episodes"] == 0
    assert all(line.endswith("| - |") for line in table_markdown(rows).splitlines() if line.startswith("| dwa |"))


def _episode(layout_seed: int, episode: int, outcome: str) -> dict:
    return {"layout_seed": layout_seed, "seed": 0, "episode": episode, "outcome": outcome}


def test_paired_episodes_match_the_same_seeded_episode_whatever_the_order():
    ours = [_episode(1, 2, "success"), _episode(1, 0, "collision"), _episode(2, 0, "success")]
    theirs = [_episode(2, 0, "collision"), _episode(1, 0, "success"), _episode(3, 0, "success")]
    pairs = paired_episodes(ours, theirs)
    assert [(a["layout_seed"], a["episode"]) for a, _ in pairs] == [(1, 0), (2, 0)]
    assert [(a["outcome"], b["outcome"]) for a, b in pairs] == [("collision", "success"), ("success", "collision")]
    assert paired_episodes(ours, []) == []


def test_mean_difference_has_its_interval_around_the_mean():
    assert mean_difference([]) is None
    difference = mean_difference([1.0, 0.0, 1.0, 1.0])
    assert difference["mean"] == pytest.approx(0.75) and difference["episodes"] == 4
    low, high = difference["ci"]
    assert 0.0 <= low <= 0.75 <= high <= 1.0
