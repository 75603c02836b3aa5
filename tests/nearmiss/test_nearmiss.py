"""Near-miss module: known answers on hand-built scenes, ray-cast analytically from the robot's lidar."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from warehouse_mj.errors import UserError
from warehouse_mj.nearmiss import (
    PRESET_NAMES,
    NearMissConfig,
    NearMissEvents,
    NearMissMonitor,
    analyze_log,
    footprint_clearance_m,
    minimum_safe_distance_m,
    near_miss_penalty,
    scan_points,
    time_to_collision_s,
)
from warehouse_mj.robot import RobotSpec

Segment = tuple[tuple[float, float], tuple[float, float]]
Circle = tuple[tuple[float, float], float]


def cast(
    robot: RobotSpec,
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
    walls: tuple[Segment, ...] = (),
    circles: tuple[Circle, ...] = (),
) -> np.ndarray:
    """Ranges of the robot's beams from ``pose`` (world x, y, yaw) against world segments and circles.

    No hit gives -1, as MuJoCo's rangefinder does.
    """
    x, y, yaw = pose
    origin = np.array([x + robot.lidar_x_m * math.cos(yaw), y + robot.lidar_x_m * math.sin(yaw)])
    angles = yaw + robot.beam_angles_rad()
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    best = np.full(len(angles), np.inf)
    for a, b in walls:
        a_, e = np.asarray(a, float), np.asarray(b, float) - np.asarray(a, float)
        ao = a_ - origin
        denom = d[:, 0] * e[1] - d[:, 1] * e[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (ao[0] * e[1] - ao[1] * e[0]) / denom
            s = (ao[0] * d[:, 1] - ao[1] * d[:, 0]) / denom
        hit = (np.abs(denom) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1)
        best = np.where(hit, np.minimum(best, t), best)
    for centre, radius in circles:
        oc = np.asarray(centre, float) - origin
        tca = d @ oc
        miss2 = oc @ oc - tca**2
        thc = np.sqrt(np.maximum(radius**2 - miss2, 0.0))
        t = tca - thc
        hit = (miss2 <= radius**2) & (t > 0)
        best = np.where(hit, np.minimum(best, t), best)
    return np.where(np.isfinite(best), best, -1.0)


def long_wall(x0: float, y0: float, x1: float, y1: float) -> Segment:
    return ((x0, y0), (x1, y1))


@pytest.fixture(scope="module")
def cfg() -> NearMissConfig:
    return NearMissConfig.load("default")


@pytest.fixture(scope="module")
def dt_s(robot: RobotSpec) -> float:
    return 1.0 / robot.lidar_rate_hz


def run_two_scans(
    robot: RobotSpec,
    cfg: NearMissConfig,
    dt_s: float,
    first: np.ndarray,
    second: np.ndarray,
    speed_mps: float = 0.0,
    yaw_rate_radps: float = 0.0,
):
    monitor = NearMissMonitor(cfg, robot, num_envs=1, dt_s=dt_s)
    monitor.update(first[None], np.array([speed_mps]), np.array([yaw_rate_radps]))
    return monitor.update(second[None], np.array([speed_mps]), np.array([yaw_rate_radps]))


# ----- formulas ---------------------------------------------------------------------------------


def test_msd_formula_values(cfg: NearMissConfig) -> None:
    # default: t_r 0.3 s, buffer 0.3 m; a_dec 2 m/s^2 given explicitly here.
    msd = minimum_safe_distance_m(np.array([0.0, 1.0, 1.0, -1.0, 1.0]), np.array([0.0, 0.0, 1.6, 0.0, -2.0]), 2.0, cfg)
    expected = [
        0.3,  # standing still: only the buffer
        0.3 + 0.25 + 0.3,  # v t_r + v^2 / (2 a) + d_buffer
        0.3 + 0.25 + 1.6 * (0.3 + 0.5) + 0.3,  # + v_o (t_r + v / a)
        0.3,  # reversing counts as standing still
        0.3 + 0.25 + 0.3,  # an obstacle moving away does not shrink the envelope
    ]
    np.testing.assert_allclose(msd, expected)


def test_msd_refuses_a_robot_that_cannot_brake(cfg: NearMissConfig) -> None:
    with pytest.raises(ValueError, match="decel"):
        minimum_safe_distance_m(1.0, 0.0, 0.0, cfg)


def test_time_to_collision() -> None:
    ttc = time_to_collision_s(np.array([2.0, 2.0, 2.0, 0.0, np.inf]), np.array([1.0, 0.0, -1.0, 1.0, 0.0]))
    np.testing.assert_array_equal(ttc, [2.0, np.inf, np.inf, 0.0, np.inf])


def test_penalty_only_inside_msd_or_ttc_limit(cfg: NearMissConfig) -> None:
    clearance = np.array([1.0, 0.4, 1.0, np.inf, 0.0, 0.4])
    msd = np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.3])
    ttc = np.array([np.inf, np.inf, 1.5, np.inf, np.inf, cfg.ttc_limit_s])
    penalty = near_miss_penalty(clearance, msd, ttc, cfg)
    a, b = cfg.alpha, cfg.beta_per_m
    np.testing.assert_allclose(penalty, [0.0, a * math.exp(-b * 0.4), a * math.exp(-b * 1.0), 0.0, a, 0.0])


# ----- geometry ---------------------------------------------------------------------------------


def test_footprint_clearance_is_surface_to_surface(robot: RobotSpec) -> None:
    hx, hy = robot.footprint_half_extents_m
    points = np.array([[0.0, 0.0], [hx + 0.5, 0.0], [0.0, -(hy + 0.2)], [hx + 0.3, hy + 0.4], [hx, hy]])
    np.testing.assert_allclose(footprint_clearance_m(points, (hx, hy)), [0.0, 0.5, 0.2, 0.5, 0.0])


def test_scan_points_drop_invalid_beams(robot: RobotSpec) -> None:
    ranges = np.array([[1.0, -1.0, np.nan, np.inf, 0.0, robot.lidar_range_min_m / 2, robot.lidar_range_max_m + 1]])
    angles = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    points, valid = scan_points(ranges, angles, (0.1, 0.0), robot.lidar_range_min_m, robot.lidar_range_max_m)
    assert points.shape == (1, 7, 2)
    np.testing.assert_array_equal(valid, [[True, False, False, False, False, False, False]])
    np.testing.assert_allclose(points[0, 0], [1.1, 0.0])
    assert np.isnan(points[0, 1:]).all()


def test_wall_ahead_clearance(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    hx, hy = robot.footprint_half_extents_m
    monitor = NearMissMonitor(cfg, robot, num_envs=2, dt_s=dt_s)
    ranges = np.stack(
        [cast(robot, walls=(long_wall(2.0, -20, 2.0, 20),)), cast(robot, walls=(long_wall(-20, -1.0, 20, -1.0),))]
    )
    state = monitor.update(ranges, np.zeros(2), np.zeros(2))
    np.testing.assert_allclose(state.clearance_m, [2.0 - hx, 1.0 - hy], atol=0.01)
    np.testing.assert_array_equal(state.penalty, [0.0, 0.0])  # far away and standing still


def test_invalid_beams_are_ignored(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    hx, _ = robot.footprint_half_extents_m
    clean = cast(robot, walls=(long_wall(1.0, -20, 1.0, 20),))
    noisy = clean.copy()
    noisy[0] = robot.lidar_range_min_m / 2  # would read as something inside the robot
    noisy[1] = -1.0
    noisy[2] = np.nan
    noisy[3] = np.inf
    noisy[-1] = robot.lidar_range_max_m + 1.0
    noisy[180] = 0.0
    monitor = NearMissMonitor(cfg, robot, num_envs=1, dt_s=dt_s)
    state = monitor.update(noisy[None], np.zeros(1), np.zeros(1))
    assert state.clearance_m[0] == pytest.approx(1.0 - hx, abs=0.01)
    assert state.nearest_beam[0] not in (0, 1, 2, 3, 180, len(clean) - 1)


def test_all_invalid_scan_gives_no_obstacle(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    monitor = NearMissMonitor(cfg, robot, num_envs=2, dt_s=dt_s)
    ranges = np.full((2, robot.lidar_beams), -1.0)
    ranges[1] = np.nan
    for _ in range(2):
        state = monitor.update(ranges, np.array([1.0, 0.5]), np.array([0.0, 1.0]))
        np.testing.assert_array_equal(state.clearance_m, [np.inf, np.inf])
        np.testing.assert_array_equal(state.penalty, [0.0, 0.0])
        np.testing.assert_array_equal(state.nearest_beam, [-1, -1])
        np.testing.assert_array_equal(state.ttc_s, [np.inf, np.inf])
        np.testing.assert_array_equal(state.closing_speed_mps, [0.0, 0.0])
        np.testing.assert_array_equal(state.obstacle_closing_speed_mps, [0.0, 0.0])
        assert not state.in_danger.any()


# ----- obstacle motion from consecutive scans ---------------------------------------------------


@pytest.mark.parametrize("bearing_deg", [0.0, 30.0, 90.0, 180.0, 250.0])
@pytest.mark.parametrize("speed_mps", [0.5, 1.5])
def test_approaching_obstacle_closing_speed_and_ttc(
    robot: RobotSpec, cfg: NearMissConfig, dt_s: float, bearing_deg: float, speed_mps: float
) -> None:
    """A person (0.25 m circle) walks straight at a stationary robot: v_o and TTC within 10%."""
    direction = np.array([math.cos(math.radians(bearing_deg)), math.sin(math.radians(bearing_deg))])
    start = 2.0 * direction
    end = start - speed_mps * dt_s * direction
    state = run_two_scans(
        robot, cfg, dt_s, cast(robot, circles=((tuple(start), 0.25),)), cast(robot, circles=((tuple(end), 0.25),))
    )
    # The truth: how fast the clearance between the footprint and the circle shrinks.
    half = robot.footprint_half_extents_m
    clearance_end = float(footprint_clearance_m(end, half)) - 0.25
    truth_mps = (float(footprint_clearance_m(start, half)) - 0.25 - clearance_end) / dt_s
    assert truth_mps > 0.9 * speed_mps
    assert state.clearance_m[0] == pytest.approx(clearance_end, abs=0.01)
    assert state.obstacle_closing_speed_mps[0] == pytest.approx(truth_mps, rel=0.1)
    assert state.closing_speed_mps[0] == pytest.approx(truth_mps, rel=0.1)
    assert state.ttc_s[0] == pytest.approx(clearance_end / truth_mps, rel=0.1)
    np.testing.assert_allclose(state.obstacle_velocity_mps[0], -speed_mps * direction, atol=0.1 * speed_mps)


def test_head_on_robot_and_obstacle_add_up(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    """Robot at 1 m/s toward a person walking at 1 m/s toward it: v_o 1, closing speed 2."""
    first = cast(robot, pose=(0.0, 0.0, 0.0), circles=(((3.0, 0.0), 0.25),))
    second = cast(robot, pose=(1.0 * dt_s, 0.0, 0.0), circles=(((3.0 - 1.0 * dt_s, 0.0), 0.25),))
    state = run_two_scans(robot, cfg, dt_s, first, second, speed_mps=1.0)
    assert state.obstacle_closing_speed_mps[0] == pytest.approx(1.0, rel=0.1)
    assert state.closing_speed_mps[0] == pytest.approx(2.0, rel=0.1)
    assert state.ttc_s[0] == pytest.approx(state.clearance_m[0] / 2.0, rel=0.1)


def test_stationary_robot_next_to_static_wall(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    scan = cast(robot, walls=(long_wall(-20, 0.6, 20, 0.6),))
    state = run_two_scans(robot, cfg, dt_s, scan, scan)
    assert state.obstacle_closing_speed_mps[0] < 0.01
    assert np.abs(state.obstacle_velocity_mps[0]).max() < 0.01
    assert state.closing_speed_mps[0] == 0.0
    assert state.ttc_s[0] == np.inf


@pytest.mark.parametrize("wall_y_m", [0.4, 0.7, -1.2])
def test_driving_along_a_wall_is_not_an_approach(
    robot: RobotSpec, cfg: NearMissConfig, dt_s: float, wall_y_m: float
) -> None:
    wall = (long_wall(-20, wall_y_m, 20, wall_y_m),)
    first = cast(robot, pose=(0.0, 0.0, 0.0), walls=wall)
    second = cast(robot, pose=(1.0 * dt_s, 0.0, 0.0), walls=wall)
    state = run_two_scans(robot, cfg, dt_s, first, second, speed_mps=1.0)
    assert state.obstacle_closing_speed_mps[0] < 0.1
    assert state.closing_speed_mps[0] < 0.1
    # The closest patch stays beside the robot: no phantom speed along the wall either.
    assert np.abs(state.obstacle_velocity_mps[0]).max() < 0.1


def test_driving_toward_a_wall(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    wall = (long_wall(1.5, -20, 1.5, 20),)
    first = cast(robot, pose=(0.0, 0.0, 0.0), walls=wall)
    second = cast(robot, pose=(1.0 * dt_s, 0.0, 0.0), walls=wall)
    state = run_two_scans(robot, cfg, dt_s, first, second, speed_mps=1.0)
    assert state.obstacle_closing_speed_mps[0] < 0.1
    assert state.closing_speed_mps[0] == pytest.approx(1.0, abs=0.1)
    assert state.ttc_s[0] == pytest.approx(state.clearance_m[0], rel=0.1)
    # MSD with the robot's own deceleration, never a copied constant.
    expected = minimum_safe_distance_m(1.0, 0.0, robot.max_decel_mps2, cfg)
    assert state.msd_m[0] == pytest.approx(float(expected), abs=0.05)


def test_reversing_toward_a_wall_closes(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    wall = (long_wall(-1.5, -20, -1.5, 20),)
    first = cast(robot, pose=(0.0, 0.0, 0.0), walls=wall)
    second = cast(robot, pose=(-0.5 * dt_s, 0.0, 0.0), walls=wall)
    state = run_two_scans(robot, cfg, dt_s, first, second, speed_mps=-0.5)
    assert state.closing_speed_mps[0] == pytest.approx(0.5, abs=0.05)
    assert state.obstacle_closing_speed_mps[0] < 0.05


def test_turning_in_place_next_to_a_rack(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    """Ego-rotation is taken out: a rack does not come alive when the robot turns."""
    rack = (long_wall(-20, 0.6, 20, 0.6),)
    yaw_rate = 1.5
    first = cast(robot, pose=(0.0, 0.0, 0.0), walls=rack)
    second = cast(robot, pose=(0.0, 0.0, yaw_rate * dt_s), walls=rack)
    state = run_two_scans(robot, cfg, dt_s, first, second, yaw_rate_radps=yaw_rate)
    assert state.obstacle_closing_speed_mps[0] < 0.1
    # ... but the front-left corner swings toward the rack, and that is closing.
    assert state.closing_speed_mps[0] > 0.1


def test_robot_driving_away_is_not_credited(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    """A person follows the robot faster than it drives: the closing speed is the person's, not the
    difference (conservative: the robot's escape is not counted on).
    """
    first = cast(robot, pose=(0.0, 0.0, 0.0), circles=(((-1.5, 0.0), 0.25),))
    second = cast(robot, pose=(1.0 * dt_s, 0.0, 0.0), circles=(((-1.5 + 1.5 * dt_s, 0.0), 0.25),))
    state = run_two_scans(robot, cfg, dt_s, first, second, speed_mps=1.0)
    assert state.obstacle_closing_speed_mps[0] == pytest.approx(1.5, rel=0.1)
    assert state.closing_speed_mps[0] == pytest.approx(1.5, rel=0.1)


def test_static_wall_under_lidar_noise(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    """The nominal randomization's lidar (1 cm noise, 1% lost beams) does not make a wall walk."""
    rng = np.random.default_rng(7)
    clean = cast(robot, walls=(long_wall(-20, 0.65, 20, 0.65),))
    trials = 32
    scans = clean + rng.normal(0.0, 0.01, (2, trials, len(clean)))
    scans[rng.random(scans.shape) < 0.01] = -1.0
    monitor = NearMissMonitor(cfg, robot, num_envs=trials, dt_s=dt_s)
    monitor.update(scans[0], np.zeros(trials), np.zeros(trials))
    state = monitor.update(scans[1], np.zeros(trials), np.zeros(trials))
    assert np.mean(state.obstacle_closing_speed_mps) < 0.03
    assert np.max(state.obstacle_closing_speed_mps) < 0.15
    np.testing.assert_allclose(state.clearance_m, 0.65 - robot.footprint_half_extents_m[1], atol=0.04)


def test_obstacle_approaching_weighs_more_than_a_rack(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    """Same shape, same final clearance: the one walking toward the robot gets the penalty."""
    hx, _ = robot.footprint_half_extents_m
    final = (hx + 0.45 + 0.3, 0.0)  # clearance 0.45 m: outside the rack's MSD of 0.3 m at rest
    monitor = NearMissMonitor(cfg, robot, num_envs=2, dt_s=dt_s)
    first = np.stack(
        [cast(robot, circles=((final, 0.3),)), cast(robot, circles=(((final[0] + 1.0 * dt_s, 0.0), 0.3),))]
    )
    second = np.stack([cast(robot, circles=((final, 0.3),)), cast(robot, circles=((final, 0.3),))])
    monitor.update(first, np.zeros(2), np.zeros(2))
    state = monitor.update(second, np.zeros(2), np.zeros(2))
    np.testing.assert_allclose(state.clearance_m, [0.45, 0.45], atol=0.01)
    rack, person = 0, 1
    assert state.msd_m[person] > state.msd_m[rack] + 0.2
    assert state.penalty[rack] == 0.0
    assert state.penalty[person] == pytest.approx(cfg.alpha * math.exp(-cfg.beta_per_m * 0.45), rel=0.05)
    assert state.in_danger.tolist() == [False, True]


def test_robots_are_independent_and_reset_forgets(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    scenes = [
        (cast(robot, circles=(((2.0, 0.0), 0.25),)), cast(robot, circles=(((1.9, 0.0), 0.25),))),
        (cast(robot, walls=(long_wall(-20, 0.8, 20, 0.8),)), cast(robot, walls=(long_wall(-20, 0.8, 20, 0.8),))),
        (cast(robot, circles=(((0.0, -1.5), 0.3),)), cast(robot, circles=(((0.0, -1.35), 0.3),))),
    ]
    together = NearMissMonitor(cfg, robot, num_envs=3, dt_s=dt_s)
    together.update(np.stack([s[0] for s in scenes]), np.zeros(3), np.zeros(3))
    joint = together.update(np.stack([s[1] for s in scenes]), np.zeros(3), np.zeros(3))
    for i, (first, second) in enumerate(scenes):
        alone = run_two_scans(robot, cfg, dt_s, first, second)
        assert joint.obstacle_closing_speed_mps[i] == pytest.approx(alone.obstacle_closing_speed_mps[0], abs=1e-9)
        assert joint.penalty[i] == pytest.approx(alone.penalty[0], abs=1e-12)
    np.testing.assert_allclose(joint.obstacle_closing_speed_mps, [1.0, 0.0, 1.5], rtol=0.1, atol=0.01)

    together.reset(np.array([0]))
    again = together.update(np.stack([s[0] for s in scenes]), np.zeros(3), np.zeros(3))
    assert again.obstacle_closing_speed_mps[0] == 0.0  # no previous scan after the reset
    assert again.obstacle_closing_speed_mps[2] == 0.0  # moved away: not closing
    assert np.linalg.norm(again.obstacle_velocity_mps[2]) > 1.0  # ... but still seen to move


def test_monitor_checks_shapes(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    monitor = NearMissMonitor(cfg, robot, num_envs=2, dt_s=dt_s)
    with pytest.raises(ValueError, match="ranges_m"):
        monitor.update(np.ones((2, robot.lidar_beams - 1)), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="speed_mps"):
        monitor.update(np.ones((2, robot.lidar_beams)), np.zeros(3), np.zeros(2))
    with pytest.raises(UserError, match="dt_s"):
        NearMissMonitor(cfg, robot, num_envs=2, dt_s=0.0)


# ----- events -----------------------------------------------------------------------------------


def run_events(cfg: NearMissConfig, clearances: list[float], collided: list[bool] | None = None) -> NearMissEvents:
    events = NearMissEvents(1, cfg)
    hits = collided or [False] * len(clearances)
    for c, hit in zip(clearances, hits, strict=True):
        events.update(np.array([c]), np.array([hit]))
    return events


def test_events_counted_once_per_visit(cfg: NearMissConfig) -> None:
    events = NearMissEvents(1, cfg)
    completed = [
        int(events.update(np.array([c]), np.array([False]))[0])
        for c in (1.0, 0.5, 0.25, 0.2, 0.28, 0.32, 0.4, 0.25, 0.5)
    ]
    # 0.32 is inside the hysteresis band: the first visit ends at 0.4, the second at 0.5.
    assert completed == [0, 0, 0, 0, 0, 0, 1, 0, 1]
    assert events.counts.tolist() == [2]
    assert events.finish(np.array([0])).tolist() == [0]


def test_events_hysteresis(cfg: NearMissConfig) -> None:
    events = run_events(cfg, [0.29, 0.31, 0.29, 0.31, 0.29, 1.0])
    assert events.counts.tolist() == [1]


def test_events_collision_during_visit_counts_zero(cfg: NearMissConfig) -> None:
    events = run_events(cfg, [1.0, 0.2, 0.0, 0.1, 0.5], [False, False, True, False, False])
    assert events.counts.tolist() == [0]
    assert events.finish(None).tolist() == [0]
    # A collision in one visit does not spoil the next one.
    events.update(np.array([0.2]), np.array([False]))
    events.update(np.array([0.6]), np.array([False]))
    assert events.counts.tolist() == [1]


def test_events_finish_while_in_zone(cfg: NearMissConfig) -> None:
    events = NearMissEvents(3, cfg)
    events.update(np.array([0.2, 0.2, 1.0]), np.array([False, True, False]))
    done = events.finish(np.array([0, 1, 2]))
    assert done.tolist() == [1, 0, 0]
    assert events.counts.tolist() == [1, 0, 0]
    assert events.finish(np.array([0])).tolist() == [0, 0, 0]  # closing twice adds nothing
    events.reset(np.array([0]))
    assert events.counts.tolist() == [0, 0, 0]
    assert not events.in_zone.any()


def test_events_finish_only_the_given_envs(cfg: NearMissConfig) -> None:
    events = NearMissEvents(2, cfg)
    events.update(np.array([0.2, 0.2]), np.array([False, False]))
    assert events.finish(np.array([1])).tolist() == [0, 1]
    assert events.in_zone.tolist() == [True, False]
    assert events.update(np.array([0.5, 0.5]), np.array([False, False])).tolist() == [1, 0]


# ----- configuration ----------------------------------------------------------------------------


def test_presets_load_and_rank(robot: RobotSpec) -> None:
    assert set(PRESET_NAMES) == {"default", "day_shift", "night_shift"}
    configs = {name: NearMissConfig.load(name) for name in PRESET_NAMES}
    speeds = np.linspace(0.0, robot.max_linear_speed_mps, 7)

    def msd(name: str) -> np.ndarray:
        return minimum_safe_distance_m(speeds, 1.0, robot.max_decel_mps2, configs[name])

    assert (msd("day_shift") > msd("default")).all()
    assert (msd("default") > msd("night_shift")).all()
    assert configs["day_shift"].ttc_limit_s > configs["default"].ttc_limit_s > configs["night_shift"].ttc_limit_s
    assert configs["default"].event_clearance_m == 0.3  # the paper's threshold, read as clearance


def test_load_user_file(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text("alpha: 2\nbeta_per_m: 1.5\nreaction_time_s: 0.2\nbuffer_m: 0.1\nttc_limit_s: 1\n")
    cfg = NearMissConfig.load(str(path))
    assert cfg.alpha == 2.0 and isinstance(cfg.alpha, float)
    assert cfg.event_hysteresis_m == 0.05


GOOD = {"alpha": 1.0, "beta_per_m": 3.0, "reaction_time_s": 0.3, "buffer_m": 0.3, "ttc_limit_s": 2.0}


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"bufer_m": 0.3}, ["bufer_m", "unknown"]),
        ({"alpha": -1.0}, ["alpha", ">= 0"]),
        ({"alpha": "big"}, ["alpha", "number"]),
        ({"alpha": True}, ["alpha", "number"]),
        ({"beta_per_m": float("nan")}, ["beta_per_m", "finite"]),
        ({"ttc_limit_s": float("inf")}, ["ttc_limit_s", "finite"]),
        ({"cluster_gap_m": 0.0}, ["cluster_gap_m", "positive"]),
        ({"buffer_m": None}, ["buffer_m", "number"]),
    ],
)
def test_bad_values(changes: dict, words: list[str]) -> None:
    with pytest.raises(UserError) as info:
        NearMissConfig.from_dict({**GOOD, **changes}, source="my.yaml")
    message = str(info.value)
    assert "\n" not in message
    for word in ["my.yaml", *words]:
        assert word in message


def test_missing_key() -> None:
    values = dict(GOOD)
    del values["ttc_limit_s"]
    with pytest.raises(UserError, match=r"my\.yaml: missing key ttc_limit_s"):
        NearMissConfig.from_dict(values, source="my.yaml")


def test_direct_construction_is_checked() -> None:
    with pytest.raises(UserError, match="reaction_time_s"):
        NearMissConfig(**{**GOOD, "reaction_time_s": -0.1})


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("alpha: [1, 2\n", ["not valid YAML", "line"]),
        ("", ["missing keys"]),  # an empty file is an empty mapping (warehouse_mj.presets)
        ("- 1\n- 2\n", ["mapping"]),
        ("alpha: 1.0\nbeta_per_m: oops\nreaction_time_s: 0.3\nbuffer_m: 0.3\nttc_limit_s: 2\n", ["beta_per_m"]),
        ("alpha: .nan\nbeta_per_m: 3\nreaction_time_s: 0.3\nbuffer_m: 0.3\nttc_limit_s: 2\n", ["alpha", "finite"]),
    ],
)
def test_bad_files(tmp_path: Path, content: str, words: list[str]) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(content)
    with pytest.raises(UserError) as info:
        NearMissConfig.load(str(path))
    message = str(info.value)
    assert "\n" not in message
    for word in [str(path), *words]:
        assert word in message


