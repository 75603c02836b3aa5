from __future__ import annotations

import numpy as np

from warehouse_mj.layout.grid import OccupancyGrid


def test_box_rasterisation_covers_the_cells_inside_it():
    grid = OccupancyGrid.empty(4.0, 3.0, 0.1).with_boxes(
        np.array([[1.0, 1.0]]), np.array([[0.5, 0.25]]), np.array([0.0])
    )
    assert grid.shape == (30, 40)
    assert grid.occupied.sum() == 10 * 5
    rows, cols = np.nonzero(grid.occupied)
    xy = grid.cell_to_world(np.stack([rows, cols], axis=1))
    assert np.all(np.abs(xy[:, 0] - 1.0) <= 0.5) and np.all(np.abs(xy[:, 1] - 1.0) <= 0.25)


def test_rotated_box_has_the_same_area():
    grid = OccupancyGrid.empty(6.0, 6.0, 0.02)
    flat = grid.with_boxes(np.array([[3.0, 3.0]]), np.array([[1.0, 0.5]]), np.array([0.0]))
    turned = grid.with_boxes(np.array([[3.0, 3.0]]), np.array([[1.0, 0.5]]), np.array([0.7]))
    assert abs(int(turned.occupied.sum()) - int(flat.occupied.sum())) / flat.occupied.sum() < 0.02


def test_clearance_is_distance_to_the_nearest_obstacle():
    grid = OccupancyGrid.empty(5.0, 1.0, 0.05).with_boxes(
        np.array([[0.5, 0.5]]), np.array([[0.5, 0.5]]), np.array([0.0])
    )
    clearance = grid.clearance_at(np.array([[2.025, 0.525], [3.025, 0.525]]))
    np.testing.assert_allclose(clearance, [1.05, 2.05], atol=0.03)


def test_components_split_by_a_wall_and_join_through_a_gap():
    wall = OccupancyGrid.empty(4.0, 2.0, 0.05).with_boxes(
        np.array([[2.0, 1.0]]), np.array([[0.05, 1.0]]), np.array([0.0])
    )
    labels = wall.components(0.1)
    left, right = wall.world_to_cell(np.array([[0.5, 1.0], [3.5, 1.0]]))
    assert labels[tuple(left)] != labels[tuple(right)]
    gap = OccupancyGrid.empty(4.0, 2.0, 0.05).with_boxes(
        np.array([[2.0, 1.4]]), np.array([[0.05, 0.6]]), np.array([0.0])
    )
    labels = gap.components(0.1)
    assert labels[tuple(left)] == labels[tuple(right)]


def test_dict_round_trip_is_exact():
    rng = np.random.default_rng(0)
    grid = OccupancyGrid(rng.random((37, 53)) < 0.3, (1.5, -2.0), 0.05)
    back = OccupancyGrid.from_dict(grid.to_dict())
    assert np.array_equal(back.occupied, grid.occupied)
    assert back.origin_m == grid.origin_m and back.resolution_m == grid.resolution_m


def test_rectangle_is_free():
    grid = OccupancyGrid.empty(4.0, 4.0, 0.05).with_boxes(
        np.array([[2.0, 2.0]]), np.array([[0.2, 0.2]]), np.array([0.0])
    )
    assert grid.rectangle_is_free(np.array([1.0, 1.0, 0.0]), (0.35, 0.25), 0.1)
    assert not grid.rectangle_is_free(np.array([1.5, 2.0, 0.0]), (0.35, 0.25), 0.1)
