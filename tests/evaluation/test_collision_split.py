"""Collision attribution and the people mix in summaries, table.md and plots, on synthetic records."""

from __future__ import annotations

import json
import math
import random

import pytest

from warehouse_mj.evaluation.metrics import summarize, wilson_interval
from warehouse_mj.evaluation.report import people_effect, reality_gap, table_markdown, write_report

# the keys a summary row had before collisions were attributed and people could notice the robot
HEADLINE_KEYS = (
    "policy",
    "randomization",
    "density",
    "episodes",
    "success_rate",
    "success_rate_ci",
    "collision_rate",
    "collision_rate_ci",
    "timeout_rate",
    "timeout_rate_ci",
    "near_misses_per_episode",
    "near_misses_per_episode_ci",
    "transit_time_s",
    "transit_time_s_ci",
    "min_clearance_m",
    "smoothness_mean_abs_yaw_accel_radps2",
    "faults",
)


def _hit(kind, *, standing=False, closing_mps=1.0, robot_mps=0.8, other_mps=0.2):
    person = kind == "person"
    return {
        "with": kind,
        "robot_speed_mps": robot_mps,
        "other_speed_mps": other_mps,
        "closing_speed_mps": closing_mps,
        "robot_standing": standing,
        "other_attentive": False if person else None,
        "other_noticed": False if person else None,
    }


def _record(outcome, *, collision=None, people="mixed", policy="dwa", randomization="nominal", density="high", **extra):
    record = {
        "policy": policy,
        "randomization_preset": randomization,
        "people_behaviour": people,
        "attentive_fraction": 0.5,
        "density": density,
        "outcome": outcome,
        "collision": collision,
        "time_s": 30.0,
        "near_misses": 1,
        "min_clearance_m": 0.5,
        "smoothness_mean_abs_yaw_accel_radps2": 1.0,
        "fault": False,
    }
    return {**record, **extra}


def _old(record):
    """The record as written before the people behaviour and the collision attribution existed."""
    return {k: v for k, v in record.items() if k not in ("people_behaviour", "attentive_fraction", "collision")}


def _numbered(records):
    return [{**r, "episode": k} for k, r in enumerate(records)]


def _twenty_episodes(people="mixed"):
    """3 person hits (1 with the robot standing), 2 AGV, 1 debris, 1 static (standing), 13 successes."""
    return _numbered(
        [
            _record("collision", collision=_hit("person", closing_mps=1.2, robot_mps=1.0), people=people),
            _record("collision", collision=_hit("person", closing_mps=0.9, robot_mps=0.7), people=people),
            _record(
                "collision", collision=_hit("person", standing=True, closing_mps=0.6, robot_mps=0.0), people=people
            ),
            _record("collision", collision=_hit("agv", closing_mps=1.5, robot_mps=0.9), people=people),
            _record("collision", collision=_hit("agv", closing_mps=2.0, robot_mps=0.5), people=people),
            _record("collision", collision=_hit("debris", closing_mps=0.4, robot_mps=0.4), people=people),
            _record(
                "collision", collision=_hit("static", standing=True, closing_mps=0.3, robot_mps=0.05), people=people
            ),
        ]
        + [_record("success", people=people)] * 13
    )


def test_collisions_split_by_kind_and_motion():
    (row,) = summarize(_twenty_episodes())
    assert row["people"] == "mixed" and row["episodes"] == 20
    assert row["collision_rate"] == pytest.approx(7 / 20)
    by_kind = row["collisions_by_kind"]
    assert list(by_kind) == ["person", "agv", "debris", "static"]  # no "unknown": every collision attributed
    assert {k: v["count"] for k, v in by_kind.items()} == {"person": 3, "agv": 2, "debris": 1, "static": 1}
    assert by_kind["person"]["rate"] == pytest.approx(0.15) and by_kind["static"]["rate"] == pytest.approx(0.05)
    assert sum(v["rate"] for v in by_kind.values()) == pytest.approx(row["collision_rate"])
    assert by_kind["agv"]["rate_ci"] == list(wilson_interval(2, 20))
    assert row["moving_collision_rate"] == pytest.approx(5 / 20)
    assert row["standing_collision_rate"] == pytest.approx(2 / 20)
    assert row["median_closing_speed_mps"] == pytest.approx(0.9)  # of 0.3, 0.4, 0.6, 0.9, 1.2, 1.5, 2.0
    assert row["median_robot_speed_at_collision_mps"] == pytest.approx(0.5)  # of 0, 0.05, 0.4, 0.5, 0.7, 0.9, 1.0


