"""Line of sight to a collider, and the collision record that says how long it was in view.

Expectations are geometry by hand: a person's surface is their centre distance less the
capsule's radius in the lidar's plane (which cuts its bottom cap) along a ray aimed at the
centre; a rack box between the lidar and a person hides the person; the gap at first sight is
the surface distance less the footprint's half-length dead ahead; the stopping distance is
v * latency + v^2 / (2 * deceleration), and braking is replayed by hand against the person's path.
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.evaluation.episode_set import episode_config, episode_set
from warehouse_mj.evaluation.runner import EvalSpec, run_episodes
from warehouse_mj.evaluation.visibility import AVOIDANCE_MARGIN_M, LineOfSight, collision_visibility
from warehouse_mj.policies import load_policy

DT_S = 0.1


@pytest.fixture(scope="module")
def scene():
    """Small layout 3 with one person and one debris slot: (env, layout, compiled model)."""
    config = EnvConfig(
        layout_preset="small",
        layout_seeds=(3,),
        density="high",
        people=1,
        agvs=0,
        debris=1,
        randomization="none",
        threads=1,
    )
    env = WarehouseNavBatch(config, 1, auto_reset=False)
    env.reset()
    yield env, env.layouts[0], env.physics_model(0)
    env.close()


@pytest.fixture(scope="module")
def corridor(scene, open_corridor):
    """(a, unit direction): a straight 14 m of open floor from ``a`` (1.2 m to any rack or wall all along)."""
    _, layout, _ = scene
    a, b = open_corridor(layout, 14.0)
    return a, (b - a) / np.linalg.norm(b - a)


@pytest.fixture(scope="module")
def rack_sides(scene):
    """(near, far, rack): a point in the aisle beside a rack and one straight across it, beyond the rack.

    The rack is axis-aligned and longer in x, so the segment between the two points crosses it
    through its long side, far from its ends: anything at ``far`` is behind it seen from ``near``.
    """
    _, layout, _ = scene
    rack = next(b for b in layout.boxes_of("rack") if b.yaw_rad == 0.0 and b.half_size_m[0] > 1.5)
    cx, cy, _ = rack.center_m
    hy = rack.half_size_m[1]
    near = np.array([cx, cy + hy + 0.7])
    far = np.array([cx, cy - hy - 0.7])
    grid = layout.grid
    for point in (near, far):  # both in open floor, 0.7 m from the rack's face
        col, row = ((point - np.asarray(grid.origin_m)) / grid.resolution_m).astype(int)
        assert grid.clearance_m[row, col] >= 0.5
    assert rack.center_m[2] + rack.half_size_m[2] > 1.0  # far taller than the lidar plane
    return near, far, rack


def _person(model, robot) -> float:
    """The person's radius in the lidar's plane, by hand: a capsule standing on the floor.

    Its cylinder spans heights r .. r + 2 * half-length; below r the lidar's plane cuts the
    bottom cap, a sphere of radius r centred at height r (at 0.2 m: 0.2191 m, not 0.22 m).
    """
    geom = model.geom("person_0")
    assert geom.type[0] == mujoco.mjtGeom.mjGEOM_CAPSULE
    radius, half = float(geom.size[0]), float(geom.size[1])
    height = robot.lidar_height_m
    assert height < radius + 2.0 * half
    return radius if height >= radius else math.sqrt(radius**2 - (radius - height) ** 2)


# ----- line of sight -----------------------------------------------------------------------------
@pytest.mark.parametrize("distance_m", [1.0, 5.0, 11.5])
def test_a_person_in_open_floor_within_range_is_seen_at_their_surface(scene, corridor, robot, distance_m):
    _, _, model = scene
    a, u = corridor
    radius = _person(model, robot)
    sight = LineOfSight(model, robot)
    geom = sight.obstacle_geom("person_0")
    assert distance_m - radius < robot.lidar_range_max_m
    seen = sight.sight_distance_m(a, a + distance_m * u, 0.3, geom)
    assert seen == pytest.approx(distance_m - radius, abs=1e-6)


def test_a_person_beyond_the_lidar_s_range_is_not_seen(scene, corridor, robot):
    _, _, model = scene
    a, u = corridor
    radius = _person(model, robot)
    sight = LineOfSight(model, robot)
    distance_m = robot.lidar_range_max_m + radius + 0.3  # the nearest surface 0.3 m past the range
    assert distance_m < 14.0  # still inside the open corridor: nothing else hides them
    assert sight.sight_distance_m(a, a + distance_m * u, 0.0, sight.obstacle_geom("person_0")) is None


def test_a_person_straight_behind_a_rack_is_not_seen(scene, rack_sides, robot):
    _, _, model = scene
    near, far, _ = rack_sides
    sight = LineOfSight(model, robot)
    geom = sight.obstacle_geom("person_0")
    assert sight.sight_distance_m(near, far, 0.0, geom) is None
    assert sight.sight_distance_m(far, near, 0.0, geom) is None  # nor from the other side
    # in the open aisle beside the lidar the person is seen
    aisle = near + np.array([1.5, 0.0])
    assert sight.sight_distance_m(near, aisle, 0.0, geom) == pytest.approx(1.5 - _person(model, robot), abs=1e-6)


def test_debris_lower_than_the_lidar_plane_is_never_seen(scene, corridor, robot):
    _, _, model = scene
    a, u = corridor
    yaw = math.atan2(u[1], u[0])  # a face square to the ray
    gid = model.geom("debris_0").id
    flat = copy.copy(model)
    flat.geom_size[gid] = [0.2, 0.2, 0.5 * robot.lidar_height_m - 0.02]  # top 4 cm under the lidar plane
    sight = LineOfSight(flat, robot)
    geom = sight.obstacle_geom("debris_0")
    assert 2.0 * flat.geom_size[gid][2] < robot.lidar_height_m  # a box on the floor, its top under the plane
    for distance_m in (0.5, 1.0, 3.0, 8.0):
        assert sight.sight_distance_m(a, a + distance_m * u, yaw, geom) is None
    # a box reaching above the plane, the same footprint, is seen at its near face
    tall = copy.copy(model)
    tall.geom_size[gid] = [0.2, 0.2, 0.5 * robot.lidar_height_m + 0.05]
    sight = LineOfSight(tall, robot)
    geom = sight.obstacle_geom("debris_0")
    assert sight.sight_distance_m(a, a + 3.0 * u, yaw, geom) == pytest.approx(3.0 - 0.2, abs=1e-6)


# ----- collision_visibility on synthetic trajectories --------------------------------------------
def _rows(xy: np.ndarray, yaw: float, speed: np.ndarray) -> np.ndarray:
    """(T, 7) [t, x, y, yaw, v, w, clearance] rows (clearance is not read)."""
    steps = len(xy)
    return np.column_stack([DT_S * np.arange(steps), xy, np.full(steps, yaw), speed, np.zeros(steps), np.ones(steps)])


def _track(xy: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    return np.column_stack([xy, np.zeros(len(xy)), np.broadcast_to(velocity, (len(xy), 2))])


def _braking_travel_m(t: float, speed: float, latency: float, decel: float) -> float:
    """By hand: the latency at speed, then constant deceleration to rest."""
    braking = min(max(t - latency, 0.0), speed / decel)
    return speed * min(t, latency) + speed * braking - 0.5 * decel * braking**2


@pytest.mark.parametrize(
    "steps, walker_mps",
    [(9, 0.0), (9, 0.5), (21, 0.0)],
    ids=["standing", "walking-at-it", "standing-long-approach"],
)
@pytest.mark.parametrize("side", [-1, 1], ids=["avoidable", "not-avoidable"])
def test_a_head_on_approach_in_open_floor_is_in_view_from_the_start(scene, corridor, robot, steps, walker_mps, side):
    """Robot at 1.2 m/s along the corridor towards a person (standing, or walking at it), contact at the last step."""
    _, _, model = scene
    a, u = corridor
    radius = _person(model, robot)
    half_length = 0.5 * robot.footprint_length_m
    speed, decel = 1.2, robot.max_decel_mps2
    k = np.arange(steps)[:, None]
    robot_xy = a + speed * DT_S * k * u
    contact_m = half_length + radius  # centre to centre when the bumper touches the person dead ahead
    horizon_s = DT_S * (steps - 1)
    person_xy = robot_xy[-1] + (contact_m + walker_mps * (horizon_s - DT_S * k)) * u
    speeds = np.full(steps, speed)
    speeds[4] = 0.8  # a dip while in view: the least speed
    trajectory = _rows(robot_xy, math.atan2(u[1], u[0]), speeds)
    track = _track(person_xy, -walker_mps * u)
    # by hand: first sight at step 0, gap = surface distance - half-length dead ahead
    gap = np.linalg.norm(person_xy[0] - robot_xy[0]) - radius - half_length
    assert gap == pytest.approx((speed + walker_mps) * horizon_s)

    def least_gap(latency: float) -> float:
        """The robot braking straight ahead from step 0 against the person's recorded path, least gap."""
        return min(
            gap - _braking_travel_m(DT_S * j, speed, latency, decel) - walker_mps * DT_S * j for j in range(steps)
        )

    # the latency at which braking at first sight keeps just the margin: least_gap falls with latency
    low, high = 0.0, horizon_s
    assert least_gap(low) > AVOIDANCE_MARGIN_M > least_gap(high)
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if least_gap(mid) > AVOIDANCE_MARGIN_M else (low, mid)
    latency = low + side * 0.05
    found = collision_visibility(LineOfSight(model, robot), "person_0", trajectory, track, DT_S, latency)
    assert found["ever_in_view"] is True
    assert found["in_view_s"] == pytest.approx(horizon_s)
    assert found["first_sight_gap_m"] == pytest.approx(gap, abs=1e-6)
    assert found["first_sight_speed_mps"] == speed
    assert found["least_speed_in_view_mps"] == 0.8
    stop_m = speed * latency + speed**2 / (2 * decel)
    assert found["stopping_distance_m"] == pytest.approx(stop_m)
    assert found["least_gap_braking_m"] == pytest.approx(least_gap(latency), abs=1e-6)
    assert found["avoidable_by_braking"] is (side < 0)
    # a quick reaction: at rest (after its stopping distance) before the contact's time, where the
    # person last stood, closest
    quick_s = 0.1
    assert quick_s + speed / decel < horizon_s
    quick = collision_visibility(LineOfSight(model, robot), "person_0", trajectory, track, DT_S, quick_s)
    quick_stop_m = speed * quick_s + speed**2 / (2 * decel)
    assert quick["least_gap_braking_m"] == pytest.approx(gap - quick_stop_m - walker_mps * horizon_s, abs=1e-6)


