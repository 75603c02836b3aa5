from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from warehouse_mj.errors import UserError
from warehouse_mj.layout import PRESETS, generate_layout
from warehouse_mj.obstacles import debris as debris_mod
from warehouse_mj.obstacles.debris import Debris, DebrisConfig, aisle_segments, debris_grid, place_debris


@pytest.fixture(scope="module")
def layouts(robot):
    return [generate_layout(PRESETS[name], seed, robot, preset=name) for name in PRESETS for seed in (0, 7)]


def _corners(debris: Debris) -> np.ndarray:
    """(count, 4, 2) footprint corners."""
    signs = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float)
    local = signs[None] * debris.half_size_m[:, None, :2]
    c, s = np.cos(debris.yaw_rad)[:, None], np.sin(debris.yaw_rad)[:, None]
    x = c * local[..., 0] - s * local[..., 1]
    y = s * local[..., 0] + c * local[..., 1]
    return debris.center_xy[:, None, :] + np.stack([x, y], axis=-1)


def _slot(layout, point):
    """(aisle name, segment index) holding a point, from the aisle centrelines and widths."""
    for aisle in layout.aisles:
        if aisle.kind != "aisle":
            continue
        start, end = np.array(aisle.start_m), np.array(aisle.end_m)
        direction = (end - start) / np.linalg.norm(end - start)
        rel = point - start
        t = rel @ direction
        across = rel @ np.array([-direction[1], direction[0]])
        if abs(across) <= 0.5 * aisle.width_m:
            for k, (lo, hi) in enumerate(aisle_segments(layout, aisle)):
                if lo <= t <= hi:
                    return aisle, k, across
    return None


def _connected(grid, layout, radius_m) -> bool:
    labels = grid.components(radius_m)
    cells = grid.world_to_cell(np.array([[p.x_m, p.y_m] for p in layout.candidates]))
    found = labels[cells[:, 0], cells[:, 1]]
    return bool(np.all(found > 0) and len(set(found.tolist())) == 1)


def test_debris_keeps_every_route_and_a_passage(layouts, robot):
    cfg = DebrisConfig()
    passage_m = robot.footprint_width_m + 2 * 0.2
    for layout in layouts:
        for seed in range(3):
            debris = place_debris(layout, np.random.default_rng(seed), 100, None, 0.0, robot)
            assert debris.count > 0
            grid = debris_grid(layout, debris)
            assert _connected(grid, layout, robot.inscribed_radius_m)
            used = set()
            corners = _corners(debris)
            for k in range(debris.count):
                found = _slot(layout, debris.center_xy[k])
                assert found is not None, "debris outside the narrow aisles"
                aisle, segment, across = found
                assert (aisle.name, segment) not in used, "two pieces in one aisle segment"
                used.add((aisle.name, segment))
                # Exactly: the piece's far corner leaves the passage to the opposite rack face.
                start, end = np.array(aisle.start_m), np.array(aisle.end_m)
                direction = (end - start) / np.linalg.norm(end - start)
                normal = np.array([-direction[1], direction[0]])
                offsets = (corners[k] - start) @ normal
                side = math.copysign(1.0, across)
                reach = (side * offsets).min()  # of the piece, measured from the centreline toward it
                assert 0.5 * aisle.width_m + reach >= passage_m - 1e-9
                assert (side * offsets).max() <= 0.5 * aisle.width_m - cfg.side_gap_m + 1e-9
                # On the grid: a free run across the aisle at the piece, at least the passage wide.
                t = (debris.center_xy[k] - start) @ direction
                across_m = np.arange(-0.5 * aisle.width_m - 0.3, 0.5 * aisle.width_m + 0.3, 0.01)
                probe = start + t * direction + across_m[:, None] * normal
                cells = grid.world_to_cell(probe)
                free = ~grid.occupied[cells[:, 0], cells[:, 1]]
                runs = np.diff(np.flatnonzero(np.diff(np.concatenate([[0], free.astype(int), [0]]))))[::2]
                assert runs.max() * 0.01 >= passage_m - 2 * grid.resolution_m
                # It stands against a rack face.
                behind = start + t * direction + side * (0.5 * aisle.width_m + 0.1) * normal
                cell = layout.grid.world_to_cell(behind)
                assert layout.grid.occupied[cell[0], cell[1]]


