from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from warehouse_mj.errors import UserError
from warehouse_mj.layout import PRESETS, generate_layout
from warehouse_mj.layout.types import Track
from warehouse_mj.obstacles.agvs import (
    AGVConfig,
    AGVSim,
    _circular_offset,
    oriented_boxes_overlap,
    rounded_track_path,
)
from warehouse_mj.obstacles.density import obstacle_counts

SEEDS = {"small": (0, 3, 6), "medium": (1, 4, 7), "large": (2, 5, 8)}


@pytest.fixture(scope="module")
def layouts(robot):
    return {
        (name, seed): generate_layout(PRESETS[name], seed, robot, preset=name)
        for name, seeds in SEEDS.items()
        for seed in seeds
    }


def _sim(layout, counts, num_envs=8, seed=0, cfg=None, keepout=None, keepout_radius_m=0.0) -> AGVSim:
    sim = AGVSim(layout, num_envs, counts, cfg)
    sim.reset(
        np.arange(num_envs), [np.random.default_rng([seed, i]) for i in range(num_envs)], keepout, keepout_radius_m
    )
    return sim


def _zone_occupancy(sim: AGVSim) -> list[tuple[np.ndarray, np.ndarray]]:
    """For each zone, whether an AGV of each of its two tracks is inside it (per env)."""
    out = []
    for z in sim.zones:
        inside = []
        for side, t in enumerate(z.tracks):
            mine = sim.track_of == t
            offset = _circular_offset(sim.arc_m[:, mine], z.arc_m[side], sim.paths[t].length_m)
            inside.append(np.any(np.abs(offset) < z.half_length_m, axis=1))
        out.append((inside[0], inside[1]))
    return out


