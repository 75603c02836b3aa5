from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from warehouse_mj.layout import PRESETS, Layout, LayoutError, LayoutParams, generate_layout
from warehouse_mj.layout.mapimage import map_png
from warehouse_mj.layout.mjcf import warehouse_xml
from warehouse_mj.layout.types import Track
from warehouse_mj.robot import RobotSpec


def _segments(track: Track) -> list[tuple[np.ndarray, np.ndarray]]:
    pts = [np.asarray(p, dtype=float) for p in track.points_m]
    return list(zip(pts, pts[1:] + pts[:1], strict=True))


def _crossings(a: Track, b: Track) -> int:
    """Points where a segment of a crosses a segment of b (perpendicular, axis-aligned tracks)."""
    count = 0
    for (p0, p1), (q0, q1) in itertools.product(_segments(a), _segments(b)):
        d1, d2 = p1 - p0, q1 - q0
        denom = d1[0] * d2[1] - d1[1] * d2[0]
        if abs(denom) < 1e-12:
            continue
        t = ((q0[0] - p0[0]) * d2[1] - (q0[1] - p0[1]) * d2[0]) / denom
        u = ((q0[0] - p0[0]) * d1[1] - (q0[1] - p0[1]) * d1[0]) / denom
        if 0 < t < 1 and 0 < u < 1:
            count += 1
    return count


def _overlapping_stretch(a: Track, b: Track) -> bool:
    """Whether the tracks run along the same line over a stretch (which would make AGVs meet head-on)."""
    for (p0, p1), (q0, q1) in itertools.product(_segments(a), _segments(b)):
        for axis in (0, 1):
            other = 1 - axis
            if p0[other] == p1[other] == q0[other] == q1[other]:
                lo = max(min(p0[axis], p1[axis]), min(q0[axis], q1[axis]))
                hi = min(max(p0[axis], p1[axis]), max(q0[axis], q1[axis]))
                if hi - lo > 1e-6:
                    return True
    return False


def assert_layout_is_valid(layout: Layout, robot: RobotSpec) -> None:
    """Independent checks of everything the generator promises."""
    grid = layout.grid
    p = layout.params
    res = grid.resolution_m
    # candidates: free with the footprint at their yaw, and mutually reachable with the footprint inflated
    labels = grid.components(robot.inscribed_radius_m)
    found = set()
    for pose in layout.candidates:
        assert grid.rectangle_is_free(pose.as_array(), robot.footprint_half_extents_m, 0.05), pose
        cell = grid.world_to_cell(np.array([pose.x_m, pose.y_m]))
        assert labels[tuple(cell)] > 0, pose
        found.add(int(labels[tuple(cell)]))
    assert len(found) == 1
    assert len(layout.candidates) >= 2
    assert {c.kind for c in layout.candidates} >= {"aisle"}
    # aisles are at least footprint + 2 x 0.2 m wide, in the grid too
    minimum = robot.footprint_width_m + 0.4
    for aisle in layout.aisles:
        assert aisle.width_m >= minimum - 1e-9
        start, end = np.asarray(aisle.start_m), np.asarray(aisle.end_m)
        mid = 0.5 * (start + end)
        if aisle.kind == "aisle":
            assert grid.clearance_at(mid) >= 0.5 * aisle.width_m - 2 * res
    # every AGV lane has room for the lane width, all along the loop
    for track in layout.tracks:
        assert track.length_m() > 10.0
        for a, b in _segments(track):
            samples = a + np.linspace(0, 1, 200)[:, None] * (b - a)
            assert np.all(grid.clearance_at(samples) >= 0.5 * p.agv_lane_width_m - 2 * res), track.name
    # tracks cross each other, never share a stretch
    main = layout.tracks[0]
    for other in layout.tracks[1:]:
        assert _crossings(main, other) == 2
        assert not _overlapping_stretch(main, other)
    for a, b in itertools.combinations(layout.tracks[1:], 2):
        assert not _overlapping_stretch(a, b)
    # intersections exist and some are blind
    assert any(i.blind for i in layout.intersections)
    for inter in layout.intersections:
        assert grid.clearance_at(np.asarray(inter.position_m)) > robot.inscribed_radius_m
    # boxes lie within the floor
    xmin, ymin, xmax, ymax = layout.bounds_m
    for box in layout.boxes:
        assert (
            xmin - 1e-9 <= box.center_m[0] - box.half_size_m[0] and box.center_m[0] + box.half_size_m[0] <= xmax + 1e-9
        )
        assert (
            ymin - 1e-9 <= box.center_m[1] - box.half_size_m[1] and box.center_m[1] + box.half_size_m[1] <= ymax + 1e-9
        )


@pytest.mark.parametrize("name", sorted(PRESETS))
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(min_value=0, max_value=2**31))
def test_layouts_are_valid_over_many_seeds(robot, name, seed):
    layout = generate_layout(PRESETS[name], seed, robot, preset=name)
    assert_layout_is_valid(layout, robot)
    assert len(layout.candidates) >= 12
    assert {c.kind for c in layout.candidates} == {"aisle", "dock", "sorting"}


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_same_seed_same_bytes(robot, name):
    a = generate_layout(PRESETS[name], 5, robot, preset=name)
    b = generate_layout(PRESETS[name], 5, robot, preset=name)
    assert a.to_json() == b.to_json()
    assert warehouse_xml(a, robot) == warehouse_xml(b, robot)
    assert map_png(a) == map_png(b)


def test_different_seeds_give_different_layouts(robot):
    texts = {generate_layout(PRESETS["medium"], seed, robot).to_json() for seed in range(8)}
    assert len(texts) == 8


def test_json_round_trip(robot):
    layout = generate_layout(PRESETS["small"], 3, robot, preset="small")
    back = Layout.from_dict(layout.to_dict())
    assert back.to_json() == layout.to_json()


@pytest.mark.parametrize("seed", [-1, 1.5, "7", True])
def test_bad_seeds_are_refused(robot, seed):
    with pytest.raises(LayoutError, match="seed"):
        generate_layout(PRESETS["small"], seed, robot)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    rows=st.integers(1, 8),
    segments=st.integers(1, 6),
    aisle=st.floats(0.8, 2.0),
    cross=st.floats(0.8, 3.0),
    length=st.floats(1.0, 8.0),
    blocked=st.floats(0.0, 0.9),
    stations=st.integers(0, 6),
    docks=st.integers(0, 8),
    seed=st.integers(0, 1000),
)
def test_random_parameters_give_a_valid_layout_or_a_clear_refusal(
    robot, rows, segments, aisle, cross, length, blocked, stations, docks, seed
):
    params = LayoutParams(
        floor_length_m=45.0,
        floor_width_m=40.0,
        rack_rows=rows,
        rack_segments=segments,
        aisle_width_m=aisle,
        cross_aisle_width_m=cross,
        rack_length_m=length,
        blocked_gap_fraction=blocked,
        sorting_stations=stations,
        docks=docks,
    )
    try:
        layout = generate_layout(params, seed, robot)
    except LayoutError as exc:
        assert "\n" not in str(exc)
        return
    assert_layout_is_valid(layout, robot)
