from __future__ import annotations

import itertools

import numpy as np
import pytest

from warehouse_mj.errors import UserError
from warehouse_mj.layout.generator import generate_layout
from warehouse_mj.layout.grid import OccupancyGrid
from warehouse_mj.layout.params import PRESETS
from warehouse_mj.planners import Route, RouteError, RouteFollower, RoutePlanner

RES_M = 0.05


def _room(width_m: float, height_m: float, wall_m: float = 0.2) -> OccupancyGrid:
    """An empty room with walls of wall_m along its border."""
    grid = OccupancyGrid.empty(width_m, height_m, RES_M)
    xs, ys = grid.cell_centers()
    occupied = (
        (xs[None, :] < wall_m)
        | (xs[None, :] > width_m - wall_m)
        | (ys[:, None] < wall_m)
        | (ys[:, None] > height_m - wall_m)
    )
    return OccupancyGrid(occupied, grid.origin_m, RES_M)


def _carved(width_m: float, height_m: float, free_boxes: list[tuple[float, float, float, float]]) -> OccupancyGrid:
    """A solid block with the given (x0, y0, x1, y1) rectangles carved free."""
    grid = OccupancyGrid.empty(width_m, height_m, RES_M)
    xs, ys = grid.cell_centers()
    occupied = np.ones(grid.shape, dtype=bool)
    for x0, y0, x1, y1 in free_boxes:
        occupied[np.ix_((ys > y0) & (ys < y1), (xs > x0) & (xs < x1))] = False
    return OccupancyGrid(occupied, grid.origin_m, RES_M)


def _polyline_route(corners: list[tuple[float, float]], spacing_m: float = 0.1) -> Route:
    """A route through the given corners, densified to spacing_m."""
    corners_arr = np.asarray(corners, dtype=float)
    points = [corners_arr[:1]]
    for a, b in itertools.pairwise(corners_arr):
        n = int(np.ceil(np.linalg.norm(b - a) / spacing_m))
        points.append(a + np.linspace(0.0, 1.0, n + 1)[1:, None] * (b - a))
    pts = np.concatenate(points)
    return Route(pts, float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))), spacing_m)


def _point_at(route: Route, along_m: np.ndarray) -> np.ndarray:
    """Points at given distances along a route (independent of the follower's arithmetic)."""
    s = route.cumulative_m()
    return np.stack([np.interp(along_m, s, route.points_m[:, 0]), np.interp(along_m, s, route.points_m[:, 1])], axis=-1)


# ----- planner on generated layouts -------------------------------------------------------------
@pytest.mark.parametrize(("preset", "seed"), [("small", 0), ("small", 5), ("medium", 0), ("medium", 3), ("medium", 11)])
def test_routes_between_candidates_are_clear_and_consistent(robot, preset, seed):
    layout = generate_layout(PRESETS[preset], seed, robot, preset=preset)
    radius = robot.inscribed_radius_m
    planner = RoutePlanner(layout.grid, radius)
    poses = np.array([(p.x_m, p.y_m) for p in layout.candidates])
    sample = np.random.default_rng(seed).choice(len(poses), size=min(8, len(poses)), replace=False)
    for a, b in itertools.permutations(sample, 2):
        start, goal = poses[a], poses[b]
        route = planner.route(start, goal)
        pts = route.points_m
        np.testing.assert_array_equal(pts[0], start)
        np.testing.assert_array_equal(pts[-1], goal)
        steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        assert np.all(steps <= route.spacing_m + 1e-9)
        assert route.length_m == pytest.approx(steps.sum())
        assert np.all(layout.grid.clearance_at(pts) > radius)
        assert route.length_m >= np.linalg.norm(goal - start) - 1e-9
        cost = planner.cost_to_go(goal, start[None])[0]
        # Cost per metre is between 1 and 1 + weight; smoothing only shortens the grid path.
        assert cost / (1.0 + planner.clearance_weight) <= route.length_m <= cost + 2 * planner.resolution_m
        assert planner.route_length_m(start, goal) == pytest.approx(route.length_m)


