"""The DWA baseline: dynamic window, admissibility and behaviour on synthetic scenes, then in the environment.

The synthetic scenes are line segments; scans are ray-cast analytically from the lidar and the
robot is integrated kinematically under the robot model's acceleration limits (10 Hz), so these
tests check the planner's behaviour, never its speed.
"""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.planners import DWAConfig, DWAPolicy
from warehouse_mj.robot import RobotSpec

DT_S = 0.1
LOOKAHEAD_M = 1.75


# ----- a tiny kinematic simulator ---------------------------------------------------------------
def box(x0: float, y0: float, x1: float, y1: float) -> list[tuple[float, float, float, float]]:
    """The four edges of an axis-aligned box as segments (x0, y0, x1, y1)."""
    return [(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]


def cast(robot: RobotSpec, pose: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """(B,) normalised ranges from the lidar at ``pose`` (x, y, yaw) against segments (K, 4); 1 = no return."""
    x, y, yaw = pose
    origin = np.array([x, y]) + robot.lidar_x_m * np.array([np.cos(yaw), np.sin(yaw)])
    angles = yaw + robot.beam_angles_rad()
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (B, 2)
    ranges = np.full(len(angles), np.inf)
    if len(segments):
        p = segments[:, :2]
        e = segments[:, 2:] - p  # (K, 2)
        op = p - origin  # (K, 2)
        denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # cross(d, e)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (op[None, :, 0] * e[None, :, 1] - op[None, :, 1] * e[None, :, 0]) / denom
            u = (op[None, :, 0] * d[:, None, 1] - op[None, :, 1] * d[:, None, 0]) / denom
        hit = (np.abs(denom) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        ranges = np.where(hit, t, np.inf).min(axis=1)
    scan = np.clip(ranges, robot.lidar_range_min_m, robot.lidar_range_max_m) / robot.lidar_range_max_m
    return np.where(np.isfinite(ranges), scan, 1.0).astype(np.float32)


def _point_segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from (..., 2) points to segments a-b (broadcast)."""
    ab = b - a
    t = np.clip(np.sum((points - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-12), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[..., None] * ab), axis=-1)


def footprint_distance(robot: RobotSpec, pose: np.ndarray, segments: np.ndarray) -> float:
    """Exact distance from the footprint rectangle at ``pose`` to the segments; 0 if they touch or overlap."""
    if not len(segments):
        return np.inf
    x, y, yaw = pose
    c, s = np.cos(yaw), np.sin(yaw)
    hx, hy = robot.footprint_half_extents_m
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]) @ np.array([[c, s], [-s, c]]) + [x, y]
    edges_a, edges_b = corners, np.roll(corners, -1, axis=0)
    seg_a, seg_b = segments[:, :2], segments[:, 2:]
    # an endpoint inside the rectangle (robot frame) overlaps it
    local = (np.concatenate([seg_a, seg_b]) - [x, y]) @ np.array([[c, -s], [s, c]])
    if np.any((np.abs(local[:, 0]) <= hx) & (np.abs(local[:, 1]) <= hy)):
        return 0.0

    def cross(o, a, b):
        return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])

    ea, eb = edges_a[:, None], edges_b[:, None]
    sa, sb = seg_a[None], seg_b[None]
    crossing = (np.sign(cross(ea, eb, sa)) != np.sign(cross(ea, eb, sb))) & (
        np.sign(cross(sa, sb, ea)) != np.sign(cross(sa, sb, eb))
    )
    if crossing.any():
        return 0.0
    return float(
        min(
            _point_segment_distance(ea, sa, sb).min(),
            _point_segment_distance(eb, sa, sb).min(),
            _point_segment_distance(sa, ea, eb).min(),
            _point_segment_distance(sb, ea, eb).min(),
        )
    )


class Sim:
    """Robots driven by a DWA in segment scenes: exact arcs, acceleration-limited velocity tracking."""

    def __init__(self, robot: RobotSpec, scenes: list[list], starts: list, goals: list, speeds_mps=None) -> None:
        self.robot = robot
        self.scenes = [np.asarray(s, dtype=float).reshape(-1, 4) for s in scenes]
        self.pose = np.array(starts, dtype=float)
        self.start_xy = self.pose[:, :2].copy()
        self.goal_xy = np.array(goals, dtype=float)
        n = len(starts)
        self.v = np.zeros(n) if speeds_mps is None else np.array(speeds_mps, dtype=float)
        self.w = np.zeros(n)
        self.alpha = 2.0 * robot.max_accel_mps2 / robot.track_width_m
        self.scans = np.stack([cast(robot, p, s) for p, s in zip(self.pose, self.scenes, strict=True)])
        self.stack = np.repeat(self.scans[:, None], 3, axis=1)

    def subgoal(self) -> np.ndarray:
        """The point LOOKAHEAD_M further along the straight route start -> goal than the robot's projection."""
        route = self.goal_xy - self.start_xy
        length = np.linalg.norm(route, axis=1)
        unit = route / length[:, None]
        along = np.sum((self.pose[:, :2] - self.start_xy) * unit, axis=1)
        target = np.clip(along + LOOKAHEAD_M, 0.0, length)
        return self.start_xy + target[:, None] * unit

    def obs(self) -> dict[str, np.ndarray]:
        rel = self.subgoal() - self.pose[:, :2]
        heading = np.arctan2(rel[:, 1], rel[:, 0]) - self.pose[:, 2]
        proprio = np.column_stack(
            [
                self.v / self.robot.max_linear_speed_mps,
                self.w / self.robot.max_angular_speed_radps,
                np.hypot(rel[:, 0], rel[:, 1]),
                np.arctan2(np.sin(heading), np.cos(heading)),
            ]
        )
        return {"scan": self.stack.copy(), "proprio": proprio.astype(np.float32)}

    def step(self, command: np.ndarray) -> None:
        r = self.robot
        self.v += np.clip(command[:, 0] - self.v, -r.max_decel_mps2 * DT_S, r.max_accel_mps2 * DT_S)
        self.w += np.clip(command[:, 1] - self.w, -self.alpha * DT_S, self.alpha * DT_S)
        x, y, yaw = self.pose.T
        turn = self.w * DT_S
        straight = np.abs(turn) < 1e-9
        radius = self.v / np.where(straight, 1.0, self.w)
        dx = np.where(straight, self.v * DT_S * np.cos(yaw), radius * (np.sin(yaw + turn) - np.sin(yaw)))
        dy = np.where(straight, self.v * DT_S * np.sin(yaw), -radius * (np.cos(yaw + turn) - np.cos(yaw)))
        self.pose = np.column_stack([x + dx, y + dy, yaw + turn])
        scans = np.stack([cast(r, p, s) for p, s in zip(self.pose, self.scenes, strict=True)])
        self.stack = np.concatenate([self.stack[:, 1:], scans[:, None]], axis=1)

    def clearance(self) -> np.ndarray:
        return np.array([footprint_distance(self.robot, p, s) for p, s in zip(self.pose, self.scenes, strict=True)])

    def goal_distance(self) -> np.ndarray:
        return np.linalg.norm(self.goal_xy - self.pose[:, :2], axis=1)


def drive(sim: Sim, policy: DWAPolicy, steps: int, stop_at_goal: bool = True) -> dict[str, np.ndarray]:
    """Run ``steps`` control steps; record commands, odometry before each command, clearances, poses."""
    commands, odometry, clearances, poses = [], [], [], []
    for _ in range(steps):
        odometry.append(np.column_stack([sim.v, sim.w]))
        command = policy.act(sim.obs())
        commands.append(command)
        sim.step(command)
        clearances.append(sim.clearance())
        poses.append(sim.pose.copy())
        if stop_at_goal and np.all(sim.goal_distance() < 0.3):
            break
    return {
        "command": np.array(commands),
        "odometry": np.array(odometry),
        "clearance": np.array(clearances),
        "pose": np.array(poses),
    }


def check_window(robot: RobotSpec, record: dict[str, np.ndarray]) -> None:
    """Every command lies in the dynamic window around the odometry it was computed from, within limits."""
    command, odometry = record["command"], record["odometry"]
    alpha = 2.0 * robot.max_accel_mps2 / robot.track_width_m
    tol = 1e-6
    assert np.all(command[..., 0] >= -tol)
    assert np.all(command[..., 0] <= robot.max_linear_speed_mps + tol)
    assert np.all(np.abs(command[..., 1]) <= robot.max_angular_speed_radps + tol)
    rim = command[..., 0] + np.abs(command[..., 1]) * 0.5 * robot.track_width_m
    assert np.all(rim <= robot.max_linear_speed_mps + 1e-5), "a wheel would exceed its speed limit"
    dv = command[..., 0] - odometry[..., 0]
    assert np.all(dv <= robot.max_accel_mps2 * DT_S + tol)
    assert np.all(dv >= -robot.max_decel_mps2 * DT_S - tol)
    assert np.all(np.abs(command[..., 1] - odometry[..., 1]) <= alpha * DT_S + tol)


AISLE_WIDTH_M = 1.4


def aisle(length_m: float = 16.0) -> list:
    return [(-2.0, 0.0, length_m, 0.0), (-2.0, AISLE_WIDTH_M, length_m, AISLE_WIDTH_M)]


@pytest.fixture
def policy_factory(robot):
    def make(num_envs: int, config: DWAConfig | None = None) -> DWAPolicy:
        return DWAPolicy(robot, num_envs, DT_S, config)

    return make


# ----- synthetic scenes -------------------------------------------------------------------------
def test_passes_a_box_in_a_narrow_aisle_without_touching_it(robot, policy_factory):
    scene = aisle() + box(4.0, 0.0, 4.4, 0.4)  # a 0.4 m package against the right-hand wall
    start, goal = (0.0, 0.7, 0.0), (10.0, 0.7)
    sim = Sim(robot, [scene], [start], [goal])
    record = drive(sim, policy_factory(1), 250)
    assert record["clearance"].min() > 0.0, "the footprint touched the box or a wall"
    assert sim.goal_distance()[0] < 0.3, f"stopped {sim.goal_distance()[0]:.2f} m from the goal"
    passing = (record["pose"][:, 0, 0] > 3.6) & (record["pose"][:, 0, 0] < 4.8)
    assert np.all(record["pose"][passing, 0, 1] > 0.4 + 0.5 * robot.footprint_width_m), "drove through the box"
    check_window(robot, record)


def test_stops_before_a_wall_across_the_aisle_and_stays_stopped(robot, policy_factory):
    wall_x = 2.5
    scene = [*aisle(), (wall_x, 0.0, wall_x, AISLE_WIDTH_M)]
    sim = Sim(robot, [scene], [(0.0, 0.7, 0.0)], [(8.0, 0.7)], speeds_mps=[robot.max_linear_speed_mps])
    record = drive(sim, policy_factory(1), 150, stop_at_goal=False)
    assert record["clearance"].min() > 0.0, "the footprint touched the wall"
    speed = record["odometry"][:, 0, 0]
    assert speed[0] == robot.max_linear_speed_mps and speed[-40:].max() < 0.02, "did not come to a stop"
    x = record["pose"][:, 0, 0]
    assert x[-40:].max() - x[-40:].min() < 0.02, "crept on after stopping"
    assert x.max() + 0.5 * robot.footprint_length_m < wall_x
    check_window(robot, record)


def test_drives_toward_the_subgoal_near_top_speed_in_free_space(robot, policy_factory):
    sim = Sim(robot, [[], []], [(0.0, 0.0, 0.0), (0.0, 0.0, 0.0)], [(40.0, 0.0), (0.0, 40.0)])
    record = drive(sim, policy_factory(2), 60)
    final_v = record["odometry"][-1, :, 0]
    assert np.all(final_v > 0.9 * robot.max_linear_speed_mps), final_v
    x, y, yaw = sim.pose.T
    assert abs(y[0]) < 0.05 and abs(yaw[0]) < 0.05  # straight ahead: straight on
    assert abs(x[1]) < 1.5 and abs(np.arctan2(np.sin(yaw[1] - np.pi / 2), np.cos(yaw[1] - np.pi / 2))) < 0.1
    check_window(robot, record)


def test_environments_of_a_batch_do_not_see_each_other(robot, policy_factory):
    """Each environment's obstacles stay in its own tile: a batch commands what each would alone."""
    scenes = [aisle() + box(1.0, 0.0, 1.4, 0.4), [], [(1.2, -3.0, 1.2, 3.0)], aisle()]
    starts = [(0.0, 0.7, 0.0), (0.0, 0.0, 0.3), (0.0, 0.0, 0.0), (0.0, 0.7, 0.1)]
    goals = [(10.0, 0.7), (5.0, 5.0), (10.0, 0.0), (10.0, 0.7)]
    speeds = [1.0, 0.5, 1.2, 1.5]
    batch = Sim(robot, scenes, starts, goals, speeds)
    together = policy_factory(4).act(batch.obs())
    for i in range(4):
        alone = Sim(robot, [scenes[i]], [starts[i]], [goals[i]], [speeds[i]])
        np.testing.assert_array_equal(policy_factory(1).act(alone.obs())[0], together[i])


def test_clearance_estimate_is_close_to_the_true_distance(robot, policy_factory):
    """Along arcs, the planner's clearance is the footprint's distance to the scan's points, within the grid's error.

    It may err by the grid's quantisation either way (a return rounded to its cell, the disk
    centre interpolated between cells: res x sqrt 2 at worst) and toward caution by the disks'
    bulge beyond the footprint.
    """
    rng = np.random.default_rng(5)
    n, s = 8, 30
    policy = policy_factory(n, DWAConfig(sim_time_s=2.0))  # long arcs: many poses near the boxes
    scenes = [box(*(c - 0.2), *(c + 0.2)) for c in rng.uniform([0.5, -1.5], [2.0, 1.5], (n, 2))]
    sim = Sim(robot, scenes, np.zeros((n, 3)), [(5.0, 0.0)] * n)
    scan = sim.obs()["scan"][:, -1]
    v = rng.uniform(0.0, 1.0, (n, s))
    w = rng.uniform(-1.0, 1.0, (n, s))
    estimate = policy.trajectory_clearance_m(scan, v, w)  # (T, N, S)
    seen = scan < 1.0
    ranges = scan * robot.lidar_range_max_m
    points = ranges[..., None] * np.stack([np.cos(robot.beam_angles_rad()), np.sin(robot.beam_angles_rad())], -1)
    hx, hy = robot.footprint_half_extents_m
    theta = w[None] * policy.times_s[:, None, None]
    px = v[None] / w[None] * np.sin(theta)
    py = v[None] / w[None] * (1.0 - np.cos(theta))
    # scan points in the frame of every pose: (T, N, S, B)
    dx = points[None, :, None, :, 0] - px[..., None]
    dy = points[None, :, None, :, 1] - py[..., None]
    c, sn = np.cos(theta)[..., None], np.sin(theta)[..., None]
    lx, ly = c * dx + sn * dy, -sn * dx + c * dy
    gap = np.hypot(np.maximum(np.abs(lx) - hx, 0.0), np.maximum(np.abs(ly) - hy, 0.0))
    truth = np.where(seen[None, :, None, :], gap, np.inf).min(axis=-1)
    cap = policy.config.clearance_cap_m
    relevant = truth < cap
    assert relevant.mean() > 0.1  # the scenes put obstacles near the arcs
    grid_m = policy.config.grid_resolution_m * np.sqrt(2.0) + 1e-3
    bulge_m = policy.disk_radius_m - 0.5 * min(2 * hx / policy.config.disks_along, 2 * hy / policy.config.disks_across)
    error = estimate[relevant] - truth[relevant]
    assert error.max() <= grid_m, "optimistic beyond the grid's quantisation"
    assert error.min() >= -(grid_m + bulge_m), "cautious beyond the grid and the disks' bulge"
    assert abs(np.median(error)) < 0.03


def test_nothing_admissible_brakes_and_turns_toward_the_subgoal(robot, policy_factory):
    """At top speed too close to a wall to stop: brake as hard as allowed; turn in place only if that is clear."""
    top = robot.max_linear_speed_mps
    policy = policy_factory(1)
    boxed_in = Sim(robot, [box(-1.0, -0.33, 0.8, 0.33)], [(0.0, 0.0, 0.0)], [(0.0, 5.0)], speeds_mps=[top])
    command = policy.act(boxed_in.obs())[0]  # walls 8 cm beside the footprint, 45 cm ahead
    assert not policy.last_found[0]
    assert command[0] == pytest.approx(top - robot.max_decel_mps2 * DT_S)
    assert command[1] == pytest.approx(0.0), "turning in place would swing the corners into the walls"
    wall_ahead = Sim(robot, [[(0.95, -2.0, 0.95, 2.0)]], [(0.0, 0.0, 0.0)], [(0.0, 5.0)], speeds_mps=[top])
    command = policy.act(wall_ahead.obs())[0]  # 60 cm ahead: too close to stop, room to turn
    assert not policy.last_found[0]
    assert command[0] == pytest.approx(top - robot.max_decel_mps2 * DT_S)
    assert command[1] > 0.5, "turning in place toward the subgoal was clear"


def test_dynamic_window_is_what_one_control_period_reaches(robot, policy_factory):
    policy = policy_factory(3)
    alpha = 2.0 * robot.max_accel_mps2 / robot.track_width_m
    v0, w0 = np.array([1.0, 1.45, 0.05]), np.array([0.5, 0.0, -1.9])
    v_lo, v_hi, w_lo, w_hi = policy.window(v0, w0)
    np.testing.assert_allclose(v_lo, [0.8, 1.25, 0.0])
    np.testing.assert_allclose(v_hi, [1.2, 1.5, 0.25])  # clipped to the top speed
    np.testing.assert_allclose(w_lo, [0.5 - alpha * DT_S, -alpha * DT_S, -2.0])  # and to the top turn rate
    np.testing.assert_allclose(w_hi, [0.5 + alpha * DT_S, alpha * DT_S, -1.9 + alpha * DT_S])
    v, w, valid = policy.samples(v0, w0)
    assert v.shape == w.shape == valid.shape == (3, policy.config.v_samples * policy.config.w_samples)
    assert np.all((v >= v_lo[:, None] - 1e-9) & (v <= v_hi[:, None] + 1e-9))
    assert np.all((w >= w_lo[:, None] - 1e-9) & (w <= w_hi[:, None] + 1e-9))
    rim = v + np.abs(w) * 0.5 * robot.track_width_m
    assert np.all(rim[valid] <= robot.max_linear_speed_mps + 1e-9), "valid samples are what the wheels can do"
    assert np.any(w[0] == 0.0) and np.any((v[0] == v_hi[0]) & valid[0])


def test_odometry_is_trusted_only_as_far_as_the_robot_can_have_moved(robot, policy_factory):
    """A wheel that slips reads speeds the chassis never had: clip to what the last command allows."""
    policy = policy_factory(2)
    v, w = policy.plausible_odometry(np.array([1.2, -0.4]), np.array([2.5, 0.3]))
    np.testing.assert_allclose(v, [1.2, 0.0])  # before the first command: the reading, within limits
    np.testing.assert_allclose(w, [2.0, 0.3])
    policy.prev_command[:] = [[0.5, 0.0], [1.0, 1.0]]
    policy.has_prev[:] = True
    alpha = 2.0 * robot.max_accel_mps2 / robot.track_width_m
    v, w = policy.plausible_odometry(np.array([1.2, 1.05]), np.array([2.5, 0.9]))
    np.testing.assert_allclose(v, [0.5 + robot.max_accel_mps2 * DT_S, 1.05])
    np.testing.assert_allclose(w, [alpha * DT_S, 0.9])


def test_load_policy_builds_the_dwa(robot):
    from warehouse_mj.policies import load_policy

    policy = load_policy("dwa", 2, robot, DT_S)
    assert isinstance(policy, DWAPolicy) and policy.name == "dwa"
    sim = Sim(robot, [aisle(), []], [(0.0, 0.7, 0.0), (0.0, 0.0, 0.0)], [(10.0, 0.7), (10.0, 0.0)])
    command = policy.act(sim.obs())
    assert command.shape == (2, 2) and command.dtype == np.float64


def test_reset_forgets_the_previous_command(robot, policy_factory):
    policy = policy_factory(2)
    policy.prev_command[:] = [[1.0, 0.5], [0.5, -0.5]]
    policy.has_prev[:] = True
    policy.reset(np.array([True, False]))
    np.testing.assert_array_equal(policy.prev_command, [[0.0, 0.0], [0.5, -0.5]])
    np.testing.assert_array_equal(policy.has_prev, [False, True])


def test_config_rejects_nonsense():
    with pytest.raises(ValueError, match="sim_time_s"):
        DWAConfig(sim_time_s=0.0)
    with pytest.raises(ValueError, match="v_samples"):
        DWAConfig(v_samples=1)
    with pytest.raises(ValueError, match="clearance_cap_m"):
        DWAConfig(safety_margin_m=0.5, clearance_cap_m=0.4)


# ----- the real environment ---------------------------------------------------------------------
def run_env(config: EnvConfig, num_envs: int, steps: int) -> list[dict]:
    env = WarehouseNavBatch(config, num_envs=num_envs)
    policy = DWAPolicy(env.robot, num_envs, env.control_period_s)
    obs = env.reset()
    episodes = []
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(policy.act(obs))
        policy.reset(terminated | truncated)
        episodes.extend(info.get("episodes", ()))
    env.close()
    return episodes


def test_reaches_the_goal_in_an_empty_warehouse():
    config = EnvConfig(layout_preset="small", layout_seeds=(3,), density="none", randomization="none")
    episodes = run_env(config, num_envs=4, steps=500)
    outcomes = [e["outcome"] for e in episodes]
    assert len(outcomes) >= 6, outcomes
    assert outcomes.count("success") >= 0.8 * len(outcomes), outcomes


def test_avoids_debris():
    config = EnvConfig(layout_preset="small", layout_seeds=(3,), density="none", debris=3, randomization="none")
    episodes = run_env(config, num_envs=4, steps=500)
    outcomes = [e["outcome"] for e in episodes]
    assert len(outcomes) >= 6, outcomes
    assert outcomes.count("collision") <= 0.15 * len(outcomes), outcomes
    assert outcomes.count("success") >= 0.7 * len(outcomes), outcomes


def test_the_worst_case_configuration_brakes_on_the_rated_load_and_sees_the_whole_stop(robot):
    from warehouse_mj.policies import load_policy, policy_display_name

    worst = DWAConfig.worst_case(robot, 0.1)
    assert worst.decel_fraction * robot.max_decel_mps2 == pytest.approx(robot.worst_case_decel_mps2(1.1))
    assert worst.reaction_time_s == pytest.approx(0.1 + robot.latency_budget_s)
    stop_s = worst.reaction_time_s + 0.5 * robot.max_linear_speed_mps / (worst.decel_fraction * robot.max_decel_mps2)
    assert stop_s <= worst.sim_time_s < stop_s + worst.sim_step_s + 1e-9
    tuned = DWAConfig()
    assert (worst.weight_clearance, worst.v_samples) == (tuned.weight_clearance, tuned.v_samples)
    policy = load_policy("dwa_worst_case", 2, robot, 0.1)
    assert policy.config == worst and policy_display_name("dwa_worst_case") == "dwa_worst_case"