def test_moving_and_standing_rates_have_wilson_intervals():
    (row,) = summarize(_twenty_episodes())
    z = 1.959963984540054

    def wilson(k, n):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        return centre - half, centre + half

    assert row["moving_collision_rate_ci"] == pytest.approx(wilson(5, 20), abs=1e-9)
    assert row["moving_collision_rate_ci"] == pytest.approx([0.1119, 0.4687], abs=1e-4)
    assert row["standing_collision_rate_ci"] == pytest.approx(wilson(2, 20), abs=1e-9)
    (quiet,) = summarize([_record("success")] * 10)
    assert quiet["moving_collision_rate"] == 0.0 and quiet["moving_collision_rate_ci"][0] == 0.0
    assert quiet["median_closing_speed_mps"] is None and quiet["median_robot_speed_at_collision_mps"] is None
    assert all(v["count"] == 0 for v in quiet["collisions_by_kind"].values())


def test_old_records_keep_their_headline_and_count_as_unknown_oblivious():
    new = _twenty_episodes(people="oblivious")
    old = [_old(r) for r in new]
    (new_row,) = summarize(new)
    (old_row,) = summarize(old)
    assert old_row["people"] == "oblivious"
    assert {k: old_row[k] for k in HEADLINE_KEYS} == {k: new_row[k] for k in HEADLINE_KEYS}
    assert old_row["collision_rate"] == pytest.approx(7 / 20)
    unknown = old_row["collisions_by_kind"]["unknown"]
    assert unknown["count"] == 7 and unknown["rate"] == pytest.approx(7 / 20)
    assert all(old_row["collisions_by_kind"][k]["count"] == 0 for k in ("person", "agv", "debris", "static"))
    # whether the robot moved is not known: neither rate counts them
    assert old_row["moving_collision_rate"] == 0.0 and old_row["standing_collision_rate"] == 0.0
    assert old_row["median_closing_speed_mps"] is None
    # old and new records of the same run pool into one row; only the new ones are split
    (pooled,) = summarize(_numbered(old + new))
    assert pooled["episodes"] == 40 and pooled["collision_rate"] == pytest.approx(14 / 40)
    assert pooled["collisions_by_kind"]["unknown"]["count"] == 7
    assert pooled["collisions_by_kind"]["person"]["count"] == 3
    assert pooled["moving_collision_rate"] == pytest.approx(5 / 40)


def test_a_collision_of_a_kind_not_known_here_counts_as_unknown_but_keeps_its_motion():
    records = [_record("collision", collision=_hit("forklift", standing=False)), _record("success")]
    (row,) = summarize(records)
    assert row["collisions_by_kind"]["unknown"]["count"] == 1
    assert row["moving_collision_rate"] == pytest.approx(0.5)


def test_people_behaviours_are_rows_of_their_own_in_order():
    records = (
        [_record("success", people="oblivious")] * 3
        + [_record("collision", collision=_hit("person"), people="attentive")] * 2
        + [_record("success", people="mixed")] * 4
        + [_record("success", people="mixed", randomization="sim2real")] * 2
        + [_record("success", people="mixed", density="low")] * 2
    )
    rows = summarize(records)
    assert [(r["randomization"], r["people"], r["density"], r["episodes"]) for r in rows] == [
        ("nominal", "mixed", "low", 2),
        ("nominal", "mixed", "high", 4),
        ("nominal", "oblivious", "high", 3),
        ("nominal", "attentive", "high", 2),
        ("sim2real", "mixed", "high", 2),
    ]  # the behaviours in warehouse_mj.densities.PEOPLE_BEHAVIOURS order, the default mix first
    assert rows[3]["collision_rate"] == 1.0 and rows[1]["collision_rate"] == 0.0


def test_shuffled_records_give_identical_summaries():
    records = _numbered(
        _twenty_episodes() * 3 + _twenty_episodes("attentive") + [_old(r) for r in _twenty_episodes("oblivious")]
    )
    records = [{**r, "near_misses": k % 5, "time_s": 10.0 + k % 7} for k, r in enumerate(records)]
    shuffled = list(records)
    random.Random(11).shuffle(shuffled)
    assert summarize(shuffled) == summarize(records)


def _mixed_and_attentive():
    mixed = _numbered(
        [_record("collision", collision=_hit("person"))] * 2
        + [_record("collision", collision=_hit("agv", standing=True))]
        + [_record("success", near_misses=2)] * 7
    )
    attentive = _numbered(
        [_record("collision", collision=_hit("static"), people="attentive")]
        + [_record("success", people="attentive", near_misses=1)] * 9
    )
    return mixed + attentive