@pytest.mark.parametrize("seed", [0, 2, 7])
def test_routes_through_narrow_aisles_keep_to_the_centreline(robot, seed):
    layout = generate_layout(PRESETS["medium"], seed, robot, preset="medium")
    planner = RoutePlanner(layout.grid, robot.inscribed_radius_m)
    racks = layout.boxes_of("rack")
    docks = [p for p in layout.candidates if p.kind == "dock"]
    checked = 0
    for aisle in (a for a in layout.aisles if a.kind == "aisle"):
        y = aisle.start_m[1]
        below = [b for b in racks if abs(b.center_m[1] + b.half_size_m[1] - (y - 0.5 * aisle.width_m)) < 1e-6]
        above = [b for b in racks if abs(b.center_m[1] - b.half_size_m[1] - (y + 0.5 * aisle.width_m)) < 1e-6]

        def lined(x, boxes):  # inside a rack's x-extent, 0.5 m from its ends: a straight, walled stretch
            return any(abs(x - b.center_m[0]) < b.half_size_m[0] - 0.5 for b in boxes)

        for pose in (p for p in layout.candidates if p.kind == "aisle" and abs(p.y_m - y) < 1e-6):
            for dock in docks[:2]:
                pts = planner.route((dock.x_m, dock.y_m), (pose.x_m, pose.y_m)).points_m
                inside = np.abs(pts[:, 1] - y) < 0.5 * aisle.width_m
                stretch = inside & np.array([lined(x, below) and lined(x, above) for x in pts[:, 0]])
                if np.count_nonzero(stretch) >= 5:
                    assert np.mean(np.abs(pts[stretch, 1] - y)) < 0.15, (aisle.name, pose.name, dock.name)
                    checked += 1
    assert checked >= 10


def test_goal_inside_a_rack_or_start_in_a_wall_raises(robot):
    layout = generate_layout(PRESETS["medium"], 1, robot, preset="medium")
    planner = RoutePlanner(layout.grid, robot.inscribed_radius_m)
    rack = layout.boxes_of("rack")[0]
    pose = layout.candidates[0]
    with pytest.raises(RouteError, match="goal") as info:
        planner.route((pose.x_m, pose.y_m), rack.center_m[:2])
    assert "\n" not in str(info.value)
    with pytest.raises(RouteError, match="start"):
        planner.route((0.05, 5.0), (pose.x_m, pose.y_m))
    with pytest.raises(RouteError, match="outside"):
        planner.route((-3.0, 5.0), (pose.x_m, pose.y_m))
    assert issubclass(RouteError, UserError)


def test_goal_sealed_off_by_a_wall_is_unreachable(robot):
    room = _room(10.0, 4.0)
    xs, _ = room.cell_centers()
    sealed = OccupancyGrid(room.occupied | (np.abs(xs - 5.0) < 0.1)[None, :], room.origin_m, RES_M)
    planner = RoutePlanner(sealed, robot.inscribed_radius_m)
    with pytest.raises(RouteError, match="cannot be reached") as info:
        planner.route((1.0, 2.0), (9.0, 2.0))
    assert "\n" not in str(info.value)
    field = planner.distance_field((9.0, 2.0))
    assert np.isinf(planner.cost_to_go((9.0, 2.0), np.array([[1.0, 2.0]])))[0]
    assert np.isfinite(planner.cost_to_go((9.0, 2.0), np.array([[8.0, 2.0]])))[0]
    assert np.isinf(field).any() and np.isfinite(field).any()


def test_resolution_must_be_a_multiple_of_the_grid(robot):
    with pytest.raises(UserError, match="multiple"):
        RoutePlanner(_room(4.0, 4.0), robot.inscribed_radius_m, resolution_m=0.12)


# ----- planner on hand-made grids with known answers -----------------------------------------------
def test_empty_room_route_is_the_straight_line(robot):
    planner = RoutePlanner(_room(10.0, 4.0), robot.inscribed_radius_m)
    route = planner.route((1.0, 2.0), (9.0, 2.0))
    assert route.length_m == pytest.approx(8.0, rel=0.01)
    assert np.max(np.abs(route.points_m[:, 1] - 2.0)) < 0.06


