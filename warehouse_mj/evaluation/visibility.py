"""Why a collision happened: how long the collider was in the lidar's line of sight, and could braking have saved it.

A collision record says what was hit; this module says whether the robot could have known. For
the obstacle it hit (a person, an AGV or debris), every recorded control step before contact is
checked for a line of sight: rays in the lidar's own plane, from its own origin, towards the
obstacle's centre and its two flanks, tested against the static geometry (racks, walls,
stations: what the lidar sees when every moving thing is away) and against the obstacle's own
geom (``mju_rayGeom``), within the lidar's range. Other moving obstacles are not occluders here,
so "in view" means "nothing fixed stood in between".

From the run of steps in view that ends at contact come the figures the episode record carries
(``collision_visibility``): time in view, the gap, the robot's speed at first sight, its least
speed while the obstacle was in view, and whether braking at first sight would have stopped it
short: the robot replayed braking straight ahead from first sight (its latency at speed, then its
deceleration limit) against the obstacle's recorded path, until the moment of the real contact.
That is the stopping distance against the gap minus the obstacle's approach, with the approach
taken from where the obstacle really went rather than extrapolated from its velocity at first
sight, so a walker who turns into the robot's stopping point, or into a robot already at rest,
counts as not avoidable. What the obstacle would have done after the real contact is unknown
(an AGV keeps to its track), so "avoidable" is judged up to then: an upper bound on what braking
alone buys.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from warehouse_mj import assets
from warehouse_mj.robot import RobotSpec

# Rays towards an obstacle: its centre, and either flank at this fraction of its half-width, so an
# obstacle half behind a rack corner still counts as seen (a lidar sees its visible part).
FLANK_FRACTION = 0.8
# The robot is moved this far off the floor plan in the static scene, out of every ray's way.
_AWAY_M = -1.0e4
# A braking replay counts as avoiding the collider only with this much gap (m) left at every
# recorded step: the steps are a control period apart, and a walker covers about 0.1 m in half of one.
AVOIDANCE_MARGIN_M = 0.1
# Columns of one obstacle's per-step track: x, y (m), yaw (rad), vx, vy (m/s).
TRACK_COLUMNS = 5


class LineOfSight:
    """Rays in the lidar's plane against one environment's static geometry and one obstacle geom.

    Built from the environment's model (``NavBatch.physics_model``, with its episode's debris
    sizes): a scratch ``MjData`` in which the robot stands far off the floor plan and every
    obstacle sits at its parked slot, so a ray meets only what never moves.
    """

    def __init__(self, model: mujoco.MjModel, robot: RobotSpec) -> None:
        self.model = model
        self.robot = robot
        self.data = mujoco.MjData(model)
        root = int(model.joint(assets.ROBOT_ROOT_JOINT).qposadr[0])
        self.data.qpos[root : root + 2] = _AWAY_M
        mujoco.mj_kinematics(model, self.data)
        self._geomid = np.zeros(1, dtype=np.int32)
        self._pnt = np.zeros(3)
        self._vec = np.zeros(3)

    def obstacle_geom(self, body_name: str) -> tuple[int, np.ndarray, float]:
        """(geom type, size, centre height above the floor m) of the obstacle body ``body_name``."""
        geom = self.model.geom(body_name)
        kind = int(geom.type[0]) if np.ndim(geom.type) else int(geom.type)
        size = np.array(geom.size, dtype=float)
        # standing on the floor: a capsule's radius plus half its cylinder, a box's half height
        centre_z = size[0] + size[1] if kind == mujoco.mjtGeom.mjGEOM_CAPSULE else size[2]
        return kind, size, float(centre_z)

    def sight_distance_m(
        self, lidar_xy: np.ndarray, target_xy: np.ndarray, target_yaw: float, geom: tuple[int, np.ndarray, float]
    ) -> float | None:
        """Distance (m) from the lidar to the obstacle's surface if any of its rays reaches it first, else None.

        The obstacle is posed at ``target_xy`` with heading ``target_yaw``; the rays run in the
        lidar's plane (``lidar_height_m``), to the centre and to both flanks, and count when the
        obstacle's surface is within the lidar's range and nearer than any static surface.
        """
        kind, size, centre_z = geom
        height = self.robot.lidar_height_m
        offset = np.asarray(target_xy, dtype=float) - lidar_xy
        centre_m = math.hypot(offset[0], offset[1])
        if centre_m < 1e-9:
            return 0.0
        half_width = size[0] if kind == mujoco.mjtGeom.mjGEOM_CAPSULE else min(size[0], size[1])
        normal = np.array([-offset[1], offset[0]]) / centre_m
        pos, mat = _geom_pose(target_xy, target_yaw, centre_z)
        best = None
        for side in (0.0, FLANK_FRACTION, -FLANK_FRACTION):
            aim = offset + side * half_width * normal
            aim_m = math.hypot(aim[0], aim[1])
            self._pnt[:] = (lidar_xy[0], lidar_xy[1], height)
            self._vec[:] = (aim[0] / aim_m, aim[1] / aim_m, 0.0)
            hit_m = mujoco.mju_rayGeom(pos, mat, size, self._pnt, self._vec, kind)
            if hit_m < 0.0 or hit_m > self.robot.lidar_range_max_m:
                continue
            static_m = mujoco.mj_ray(self.model, self.data, self._pnt, self._vec, None, True, -1, self._geomid)
            if 0.0 <= static_m < hit_m:
                continue
            best = hit_m if best is None else min(best, hit_m)
        return best


def _geom_pose(xy: np.ndarray, yaw_rad: float, centre_z: float) -> tuple[np.ndarray, np.ndarray]:
    """(position, row-major 3x3 rotation) of an upright obstacle geom, as ``mju_rayGeom`` takes them."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([xy[0], xy[1], centre_z]), np.array([c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0])