def test_missing_file_and_unknown_preset(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="cannot read") as info:
        NearMissConfig.load(str(tmp_path / "absent.yaml"))
    assert "\n" not in str(info.value)
    with pytest.raises(UserError, match="unknown near-miss preset 'weekend'") as info:
        NearMissConfig.load("weekend")
    assert "default" in str(info.value) and "\n" not in str(info.value)


# ----- recorded logs ----------------------------------------------------------------------------


def test_analyze_log(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    """A person walks at 1 m/s toward a robot driving at 0.5 m/s: a log as a real robot would record."""
    steps = 12
    ranges = np.stack(
        [
            cast(robot, pose=(0.5 * dt_s * t, 0.0, 0.0), circles=(((3.5 - 1.0 * dt_s * t, 0.0), 0.25),))
            for t in range(steps)
        ]
    )
    out = analyze_log(ranges, np.full(steps, 0.5), np.zeros(steps), dt_s, robot, cfg)
    for key in ("clearance_m", "closing_speed_mps", "obstacle_closing_speed_mps", "ttc_s", "msd_m", "penalty"):
        assert out[key].shape == (steps,)
    assert out["in_danger"].dtype == bool
    assert out["obstacle_closing_speed_mps"][0] == 0.0  # nothing to difference against yet
    # One-step differences carry the beams' sampling noise (a few cm of surface per beam at 3 m):
    # each step within 20%, the median within 5%.
    np.testing.assert_allclose(out["obstacle_closing_speed_mps"][1:], 1.0, rtol=0.2)
    assert np.median(out["obstacle_closing_speed_mps"][1:]) == pytest.approx(1.0, rel=0.05)
    assert np.median(out["closing_speed_mps"][1:]) == pytest.approx(1.5, rel=0.05)
    assert (np.diff(out["clearance_m"]) < 0).all()
    assert out["penalty"][-1] > out["penalty"][1] > 0.0  # TTC below the limit well before the MSD


def test_analyze_log_refuses_mismatched_arrays(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    ranges = np.ones((5, robot.lidar_beams))
    with pytest.raises(UserError, match="ranges"):
        analyze_log(np.ones((5, 10)), np.zeros(5), np.zeros(5), dt_s, robot, cfg)
    with pytest.raises(UserError, match="speed_mps"):
        analyze_log(ranges, np.zeros(4), np.zeros(5), dt_s, robot, cfg)
    with pytest.raises(UserError, match="yaw_rate_radps"):
        analyze_log(ranges, np.zeros(5), np.full(5, np.nan), dt_s, robot, cfg)
    with pytest.raises(UserError, match="dt_s"):
        analyze_log(ranges, np.zeros(5), np.zeros(5), -0.1, robot, cfg)


def test_partial_field_of_view_scanner(robot: RobotSpec, cfg: NearMissConfig, dt_s: float) -> None:
    """A 270-degree scanner (windows clamped at the scan's edges, not wrapped): tracking works at an edge."""
    import dataclasses

    fov = dataclasses.replace(
        robot, lidar_beams=271, lidar_angle_min_rad=math.radians(-135.0), lidar_angle_increment_rad=math.radians(1.0)
    )
    # A person walking at the robot from 130 degrees, 5 beams from the scan's last, whose
    # matching windows run past the edge; a rack far away across the first beams.
    direction = np.array([math.cos(math.radians(130.0)), math.sin(math.radians(130.0))])
    start, speed_mps = 1.5 * direction, 1.0
    end = start - speed_mps * dt_s * direction
    rack = long_wall(-2.0, -3.0, 2.0, -3.0)
    first = cast(fov, circles=((tuple(start), 0.25),), walls=(rack,))
    second = cast(fov, circles=((tuple(end), 0.25),), walls=(rack,))
    state = run_two_scans(fov, cfg, dt_s, first, second)
    half = fov.footprint_half_extents_m
    clearance_end = float(footprint_clearance_m(end, half)) - 0.25
    truth_mps = (float(footprint_clearance_m(start, half)) - 0.25 - clearance_end) / dt_s
    assert state.nearest_beam[0] > 240  # the person, near the last beam
    assert state.clearance_m[0] == pytest.approx(clearance_end, abs=0.01)
    assert state.obstacle_closing_speed_mps[0] == pytest.approx(truth_mps, rel=0.15)
    # Nothing in view but beyond the scan's edges: no obstacle.
    behind = cast(fov, circles=(((-1.0, 0.0), 0.25),))
    assert np.all(behind < 0)
    assert run_two_scans(fov, cfg, dt_s, behind, behind).penalty[0] == 0.0


# ----- the spawn pose and what was nearest (issue 20, item 3) ----------------------------------


def test_a_visit_on_at_the_spawn_is_no_event_but_the_next_visit_is(cfg: NearMissConfig) -> None:
    events = NearMissEvents(2, cfg)
    events.reset(None, np.array([0.2, 1.0]))  # env 0 was put 0.2 m from a dock
    assert events.spawn_visits.tolist() == [1, 0] and events.in_zone.tolist() == [True, False]
    completed = [events.update(np.array([c, 1.0]), np.array([False, False]))[0] for c in (0.25, 0.34, 0.6)]
    assert completed == [0, 0, 0]  # leaving the spawn visit (above 0.35) is no event
    assert events.counts.tolist() == [0, 0]
    events.update(np.array([0.2, 1.0]), np.array([False, False]))  # back in: the robot did this
    assert events.update(np.array([0.6, 1.0]), np.array([False, False])).tolist() == [1, 0]
    assert events.counts.tolist() == [1, 0] and events.spawn_visits.tolist() == [1, 0]


def test_a_spawn_visit_still_on_at_the_end_is_no_event_and_reset_clears_it(cfg: NearMissConfig) -> None:
    events = NearMissEvents(1, cfg)
    events.reset(np.array([0]), np.array([0.1]))
    events.update(np.array([0.2]), np.array([False]))
    assert events.finish(np.array([0])).tolist() == [0] and events.counts.tolist() == [0]
    events.reset(np.array([0]), np.array([1.0]))
    assert events.spawn_visits.tolist() == [0]
    events.update(np.array([0.2]), np.array([False]))
    assert events.finish(np.array([0])).tolist() == [1]  # a visit of the robot's own, still on


def test_an_event_is_attributed_to_what_was_nearest_at_its_least_clearance(cfg: NearMissConfig) -> None:
    person, agv, static = 0, 1, 3  # indices in interface.COLLISION_KINDS order
    events = NearMissEvents(1, cfg, kinds=4)
    for clearance, kind in ((0.28, static), (0.12, person), (0.2, static), (0.5, static)):
        events.update(np.array([clearance]), np.array([False]), np.array([kind]))
    events.update(np.array([0.25]), np.array([False]), np.array([agv]))
    events.finish(np.array([0]))
    assert events.counts_by_kind.tolist() == [[1, 1, 0, 0]]  # the first visit's deepest point was a person
    assert events.counts_by_kind.sum() == events.counts.sum()