def test_l_shaped_corridor_route_follows_the_centreline(robot):
    # A 1.2 m corridor east along y = 1.6, then north along x = 7.4.
    grid = _carved(10.0, 10.0, [(1.0, 1.0, 8.0, 2.2), (6.8, 1.0, 8.0, 9.0)])
    planner = RoutePlanner(grid, robot.inscribed_radius_m)
    start, goal = (1.5, 1.6), (7.4, 8.5)
    route = planner.route(start, goal)
    centreline_m = (7.4 - 1.5) + (8.5 - 1.6)
    assert route.length_m == pytest.approx(centreline_m, rel=0.05)
    assert np.all(grid.clearance_at(route.points_m) > robot.inscribed_radius_m)


def test_route_to_the_start_itself_is_a_point(robot):
    planner = RoutePlanner(_room(4.0, 4.0), robot.inscribed_radius_m)
    route = planner.route((2.0, 2.0), (2.0, 2.0))
    assert route.length_m == 0.0
    np.testing.assert_array_equal(route.points_m, [[2.0, 2.0], [2.0, 2.0]])


def test_distance_field_is_zero_at_the_goal_and_grows_away_from_it(robot):
    planner = RoutePlanner(_room(10.0, 4.0), robot.inscribed_radius_m)
    field = planner.distance_field((9.0, 2.0))
    assert field.shape == planner.shape
    assert np.nanmin(field) == 0.0
    cost = planner.cost_to_go((9.0, 2.0), np.array([[9.0, 2.0], [7.0, 2.0], [5.0, 2.0], [1.0, 2.0], [0.05, 2.0]]))
    assert cost[0] < 0.1
    assert np.all(np.diff(cost[:4]) > 0)
    assert cost[3] == pytest.approx(8.0, rel=0.02)
    assert np.isinf(cost[4])  # inside the wall


def test_fields_are_cached_per_goal(robot):
    planner = RoutePlanner(_room(10.0, 4.0), robot.inscribed_radius_m, cache_size=2)
    planner.route((1.0, 2.0), (9.0, 2.0))
    assert planner.fields_computed == 1
    planner.route((1.0, 2.0), (9.0, 2.0))
    planner.route((3.0, 1.0), (9.0, 2.0))
    planner.route_length_m((2.0, 3.0), (9.0, 2.0))
    planner.cost_to_go((9.0, 2.0), np.array([[1.0, 1.0]]))
    planner.distance_field((9.0, 2.0))
    assert planner.fields_computed == 1
    planner.route((1.0, 2.0), (5.0, 2.0))
    planner.route((1.0, 2.0), (3.0, 2.0))  # evicts the least recently used goal, (9, 2)
    assert planner.fields_computed == 3
    planner.route((1.0, 2.0), (3.0, 2.0))
    assert planner.fields_computed == 3
    planner.route((1.0, 2.0), (9.0, 2.0))
    assert planner.fields_computed == 4


# ----- follower --------------------------------------------------------------------------------------
def test_follower_tracks_a_planned_route_to_the_goal(robot):
    layout = generate_layout(PRESETS["medium"], 4, robot, preset="medium")
    planner = RoutePlanner(layout.grid, robot.inscribed_radius_m)
    dock = next(p for p in layout.candidates if p.kind == "dock")
    aisle = next(p for p in layout.candidates if p.kind == "aisle")
    route = planner.route((dock.x_m, dock.y_m), (aisle.x_m, aisle.y_m))
    follower = RouteFollower(1, lookahead_m=1.75)
    follower.set_route(0, route)
    rng = np.random.default_rng(0)
    last_index, last_remaining = 0, np.inf
    for s in np.arange(0.0, route.length_m + 0.05, 0.07):
        s = min(s, route.length_m)
        xy = _point_at(route, np.array([s])) + rng.normal(0.0, 0.05, (1, 2))
        subgoal, remaining = follower.update(xy)
        assert follower.progress_index[0] >= last_index
        last_index = follower.progress_index[0]
        target = min(follower.progress_m[0] + 1.75, route.length_m)
        np.testing.assert_allclose(subgoal, _point_at(route, np.array([target])), atol=1e-9)
        assert abs(follower.progress_m[0] - s) < 0.2
        assert remaining[0] <= last_remaining + 0.15  # decreases, up to the noise
        last_remaining = remaining[0]
    subgoal, remaining = follower.update(route.points_m[-1:])
    np.testing.assert_allclose(subgoal[0], route.points_m[-1])
    assert remaining[0] < 1e-9
    assert follower.progress_index[0] == len(route.points_m) - 1
    assert follower.route_length_m[0] == pytest.approx(route.length_m)