def test_people_effect_is_the_change_against_the_default_mix():
    rows = summarize(_mixed_and_attentive())
    (effect,) = people_effect(rows)
    assert (effect["policy"], effect["randomization"], effect["density"], effect["people"]) == (
        "dwa",
        "nominal",
        "high",
        "attentive",
    )
    assert effect["success_rate"] == pytest.approx(0.9 - 0.7)
    assert effect["collision_rate"] == pytest.approx(0.1 - 0.3)
    assert effect["moving_collision_rate"] == pytest.approx(0.1 - 0.2)
    assert effect["near_misses_per_episode"] == pytest.approx(1.0 - 1.7)
    # no mixed run to compare with: nothing
    assert people_effect(summarize([_record("success", people="attentive")])) == []


def test_people_effect_leaves_out_the_moving_change_when_records_lack_attribution():
    mixed = [_record("collision", collision=_hit("person")), _record("success")]
    oblivious_old = [_old(_record("collision", people="oblivious")), _old(_record("success", people="oblivious"))]
    (effect,) = people_effect(summarize(mixed + oblivious_old))
    assert effect["people"] == "oblivious"
    assert effect["collision_rate"] == pytest.approx(0.0) and effect["moving_collision_rate"] is None


def test_reality_gap_matches_the_same_people():
    records = (
        [_record("success")] * 4
        + [_record("success", people="attentive")] * 4
        + [_record("collision", collision=_hit("person"), randomization="sim2real")] * 2
        + [_record("success", randomization="sim2real")] * 2
        + [_record("success", randomization="sim2real", people="oblivious")] * 2  # no nominal oblivious run
    )
    (gap,) = reality_gap(summarize(records))
    assert (gap["randomization"], gap["people"]) == ("sim2real", "mixed")
    assert gap["success_rate"] == pytest.approx(-0.5) and gap["collision_rate"] == pytest.approx(0.5)


def test_table_has_the_people_column_and_the_collision_section():
    table = table_markdown(summarize(_mixed_and_attentive()))
    assert "| Navigation strategy | Randomization | People | Episodes |" in table
    assert "| dwa | nominal | mixed | 10 |" in table
    headline_end = table.index("## Collisions by what was hit")
    assert table.index("## Density: high") < headline_end < table.index("## People: change against the default mix")
    section = table[headline_end:]
    assert "0.1 m/s" in section and "just braked" in section
    assert (
        "| Navigation strategy | Randomization | People | Density | Collisions (%) | Person (%) | AGV (%) "
        "| Debris (%) | Static (%) | Robot moving (%) | Robot standing (%) | Median closing speed (m/s) |"
    ) in section
    assert "Unknown (%)" not in table
    lo, hi = wilson_interval(2, 10)
    moving = f"20.0 [{100 * lo:.1f}, {100 * hi:.1f}]"
    assert f"| dwa | nominal | mixed | high | 30.0 | 20.0 | 10.0 | 0.0 | 0.0 | {moving} |" in section
    assert "| dwa | nominal | high | attentive | +20.0 | -20.0 | -10.0 | -0.70 |" in table


def test_table_adds_the_unknown_column_only_for_unattributed_collisions():
    records = [_old(_record("collision", people="oblivious")), _record("success", people="oblivious")]
    table = table_markdown(summarize(records))
    assert "| Static (%) | Unknown (%) | Robot moving (%) |" in table
    # nothing is known about the motion: no 0.0 pretending otherwise
    assert "| dwa | nominal | oblivious | high | 50.0 | 0.0 | 0.0 | 0.0 | 0.0 | 50.0 | - | - | - |" in table
    assert "## People" not in table  # one behaviour only


def test_write_report_writes_the_people_effect_and_the_collision_plot(tmp_path):
    trajectory = [[0, 5, 5, 0, 0, 0, 1.0], [0.1, 5.1, 5, 0, 1, 0, 1.0]]
    located = {"layout_seed": 1000000, "layout_preset": "small", "trajectory": trajectory}
    records = [{**r, **located} for r in _mixed_and_attentive()]
    records += [{**_old(_record("collision", people="oblivious")), **located, "episode": 0}]
    rows = write_report(records, tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["rows"] == json.loads(json.dumps(rows))
    assert [e["people"] for e in summary["people_effect"]] == ["oblivious", "attentive"]
    assert summary["people_effect"][0]["moving_collision_rate"] is None  # the oblivious run is unattributed
    plots = tmp_path / "plots"
    assert (plots / "collisions_by_kind.png").read_bytes()[:4] == b"\x89PNG"
    for people in ("mixed", "attentive", "oblivious"):
        assert (plots / f"heatmap_dwa_nominal_{people}.png").read_bytes()[:4] == b"\x89PNG"
    assert not list(plots.glob(".*.tmp"))  # written through the atomic rename