def _behind_then_ahead(rack_sides, steps: int, ahead_from: int, hidden_from: int | None = None):
    """Robot rolling along the aisle at 0.5 m/s; the person behind the rack, or 1 m ahead in the aisle."""
    near, far, _ = rack_sides
    k = np.arange(steps)[:, None]
    robot_xy = near + 0.05 * k * np.array([1.0, 0.0])
    person_xy = np.repeat(far[None], steps, axis=0)
    in_aisle = np.arange(steps) >= ahead_from
    if hidden_from is not None:
        in_aisle &= np.arange(steps) < hidden_from
    person_xy[in_aisle] = robot_xy[in_aisle] + [1.0, 0.0]
    return _rows(robot_xy, 0.0, np.full(steps, 0.5)), _track(person_xy, np.zeros(2))


def test_a_person_hidden_behind_a_rack_until_the_last_two_steps_is_in_view_one_period(scene, rack_sides, robot):
    _, _, model = scene
    trajectory, track = _behind_then_ahead(rack_sides, 12, ahead_from=10)
    found = collision_visibility(LineOfSight(model, robot), "person_0", trajectory, track, DT_S, 0.2)
    assert found["ever_in_view"] is True
    assert found["in_view_s"] == pytest.approx(DT_S)
    assert found["first_sight_gap_m"] == pytest.approx(1.0 - _person(model, robot) - 0.5 * robot.footprint_length_m)
    assert found["first_sight_speed_mps"] == 0.5 and found["least_speed_in_view_mps"] == 0.5


