from __future__ import annotations

import pytest

from warehouse_mj.layout import PRESETS, LayoutError, LayoutParams, preset


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_presets_are_valid(name, robot):
    PRESETS[name].validate(robot)


def test_presets_grow_in_size():
    areas = [PRESETS[n].floor_length_m * PRESETS[n].floor_width_m for n in ("small", "medium", "large")]
    assert areas == sorted(areas)


def test_unknown_preset_names_the_known_ones():
    with pytest.raises(LayoutError, match="small, medium, large"):
        preset("huge")


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"aisle_width_m": 0.6}, "narrower than the robot"),
        ({"aisle_width_m": 0.89}, "narrower than the robot"),
        ({"cross_aisle_width_m": 0.5}, "narrower than the robot"),
        ({"rack_rows": 40}, "racks do not fit the floor"),
        ({"rack_segments": 20}, "racks do not fit the floor"),
        ({"rack_length_m": 30.0}, "racks do not fit the floor"),
        ({"rack_depth_m": -1.0}, "must be positive"),
        ({"rack_length_m": 0.0}, "must be positive"),
        ({"floor_length_m": float("nan")}, "must be a finite number"),
        ({"floor_width_m": float("inf")}, "must be a finite number"),
        ({"rack_rows": 2.5}, "whole number"),
        ({"rack_rows": 0}, ">= 1"),
        ({"rack_height_m": "tall"}, "must be a finite number"),
        ({"rack_height_m": 0.1}, "below the lidar plane"),
        ({"docks": 40}, "docks=40 need"),
        ({"sorting_stations": 30}, "sorting_stations=30 need"),
        ({"blocked_gap_fraction": 1.5}, "<= 0.9"),
        ({"blocked_gap_fraction": -0.1}, ">= 0"),
        ({"main_aisle_width_m": 1.5}, "two AGV lanes"),
        ({"floor_length_m": 500.0}, "<= 200"),
        ({"sorting_zone_depth_m": 1.0}, "no room for a station"),
        ({"dock_zone_depth_m": 0.8}, "no apron"),
    ],
)
def test_impossible_parameters_are_refused_with_a_one_line_reason(robot, changes, message):
    params = LayoutParams().replace(**changes)
    with pytest.raises(LayoutError, match=message) as info:
        params.validate(robot)
    assert "\n" not in str(info.value)


def test_zero_fractions_and_counts_are_allowed(robot):
    LayoutParams(blocked_gap_fraction=0.0, segment_jitter=0.0, sorting_stations=0, docks=0).validate(robot)


def test_minimum_aisle_is_footprint_plus_two_clearances(robot):
    minimum = robot.footprint_width_m + 0.4
    LayoutParams(aisle_width_m=minimum).validate(robot)
    with pytest.raises(LayoutError):
        LayoutParams(aisle_width_m=minimum - 0.01).validate(robot)