def test_follower_subgoal_stays_lookahead_ahead_until_it_clamps():
    route = _polyline_route([(0.0, 0.0), (6.0, 0.0), (6.0, 4.0)])
    follower = RouteFollower(1, lookahead_m=1.5)
    follower.set_route(0, route)
    for s in np.linspace(0.0, route.length_m, 60):
        subgoal, remaining = follower.update(_point_at(route, np.array([s])))
        assert follower.progress_m[0] == pytest.approx(s, abs=0.051)
        expected = _point_at(route, np.array([min(follower.progress_m[0] + 1.5, route.length_m)]))
        np.testing.assert_allclose(subgoal, expected, atol=1e-9)
        # The nearest point may be behind the robot: up to twice half the spacing too long.
        assert remaining[0] == pytest.approx(route.length_m - s, abs=0.101)


def test_follower_progress_does_not_jump_to_the_parallel_leg_of_a_u_turn():
    route = _polyline_route([(0.0, 0.0), (10.0, 0.0), (10.0, 1.5), (0.0, 1.5)])
    follower = RouteFollower(1, lookahead_m=1.75, window_m=4.0)
    follower.set_route(0, route)
    for x in np.arange(0.0, 7.0, 0.1):
        xy = np.array([[x, 0.8]])  # strayed towards the second leg: nearer it than the first
        nearest_anywhere = route.points_m[np.argmin(np.linalg.norm(route.points_m - xy, axis=1))]
        assert nearest_anywhere[1] == 1.5  # so a global nearest-point search would jump
        follower.update(xy)
        progress_xy = route.points_m[follower.progress_index[0]]
        assert progress_xy[1] == 0.0
        assert abs(progress_xy[0] - x) < 0.11


def test_several_envs_match_separate_followers():
    routes = [
        _polyline_route([(0.0, 0.0), (1.0, 0.0)]),
        _polyline_route([(0.0, 0.0), (20.0, 0.0), (20.0, 15.0)], spacing_m=0.1),
        _polyline_route([(2.0, 2.0), (2.0, 6.0), (-3.0, 6.0)], spacing_m=0.07),
    ]
    together = RouteFollower(3)
    for env, route in enumerate(routes):  # short first, so the padded arrays have to grow
        together.set_route(env, route)
    alone = [RouteFollower(1) for _ in routes]
    for follower, route in zip(alone, routes, strict=True):
        follower.set_route(0, route)
    rng = np.random.default_rng(1)
    for t in np.linspace(0.0, 1.0, 80):
        xy = np.concatenate([_point_at(r, np.array([t * r.length_m])) for r in routes])
        xy += rng.normal(0.0, 0.1, xy.shape)
        subgoal, remaining = together.update(xy)
        for env, follower in enumerate(alone):
            sub_one, rem_one = follower.update(xy[env : env + 1])
            np.testing.assert_allclose(subgoal[env], sub_one[0])
            np.testing.assert_allclose(remaining[env], rem_one[0])
            assert together.progress_index[env] == follower.progress_index[0]
    # A new, longer route for one env resets only that env.
    together.set_route(0, routes[1])
    assert together.progress_index[0] == 0 and together.progress_index[1] > 0


def test_follower_needs_every_route_set():
    follower = RouteFollower(2)
    follower.set_route(0, _polyline_route([(0.0, 0.0), (1.0, 0.0)]))
    with pytest.raises(RuntimeError, match=r"\[1\]"):
        follower.update(np.zeros((2, 2)))