def test_a_person_never_in_view_has_no_figures(scene, rack_sides, robot):
    _, _, model = scene
    trajectory, track = _behind_then_ahead(rack_sides, 12, ahead_from=12)
    found = collision_visibility(LineOfSight(model, robot), "person_0", trajectory, track, DT_S, 0.2)
    assert found["ever_in_view"] is False and found["in_view_s"] == 0.0
    for key in (
        "first_sight_gap_m",
        "first_sight_speed_mps",
        "least_speed_in_view_mps",
        "stopping_distance_m",
        "least_gap_braking_m",
        "avoidable_by_braking",
    ):
        assert found[key] is None, key


def test_a_person_seen_earlier_but_hidden_at_contact_is_not_in_view_at_contact(scene, rack_sides, robot):
    _, _, model = scene
    trajectory, track = _behind_then_ahead(rack_sides, 12, ahead_from=2, hidden_from=6)
    found = collision_visibility(LineOfSight(model, robot), "person_0", trajectory, track, DT_S, 0.2)
    assert found["ever_in_view"] is True and found["in_view_s"] == 0.0
    assert found["first_sight_gap_m"] is None and found["avoidable_by_braking"] is None


# ----- the episode record, end to end ------------------------------------------------------------
def _corners(xy, yaw: float, half_length: float, half_width: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [half_length, half_width]
    return np.asarray(xy) + local @ np.array([[c, s], [-s, c]])


def _point_segment(p, a, b) -> float:
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def _separated(p: np.ndarray, q: np.ndarray) -> bool:
    """Separating axis test of two convex polygons (corner arrays)."""
    for poly in (p, q):
        for i in range(len(poly)):
            edge = poly[(i + 1) % len(poly)] - poly[i]
            axis = np.array([-edge[1], edge[0]])
            if (p @ axis).max() < (q @ axis).min() or (q @ axis).max() < (p @ axis).min():
                return True
    return False


def _polygon_gap(p: np.ndarray, q: np.ndarray) -> float:
    if not _separated(p, q):
        return 0.0
    gaps = [_point_segment(v, b[i], b[(i + 1) % 4]) for a, b in ((p, q), (q, p)) for v in a for i in range(4)]
    return min(gaps)


def _footprint_gap(robot_pose, robot, model, body: str, xy, yaw: float) -> float:
    """Gap (m) between the robot's footprint rectangle and obstacle ``body``'s outline, by hand."""
    x, y, heading = robot_pose
    chassis = _corners((x, y), heading, 0.5 * robot.footprint_length_m, 0.5 * robot.footprint_width_m)
    geom = model.geom(body)
    if geom.type[0] == mujoco.mjtGeom.mjGEOM_CAPSULE:  # a circle in the plane: its centre in the robot's frame
        dx, dy = xy[0] - x, xy[1] - y
        along = abs(math.cos(heading) * dx + math.sin(heading) * dy) - 0.5 * robot.footprint_length_m
        across = abs(-math.sin(heading) * dx + math.cos(heading) * dy) - 0.5 * robot.footprint_width_m
        return max(math.hypot(max(along, 0.0), max(across, 0.0)) - float(geom.size[0]), 0.0)
    return _polygon_gap(chassis, _corners(xy, yaw, float(geom.size[0]), float(geom.size[1])))


# Seed 11, high density, nominal randomization: DWA's episode 0 hits agv_2 at 13.4 s (checked
# 2026-12 against this tree; episode 2 hits person_3 at 14.9 s).
_COLLIDING = (0, "agv")


def test_an_evaluated_collision_names_the_nearest_obstacle_and_says_how_long_it_was_in_view():
    number, kind = _COLLIDING
    spec = EvalSpec(policy="dwa", episodes=number + 1, densities=("high",), randomization="nominal", seed=11)
    episode = episode_set(spec.seed, "high", number + 1)[number]
    base = EnvConfig(layout_preset=spec.layout_preset, randomization=spec.randomization, threads=1)
    env = WarehouseNavBatch(episode_config(base, episode, spec.seed), num_envs=1, auto_reset=False)
    try:
        policy = load_policy("dwa", 1, env.robot, env.control_period_s)
        (record,) = run_episodes(env, policy, spec, [episode])
        assert record["outcome"] == "collision"
        collision = record["collision"]
        assert collision["with"] == kind
        # the batch is left at the contact: every obstacle where it was then
        truth = env.obstacles(0)
        model = env.physics_model(0)
        assert collision["other_id"] in truth.ids
        assert truth.kinds[truth.ids.index(collision["other_id"])] == kind
        last = record["trajectory"][-1]
        assert last[0] == pytest.approx(record["time_s"])
        gaps = {
            name: _footprint_gap(last[1:4], env.robot, model, name, truth.xy_m[k], float(truth.yaw_rad[k]))
            for k, name in enumerate(truth.ids)
        }
        nearest = min(gaps, key=gaps.get)
        assert nearest == collision["other_id"]
        assert gaps[nearest] < 0.05  # touching (the record's pose is rounded to mm)
        assert sorted(gaps.values())[1] > gaps[nearest]
        visibility = collision["visibility"]
        assert visibility is not None
        assert 0.0 <= visibility["in_view_s"] <= record["time_s"]
        assert visibility["ever_in_view"] is True
        assert visibility["least_speed_in_view_mps"] <= visibility["first_sight_speed_mps"]
        speeds = np.array(record["trajectory"])[:, 4]
        in_view = round(visibility["in_view_s"] / env.control_period_s)
        assert visibility["least_speed_in_view_mps"] == pytest.approx(speeds[-1 - in_view :].min(), abs=1e-3)
        assert visibility["first_sight_speed_mps"] == pytest.approx(max(speeds[-1 - in_view], 0.0), abs=1e-3)
    finally:
        env.close()