def footprint_extent_m(robot: RobotSpec, bearing_rad: float) -> float:
    """Distance from the lidar (the footprint's centre) to the footprint's edge along a body-frame bearing."""
    half_length, half_width = 0.5 * robot.footprint_length_m, 0.5 * robot.footprint_width_m
    c, s = abs(math.cos(bearing_rad)), abs(math.sin(bearing_rad))
    along = half_length / c if c > 1e-9 else math.inf
    across = half_width / s if s > 1e-9 else math.inf
    return min(along, across)


def braking_travel_m(elapsed_s: np.ndarray, speed_mps: float, latency_s: float, decel_mps2: float) -> np.ndarray:
    """Distance (m) covered ``elapsed_s`` after the decision to brake from ``speed_mps`` (latency, then braking)."""
    elapsed = np.asarray(elapsed_s, dtype=float)
    braking = np.clip(elapsed - latency_s, 0.0, speed_mps / decel_mps2)
    return speed_mps * np.minimum(elapsed, latency_s) + speed_mps * braking - 0.5 * decel_mps2 * braking**2


def surface_gap_m(
    sight: LineOfSight,
    robot_xy: np.ndarray,
    robot_yaw: float,
    target_xy: np.ndarray,
    target_yaw: float,
    geom: tuple[int, np.ndarray, float],
) -> float:
    """Gap (m) between the robot's footprint and the obstacle's surface along the line between their centres.

    The obstacle's surface by ``mju_rayGeom`` from the robot's centre in the lidar's plane, less
    the footprint's extent along that bearing; 0 or less means touching.
    """
    kind, size, centre_z = geom
    offset = np.asarray(target_xy, dtype=float) - robot_xy
    centre_m = math.hypot(offset[0], offset[1])
    if centre_m < 1e-9:
        return -1.0
    pos, mat = _geom_pose(target_xy, target_yaw, centre_z)
    pnt = np.array([robot_xy[0], robot_xy[1], sight.robot.lidar_height_m])
    vec = np.array([offset[0] / centre_m, offset[1] / centre_m, 0.0])
    surface_m = mujoco.mju_rayGeom(pos, mat, size, pnt, vec, kind)
    if surface_m < 0.0:  # the robot's centre inside the obstacle, or it is below the lidar's plane
        surface_m = centre_m
    bearing = math.atan2(offset[1], offset[0]) - robot_yaw
    return surface_m - footprint_extent_m(sight.robot, bearing)