def test_keepout_height_and_no_overlap(layouts, robot):
    layout = layouts[2]
    poses = np.array([[p.x_m, p.y_m] for p in layout.candidates])
    lo, hi = DebrisConfig().height_range_m
    for seed in range(10):
        keepout = poses[np.random.default_rng(seed).choice(len(poses), 2, replace=False)]
        debris = place_debris(layout, np.random.default_rng(seed), 8, keepout, 3.0, robot)
        corners = _corners(debris)
        distance = np.linalg.norm(corners[:, :, None, :] - keepout[None, None], axis=-1)
        assert distance.min() > 3.0
        height = 2 * debris.half_size_m[:, 2]
        assert np.all(height > robot.lidar_height_m)
        assert np.all((height >= lo) & (height <= hi))
        np.testing.assert_allclose(debris.center_xyz[:, 2], debris.half_size_m[:, 2])
        edges = 2 * debris.half_size_m[:, :2]
        assert np.all(edges >= 0.3 - 1e-9) and np.all(edges <= 0.5 + 1e-9)
        assert np.all(2 * debris.half_size_m <= np.array(DebrisConfig().max_size_m) + 1e-12)
        # Pieces never overlap: the rasterised total is the sum of the pieces.
        total = debris_grid(layout, debris).occupied.sum() - layout.grid.occupied.sum()
        single = sum(
            debris_grid(
                layout, Debris(debris.center_xy[[k]], debris.half_size_m[[k]], debris.yaw_rad[[k]])
            ).occupied.sum()
            - layout.grid.occupied.sum()
            for k in range(debris.count)
        )
        assert total == single


def test_counts_round_robin_and_as_many_as_fit(layouts, robot):
    layout = layouts[0]
    aisles = [a for a in layout.aisles if a.kind == "aisle"]
    debris = place_debris(layout, np.random.default_rng(1), len(aisles), None, 0.0, robot)
    assert debris.count == len(aisles)
    names = {_slot(layout, c)[0].name for c in debris.center_xy}
    assert len(names) == len(aisles), "a second piece in an aisle before every aisle has one"
    slots = sum(len(aisle_segments(layout, a)) for a in aisles)
    many = place_debris(layout, np.random.default_rng(1), 10 * slots, None, 0.0, robot)
    assert 0 < many.count <= slots
    assert place_debris(layout, np.random.default_rng(1), 0, None, 0.0, robot).count == 0


def test_aisle_segments_stop_at_the_cross_aisles(layouts):
    layout = layouts[1]
    aisle = next(a for a in layout.aisles if a.kind == "aisle")
    segments = aisle_segments(layout, aisle)
    assert len(segments) == layout.params.rack_segments
    c = layout.params.cross_aisle_width_m
    start = np.array(aisle.start_m)
    crossings = sorted(a.start_m[0] - start[0] for a in layout.aisles if a.kind == "cross_aisle")
    for (lo, hi), (x0, x1) in zip(segments, itertools.pairwise(crossings), strict=True):
        assert lo == pytest.approx(x0 + 0.5 * c) and hi == pytest.approx(x1 - 0.5 * c)


def test_same_generator_same_debris(layouts, robot):
    layout = layouts[3]
    a = place_debris(layout, np.random.default_rng(5), 4, np.zeros((1, 2)), 1.0, robot)
    b = place_debris(layout, np.random.default_rng(5), 4, np.zeros((1, 2)), 1.0, robot)
    c = place_debris(layout, np.random.default_rng(6), 4, np.zeros((1, 2)), 1.0, robot)
    np.testing.assert_array_equal(a.center_xy, b.center_xy)
    np.testing.assert_array_equal(a.half_size_m, b.half_size_m)
    np.testing.assert_array_equal(a.yaw_rad, b.yaw_rad)
    assert not np.array_equal(a.center_xy, c.center_xy)


def test_a_piece_that_cuts_the_floor_is_dropped(layouts, robot, monkeypatch):
    # In generated layouts an aisle segment is open at both ends and no piece comes near a
    # candidate, so no piece can cut a route; pretend that pieces in the west half do.
    layout = layouts[2]
    everything = place_debris(layout, np.random.default_rng(0), 100, None, 0.0, robot)
    west = everything.center_xy[:, 0] < 0.5 * layout.bounds_m[2]
    assert west.any() and (~west).any()
    real = debris_mod._connected
    calls = []

    def fake(grid, candidates_xy, radius_m):
        calls.append(1)
        added = grid.occupied & ~layout.grid.occupied
        cols = np.flatnonzero(added.any(axis=0))
        cut = cols.size and grid.cell_to_world(np.array([[0, cols.min()]]))[0, 0] < 0.5 * layout.bounds_m[2]
        return not cut and real(grid, candidates_xy, radius_m)

    monkeypatch.setattr(debris_mod, "_connected", fake)
    debris = place_debris(layout, np.random.default_rng(0), 100, None, 0.0, robot)
    assert len(calls) == 1 + everything.count
    np.testing.assert_array_equal(debris.center_xy, everything.center_xy[~west])


def test_bad_requests_are_refused(layouts, robot):
    layout = layouts[0]
    with pytest.raises(UserError, match="lidar"):
        place_debris(layout, np.random.default_rng(0), 2, None, 0.0, robot, DebrisConfig(height_range_m=(0.1, 0.3)))
    with pytest.raises(UserError, match="DebrisConfig"):
        place_debris(layout, np.random.default_rng(0), 2, None, 0.0, robot, DebrisConfig(edge_range_m=(0.5, 0.3)))
    with pytest.raises(UserError, match="non-negative"):
        place_debris(layout, np.random.default_rng(0), -1, None, 0.0, robot)