def test_rounded_path_is_the_track_with_arcs_at_the_corners():
    r = 0.4
    track = Track("square", ((0.0, 0.0), (10.0, 0.0), (10.0, 6.0), (0.0, 6.0)))
    path = rounded_track_path(track, r, 0.02)
    assert path.length_m == pytest.approx(32.0 - (8.0 - 2.0 * math.pi) * r, abs=1e-9)
    steps = np.linalg.norm(np.diff(path.xy, axis=0), axis=1)
    assert steps.max() <= path.ds_m + 1e-9
    np.testing.assert_allclose(np.linalg.norm(path.tangent, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(path.xy[0], path.xy[-1])
    # The rounding cuts each corner by r (sqrt 2 - 1), and the path runs counter-clockwise here.
    corner_cut = np.linalg.norm(path.xy - np.array([10.0, 0.0]), axis=1).min()
    assert corner_cut == pytest.approx(r * (math.sqrt(2.0) - 1.0), abs=1e-3)
    xy, yaw = path.at(np.array([5.0, path.length_m + 5.0]))
    np.testing.assert_allclose(xy[0], xy[1])
    assert yaw[0] == pytest.approx(0.0, abs=1e-9)


def test_generated_tracks_cross_twice_per_pair(layouts, robot):
    for (name, _), layout in layouts.items():
        sim = AGVSim(layout, 1, tuple(1 for _ in layout.tracks))
        pairs = [z.tracks for z in sim.zones]
        expected = [(0, t) for t in range(1, len(layout.tracks)) for _ in range(2)]
        assert sorted(pairs) == expected, name
        cfg = sim.cfg
        for z in sim.zones:
            assert z.half_length_m >= cfg.half_diagonal_m + 0.5 * cfg.width_m + cfg.crossing_margin_m
            for side, t in enumerate(z.tracks):
                xy, _ = sim.paths[t].at(np.array(z.arc_m[side]))
                np.testing.assert_allclose(xy, z.center_xy, atol=1e-6)


def _run_and_check(sim: AGVSim, steps: int) -> dict[str, float]:
    """Step, checking every step that no two AGVs overlap and zones hold one track at a time."""
    cfg = sim.cfg
    pairs = np.array(list(itertools.combinations(range(sim.num_agvs), 2))).reshape(-1, 2)
    a, b = pairs[:, 0], pairs[:, 1]
    stats = {"waiting_stopped": 0, "min_center_distance": np.inf}
    for _ in range(steps):
        sim.step()
        if len(pairs):
            overlap = oriented_boxes_overlap(
                sim.xy[:, a], sim.yaw_rad[:, a], sim.xy[:, b], sim.yaw_rad[:, b], 0.5 * cfg.length_m, 0.5 * cfg.width_m
            )
            assert not overlap.any()
            distance = np.linalg.norm(sim.xy[:, a] - sim.xy[:, b], axis=-1).min()
            stats["min_center_distance"] = min(stats["min_center_distance"], distance)
        for in_a, in_b in _zone_occupancy(sim):
            assert not np.any(in_a & in_b)
        stats["waiting_stopped"] += int(np.sum(sim.waiting & (sim.speed_mps == 0.0)))
    return stats


@pytest.mark.parametrize("name", list(SEEDS))
def test_agvs_never_collide_at_the_highest_densities(layouts, name):
    waits = 0
    for seed in SEEDS[name]:
        layout = layouts[(name, seed)]
        high = obstacle_counts(layout, "high").agvs_per_track
        for counts in (high, tuple(c + 1 for c in high)):  # the table's high, and one more per track
            sim = _sim(layout, counts, num_envs=12, seed=seed)
            steps = 1500  # two and a half minutes
            stats = _run_and_check(sim, steps)
            assert stats["min_center_distance"] > sim.cfg.length_m
            waits += stats["waiting_stopped"]
            # Nobody deadlocks: every AGV drove most of the way its track's slowest AGV allows
            # (there is no overtaking, so a track's AGVs end up behind its slowest one).
            for t in range(len(counts)):
                mine = sim.track_of == t
                slowest = sim.cruise_speed_mps[:, mine].min(axis=1, keepdims=True)
                assert np.all(sim.odometer_m[:, mine] > 0.6 * slowest * steps * sim.dt_s)
    assert waits > 0  # reservations engage: some AGV stopped at a crossing and waited


def test_agvs_follow_their_tracks_within_speed_and_acceleration_limits(layouts):
    layout = layouts[("large", 2)]
    cfg = AGVConfig()
    sim = _sim(layout, (3, 2, 2), num_envs=6)
    trees = [cKDTree(p.xy) for p in sim.paths]
    # The tracks' own corner polylines (no rounding), densely sampled.
    corner_trees = [cKDTree(rounded_track_path(t, 0.0, 0.02).xy) for t in layout.tracks]
    lo, hi = cfg.speed_range_mps
    assert np.all((sim.cruise_speed_mps >= lo) & (sim.cruise_speed_mps <= hi))
    for step in range(900):
        v0 = sim.speed_mps.copy()
        sim.step()
        dv = sim.speed_mps - v0
        assert dv.max() <= cfg.accel_mps2 * sim.dt_s + 1e-9
        assert dv.min() >= -cfg.decel_mps2 * sim.dt_s - 1e-9
        assert np.all(sim.speed_mps <= sim.cruise_speed_mps + 1e-12) and np.all(sim.speed_mps >= 0.0)
        if step % 10:
            continue
        for t in range(len(layout.tracks)):
            mine = sim.track_of == t
            d, i = trees[t].query(sim.xy[:, mine].reshape(-1, 2))
            assert d.max() < 0.05
            tangent = sim.paths[t].tangent[i]
            heading = np.stack([np.cos(sim.yaw_rad[:, mine]), np.sin(sim.yaw_rad[:, mine])], -1).reshape(-1, 2)
            assert np.sum(tangent * heading, axis=1).min() > math.cos(0.1)
            d, _ = corner_trees[t].query(sim.xy[:, mine].reshape(-1, 2))
            assert d.max() < cfg.corner_radius_m * (math.sqrt(2.0) - 1.0) + 0.02
        speed = np.linalg.norm(sim.velocity_xy, axis=-1)
        np.testing.assert_allclose(speed, sim.speed_mps, atol=1e-9)


def test_a_lone_agv_laps_in_length_over_speed(layouts):
    layout = layouts[("medium", 1)]
    cfg = AGVConfig()
    sim = _sim(layout, (1, 0), num_envs=4)
    assert sim.zones == ()
    seconds = 120.0
    for _ in range(round(seconds / sim.dt_s)):
        sim.step()
    v = sim.cruise_speed_mps[:, 0]
    expected = v * seconds - v * v / (2.0 * cfg.accel_mps2)  # minus the time lost accelerating
    np.testing.assert_allclose(sim.odometer_m[:, 0], expected, rtol=0.01)
    laps = sim.odometer_m[:, 0] / sim.paths[0].length_m
    np.testing.assert_allclose(laps, expected / sim.paths[0].length_m, rtol=0.01)
    assert np.all(laps > 1.0)


def test_track_ahead_is_where_a_lone_agv_drives_round_its_corners(layouts):
    """With nothing ahead, the prediction is the simulation: from rest, and from cruise."""
    sim = _sim(layouts[("medium", 1)], (1, 0), num_envs=3)
    for warmup_steps in (0, 40):
        for _ in range(warmup_steps):
            sim.step()
        times_s = np.array([0.5, 2.0, 6.0, 15.0])
        predicted = sim.track_ahead_xy(times_s)
        assert predicted.shape == (3, 1, 4, 2)
        actual = []
        for step in range(1, round(times_s[-1] / sim.dt_s) + 1):
            sim.step()
            if np.any(np.isclose(step * sim.dt_s, times_s)):
                actual.append(sim.xy[:, 0].copy())
        # within the step's discretisation, while a straight-line guess leaves the track at its corners
        np.testing.assert_allclose(predicted[:, 0], np.stack(actual, axis=1), atol=0.1)
    turned = (np.ptp(predicted[:, 0, :, 0], axis=1) > 1.0) & (np.ptp(predicted[:, 0, :, 1], axis=1) > 1.0)
    assert turned.any()  # an AGV's predicted way spans both axes: it went round a corner


def test_reset_respects_keepout_spacing_and_zones(layouts):
    layout = layouts[("small", 0)]
    cfg = AGVConfig()
    poses = np.array([[p.x_m, p.y_m] for p in layout.candidates])
    # Keep out around a point on the track: the main aisle, where the robot may start.
    num_envs = 16
    x0, y0 = layout.tracks[0].points_m[0]
    on_track = np.repeat(np.array([[[x0 + 6.0, y0]]]), num_envs, axis=0)
    keepout = np.concatenate([on_track, poses[np.arange(num_envs) % len(poses), None, :]], axis=1)
    for seed in range(4):
        sim = _sim(layout, (3, 2), num_envs=num_envs, seed=seed, keepout=keepout, keepout_radius_m=2.0)
        distance = np.linalg.norm(sim.xy[:, :, None, :] - keepout[:, None, :, :], axis=-1)
        assert distance.min() > 2.0 + cfg.half_diagonal_m
        for in_a, in_b in _zone_occupancy(sim):
            assert not in_a.any() and not in_b.any()
        ahead = (sim.arc_m[:, sim.leader] - sim.arc_m) % sim._track_length
        assert ahead.min() >= cfg.spacing_m - 1e-9
        np.testing.assert_array_equal(sim.previous_xy, sim.xy)
        np.testing.assert_array_equal(sim.previous_yaw_rad, sim.yaw_rad)
        assert np.all(sim.speed_mps == 0.0)


def test_same_inputs_same_motion_and_batch_independence(layouts):
    layout = layouts[("large", 5)]
    batch = _sim(layout, (2, 1, 1), num_envs=8, seed=11)
    again = _sim(layout, (2, 1, 1), num_envs=8, seed=11)
    alone = AGVSim(layout, 1, (2, 1, 1))
    alone.reset(np.array([0]), [np.random.default_rng([11, 6])])
    for _ in range(600):
        batch.step()
        again.step()
        alone.step()
    np.testing.assert_array_equal(batch.xy, again.xy)
    np.testing.assert_array_equal(batch.yaw_rad, again.yaw_rad)
    np.testing.assert_array_equal(batch.xy[6], alone.xy[0])
    np.testing.assert_array_equal(batch.holding[6], alone.holding[0])


def test_reset_touches_only_the_given_envs(layouts):
    sim = _sim(layouts[("medium", 1)], (2, 1), num_envs=3)
    for _ in range(50):
        sim.step()
    before = sim.xy.copy()
    sim.reset(np.array([1]), [np.random.default_rng(42)])
    np.testing.assert_array_equal(sim.xy[[0, 2]], before[[0, 2]])
    assert np.all(sim.speed_mps[1] == 0.0) and np.all(sim.holding[1] == -1)


def test_oriented_box_overlap():
    c = np.zeros(2)
    assert oriented_boxes_overlap(c, 0.0, np.array([0.89, 0.0]), 0.0, 0.45, 0.3)
    assert not oriented_boxes_overlap(c, 0.0, np.array([0.91, 0.0]), 0.0, 0.45, 0.3)
    assert not oriented_boxes_overlap(c, 0.0, np.array([0.0, 0.61]), 0.0, 0.45, 0.3)
    # Turned by 90 degrees the other box reaches 0.3 along x: 0.45 + 0.3.
    assert oriented_boxes_overlap(c, 0.0, np.array([0.74, 0.0]), math.pi / 2, 0.45, 0.3)
    assert not oriented_boxes_overlap(c, 0.0, np.array([0.76, 0.0]), math.pi / 2, 0.45, 0.3)
    # Side by side just apart along x; turning the second one swings a corner into the first.
    assert not oriented_boxes_overlap(c, 0.0, np.array([0.92, 0.35]), 0.0, 0.45, 0.3)
    assert oriented_boxes_overlap(c, 0.0, np.array([0.92, 0.35]), 0.6, 0.45, 0.3)
    assert not oriented_boxes_overlap(c, 0.0, np.array([0.92, 0.35]), -0.6, 0.45, 0.3)


def test_crossings_too_close_together_are_refused(layouts):
    base = layouts[("small", 0)]
    square = Track("a", ((0.0, 0.0), (12.0, 0.0), (12.0, 12.0), (0.0, 12.0)))
    narrow = Track("b", ((5.5, -3.0), (6.5, -3.0), (6.5, 3.0), (5.5, 3.0)))  # crosses a 1 m apart
    layout = dataclasses.replace(base, tracks=(square, narrow))
    with pytest.raises(UserError, match="apart"):
        AGVSim(layout, 1, (1, 1))
    AGVSim(layout, 1, (1, 0))  # no AGV on b: no crossing to manage
    beside = Track("c", ((0.5, 0.8), (11.0, 0.8), (11.0, 11.0), (0.5, 11.0)))  # 0.8 m from a, never crossing
    layout = dataclasses.replace(base, tracks=(square, beside))
    with pytest.raises(UserError, match="without crossing"):
        AGVSim(layout, 1, (1, 1))


@pytest.mark.parametrize(
    "change",
    [
        {"length_m": 0.0},
        {"width_m": 2.0},
        {"speed_range_mps": (1.5, 0.8)},
        {"decel_mps2": -1.0},
        {"min_gap_m": -0.1},
    ],
)
def test_bad_configs_are_refused(layouts, change):
    with pytest.raises(UserError, match="AGVConfig"):
        AGVSim(layouts[("small", 0)], 1, (1, 1), AGVConfig(**change))


def test_bad_counts_are_refused(layouts):
    layout = layouts[("small", 0)]
    with pytest.raises(UserError, match="tracks"):
        AGVSim(layout, 1, (1,))
    with pytest.raises(UserError, match="non-negative"):
        AGVSim(layout, 1, (1, -1))
    with pytest.raises(UserError, match="too short"):
        AGVSim(layout, 1, (40, 1))