def collision_visibility(
    sight: LineOfSight,
    body_name: str,
    trajectory: np.ndarray,
    track: np.ndarray,
    dt_s: float,
    latency_s: float,
) -> dict:
    """What the robot could have seen of the obstacle it hit, from the episode's recorded steps.

    ``trajectory`` is the episode record's (T, 7) [t, x, y, yaw, v, w, clearance] rows (odometry
    speed), the last at contact; ``track`` the collider's (T, 5) [x, y, yaw, vx, vy] at the same
    steps; ``latency_s`` the robot's reaction latency (a control period plus the episode's sensor
    and actuation latency). Returns ``in_view_s`` (continuously in view up to contact; 0 when not
    in view at contact), ``ever_in_view``, and for the run in view: ``first_sight_gap_m`` (the
    footprint's edge to the obstacle's surface along the line of sight), ``first_sight_speed_mps``,
    ``least_speed_in_view_mps``, ``stopping_distance_m``, ``least_gap_braking_m`` (the least gap
    between the collider's recorded path and the robot replayed braking straight ahead from first
    sight, up to the real contact's time) and ``avoidable_by_braking`` (that gap stays above
    ``AVOIDANCE_MARGIN_M``);
    those are None without a run in view.
    """
    robot = sight.robot
    geom = sight.obstacle_geom(body_name)
    steps = len(trajectory)
    gaps = np.full(steps, np.nan)
    for t in range(steps):
        _, x, y, yaw = trajectory[t, :4]
        lidar_xy = np.array([x + robot.lidar_x_m * math.cos(yaw), y + robot.lidar_x_m * math.sin(yaw)])
        seen_m = sight.sight_distance_m(lidar_xy, track[t, :2], float(track[t, 2]), geom)
        if seen_m is not None:
            offset = track[t, :2] - lidar_xy
            bearing = math.atan2(offset[1], offset[0]) - yaw
            gaps[t] = max(seen_m - footprint_extent_m(robot, bearing), 0.0)
    visible = ~np.isnan(gaps)
    result: dict = {
        "in_view_s": 0.0,
        "ever_in_view": bool(visible.any()),
        "first_sight_gap_m": None,
        "first_sight_speed_mps": None,
        "least_speed_in_view_mps": None,
        "stopping_distance_m": None,
        "least_gap_braking_m": None,
        "avoidable_by_braking": None,
    }
    if not visible[-1]:
        return result
    first = steps - 1
    while first > 0 and visible[first - 1]:
        first -= 1
    speed0 = max(float(trajectory[first, 4]), 0.0)
    stop_m = speed0 * latency_s + robot.stopping_distance_m(speed0)
    # the robot braking straight ahead from its pose at first sight, against the collider's real path
    yaw0 = float(trajectory[first, 3])
    heading = np.array([math.cos(yaw0), math.sin(yaw0)])
    travel = braking_travel_m(trajectory[first:, 0] - trajectory[first, 0], speed0, latency_s, robot.max_decel_mps2)
    braked_xy = trajectory[first, 1:3] + travel[:, None] * heading
    least_gap_m = min(
        surface_gap_m(sight, braked_xy[k], yaw0, track[first + k, :2], float(track[first + k, 2]), geom)
        for k in range(steps - first)
    )
    result.update(
        {
            "in_view_s": (steps - 1 - first) * dt_s,
            "first_sight_gap_m": float(gaps[first]),
            "first_sight_speed_mps": speed0,
            "least_speed_in_view_mps": float(np.min(trajectory[first:, 4])),
            "stopping_distance_m": stop_m,
            "least_gap_braking_m": float(least_gap_m),
            "avoidable_by_braking": bool(least_gap_m > AVOIDANCE_MARGIN_M),
        }
    )
    return result
