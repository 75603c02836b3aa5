"""What the robot senses and decides, drawn into the 3D scene: user geoms added after update_scene.

Drawn in the scene rather than on the image so that they sit where they belong in both cameras
(racks hide rays behind them, the route lies on the floor in perspective), at the cost of one
``mjv_initGeom`` per geom from Python (about 3 us each: 0.7 ms a frame for ~230 geoms).

- Lidar rays from the scanner to each return, coloured by range (red within 0.5 m, through
  amber and yellow to green at 3 m and beyond), from ``env.ranges_m``: what the robot saw, noise,
  dropout and latency included. Beams with no return are not drawn. Every ``ray_stride``-th beam
  is drawn (default 2: 180 rays, enough to read the scan's shape) plus always the near-miss
  monitor's nearest beam, thicker and white. Measured at 640x480 (tools/bench_render.py), all
  360 rays cost about a quarter of the frame rate over 180 (follow camera ~105 -> ~78 frames/s).
- The Minimum Safe Distance envelope: the footprint grown by the monitor's MSD (a rounded
  rectangle on the floor), green while the lidar clearance exceeds it, amber while the monitor
  is in danger (clearance below MSD or TTC below its limit: the penalty is on).
- The near-miss highlight: while the ground-truth clearance is under the event threshold
  (``NearMissEvents`` zone), a translucent red disc under the robot and the envelope in red.
- The global route as a polyline on the floor (simplified to its corners), the lookahead
  subgoal the policy steers to (a small violet sphere) and the goal (a translucent green disc
  of the goal tolerance with a pole, visible from the top camera and from behind the robot).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from warehouse_mj.robot import RobotSpec

# Range colour map: (range in m, RGB) stops, linear in between.
RANGE_STOPS_M = np.array([0.0, 0.5, 1.0, 2.0, 3.0])
RANGE_COLORS = np.array(
    [
        [1.0, 0.05, 0.05],  # touching
        [1.0, 0.15, 0.05],  # within 0.5 m: red
        [1.0, 0.55, 0.0],  # amber
        [1.0, 0.95, 0.1],  # yellow
        [0.15, 0.9, 0.3],  # green at 3 m and beyond
    ]
)
RAY_ALPHA = 1.0  # opaque: translucent geoms take a sorted second pass, ~15% of the frame for 180 rays
ROUTE_RGBA = (0.1, 0.55, 1.0, 0.95)
GOAL_RGBA = (0.1, 0.85, 0.3, 0.45)
GOAL_POLE_RGBA = (0.1, 0.85, 0.3, 1.0)
SUBGOAL_RGBA = (0.7, 0.3, 1.0, 0.9)
ENVELOPE_CLEAR_RGBA = (0.2, 0.95, 0.35, 1.0)
ENVELOPE_DANGER_RGBA = (1.0, 0.7, 0.0, 1.0)
NEAR_MISS_RGBA = (1.0, 0.05, 0.05, 1.0)
NEAR_MISS_DISC_RGBA = (1.0, 0.0, 0.0, 0.35)
NEAREST_RAY_RGBA = (1.0, 1.0, 1.0, 1.0)
FLOOR_Z_M = 0.02  # floor overlays sit this high to stay clear of z-fighting with the floor
ARC_SEGMENTS = 6  # per quarter circle of the envelope's rounded corners
ROUTE_TOLERANCE_M = 0.03  # polyline simplification: corners kept, collinear points dropped


def range_colors(ranges_m: np.ndarray) -> np.ndarray:
    """(B, 4) RGBA for (B,) ranges: red when close, green from 3 m (see RANGE_STOPS_M)."""
    r = np.asarray(ranges_m, dtype=float)
    rgba = np.empty((len(r), 4))
    for channel in range(3):
        rgba[:, channel] = np.interp(r, RANGE_STOPS_M, RANGE_COLORS[:, channel])
    rgba[:, 3] = RAY_ALPHA
    return rgba


def simplify_polyline(points_m: np.ndarray, tolerance_m: float = ROUTE_TOLERANCE_M) -> np.ndarray:
    """Ramer-Douglas-Peucker: the route's corners, without the 0.1 m resampling in between.

    Drawing every resampled point of a 40 m route would take 400 geoms for what 5-10 corners show.
    """
    pts = np.asarray(points_m, dtype=float)
    if len(pts) <= 2:
        return pts
    keep = np.zeros(len(pts), dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, len(pts) - 1)]
    while stack:
        first, last = stack.pop()
        if last - first < 2:
            continue
        a, b = pts[first], pts[last]
        seg = b - a
        inner = pts[first + 1 : last] - a
        length = math.hypot(seg[0], seg[1])
        if length < 1e-12:
            dist = np.hypot(inner[:, 0], inner[:, 1])
        else:
            dist = np.abs(seg[0] * inner[:, 1] - seg[1] * inner[:, 0]) / length
        k = int(np.argmax(dist))
        if dist[k] > tolerance_m:
            mid = first + 1 + k
            keep[mid] = True
            stack.extend([(first, mid), (mid, last)])
    return pts[keep]


def envelope_outline(half_x_m: float, half_y_m: float, grow_m: float, segments: int = ARC_SEGMENTS) -> np.ndarray:
    """(M, 2) closed outline, robot frame: the footprint rectangle grown by ``grow_m`` (Minkowski sum).

    Points at distance ``grow_m`` from the footprint are exactly where the footprint clearance
    equals the MSD: inside this line, the near-miss monitor's clearance is below its envelope.
    """
    corners = (
        (half_x_m, half_y_m, 0.0),
        (-half_x_m, half_y_m, 0.5),
        (-half_x_m, -half_y_m, 1.0),
        (half_x_m, -half_y_m, 1.5),
    )
    points = []
    for cx, cy, start in corners:
        angles = math.pi * (start + np.linspace(0.0, 0.5, segments + 1))
        points.append(np.column_stack([cx + grow_m * np.cos(angles), cy + grow_m * np.sin(angles)]))
    outline = np.concatenate(points)
    return np.concatenate([outline, outline[:1]])


@dataclass(frozen=True)
class OverlayState:
    """The per-frame quantities the overlays show (one robot)."""

    xy: tuple[float, float]
    yaw_rad: float
    ranges_m: np.ndarray  # (B,) as the robot sees them, <= 0: no return
    nearest_beam: int  # the monitor's nearest beam, -1 if none
    msd_m: float
    in_danger: bool  # the monitor's penalty zone: clearance < MSD or TTC < limit
    near_miss: bool  # ground-truth clearance under the event threshold
    subgoal_xy: tuple[float, float] | None


class SceneOverlays:
    """Adds the overlays of one episode to an ``MjvScene`` after each ``update_scene``."""

    def __init__(
        self,
        robot: RobotSpec,
        route_m: np.ndarray,
        goal_xy: tuple[float, float],
        goal_radius_m: float,
        ray_stride: int = 2,
        near_miss_radius_m: float = 0.3,
    ) -> None:
        if ray_stride < 1:
            raise ValueError(f"ray_stride must be >= 1, got {ray_stride}")
        self.robot = robot
        self.ray_stride = int(ray_stride)
        angles = robot.beam_angles_rad()
        self._cos = np.cos(angles)
        self._sin = np.sin(angles)
        self._half_x, self._half_y = robot.footprint_half_extents_m
        self._route = simplify_polyline(route_m)
        self._goal = (float(goal_xy[0]), float(goal_xy[1]))
        self._goal_radius = float(goal_radius_m)
        # the highlight disc: the robot's circumscribed circle plus the event threshold
        self._disc_radius = robot.circumscribed_radius_m + float(near_miss_radius_m)
        self._outline_cache: dict[int, np.ndarray] = {}
        self._identity = np.eye(3).ravel()
        self._zero3 = np.zeros(3)

    @property
    def max_geoms(self) -> int:
        """Upper bound of geoms one frame adds (sizes the scene's geom buffer)."""
        rays = -(-self.robot.lidar_beams // self.ray_stride) + 1
        envelope = 4 * (ARC_SEGMENTS + 1)
        return rays + envelope + len(self._route) + 8

    # ----- geom primitives -----------------------------------------------------------------------
    def _next(self, scene: mujoco.MjvScene) -> mujoco.MjvGeom | None:
        if scene.ngeom >= scene.maxgeom:
            return None  # a full scene drops overlays rather than failing the video
        geom = scene.geoms[scene.ngeom]
        scene.ngeom += 1
        return geom

    def _line(self, scene: mujoco.MjvScene, a: np.ndarray, b: np.ndarray, rgba, width: float) -> None:
        geom = self._next(scene)
        if geom is None:
            return
        mujoco.mjv_initGeom(
            geom,
            mujoco.mjtGeom.mjGEOM_LINE,
            self._zero3,
            self._zero3,
            self._identity,
            np.asarray(rgba, dtype=np.float32),
        )
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_LINE, width, a, b)
        geom.category = mujoco.mjtCatBit.mjCAT_DECOR

    def _shape(self, scene: mujoco.MjvScene, kind: mujoco.mjtGeom, size, pos, rgba) -> None:
        geom = self._next(scene)
        if geom is None:
            return
        mujoco.mjv_initGeom(
            geom,
            kind,
            np.asarray(size, dtype=float),
            np.asarray(pos, dtype=float),
            self._identity,
            np.asarray(rgba, dtype=np.float32),
        )
        geom.category = mujoco.mjtCatBit.mjCAT_DECOR

    def _polyline(self, scene: mujoco.MjvScene, points_xy: np.ndarray, z: float, rgba, width: float) -> None:
        pts = np.column_stack([points_xy, np.full(len(points_xy), z)])
        for a, b in itertools.pairwise(pts):
            self._line(scene, a, b, rgba, width)

    # ----- the overlays --------------------------------------------------------------------------
    def add(self, scene: mujoco.MjvScene, state: OverlayState, line_width: float = 2.0) -> None:
        """Append this frame's overlays to ``scene`` (after ``update_scene``, before rendering)."""
        self._add_route_and_goal(scene, state, line_width)
        self._add_envelope(scene, state, line_width)
        self._add_rays(scene, state, line_width)

    def _add_route_and_goal(self, scene: mujoco.MjvScene, state: OverlayState, width: float) -> None:
        self._polyline(scene, self._route, FLOOR_Z_M, ROUTE_RGBA, 1.5 * width)
        gx, gy = self._goal
        self._shape(scene, mujoco.mjtGeom.mjGEOM_CYLINDER, (self._goal_radius, 0.0, 0.005), (gx, gy, 0.01), GOAL_RGBA)
        self._shape(scene, mujoco.mjtGeom.mjGEOM_CYLINDER, (0.03, 0.0, 0.6), (gx, gy, 0.6), GOAL_POLE_RGBA)
        self._shape(scene, mujoco.mjtGeom.mjGEOM_SPHERE, (0.1, 0.0, 0.0), (gx, gy, 1.25), GOAL_POLE_RGBA)
        if state.subgoal_xy is not None:
            sx, sy = state.subgoal_xy
            self._shape(scene, mujoco.mjtGeom.mjGEOM_SPHERE, (0.08, 0.0, 0.0), (sx, sy, 0.1), SUBGOAL_RGBA)

    def _outline(self, msd_m: float) -> np.ndarray:
        key = round(msd_m * 200.0)  # 5 mm steps: the MSD changes every frame while driving
        outline = self._outline_cache.get(key)
        if outline is None:
            if len(self._outline_cache) > 4096:
                self._outline_cache.clear()
            outline = envelope_outline(self._half_x, self._half_y, key / 200.0)
            self._outline_cache[key] = outline
        return outline

    def _add_envelope(self, scene: mujoco.MjvScene, state: OverlayState, width: float) -> None:
        x, y = state.xy
        c, s = math.cos(state.yaw_rad), math.sin(state.yaw_rad)
        outline = self._outline(max(float(state.msd_m), 0.0)) if math.isfinite(state.msd_m) else self._outline(0.0)
        world = np.column_stack([x + c * outline[:, 0] - s * outline[:, 1], y + s * outline[:, 0] + c * outline[:, 1]])
        if state.near_miss:
            rgba = NEAR_MISS_RGBA
            self._shape(
                scene,
                mujoco.mjtGeom.mjGEOM_CYLINDER,
                (self._disc_radius, 0.0, 0.005),
                (x, y, 0.012),
                NEAR_MISS_DISC_RGBA,
            )
        elif state.in_danger:
            rgba = ENVELOPE_DANGER_RGBA
        else:
            rgba = ENVELOPE_CLEAR_RGBA
        self._polyline(scene, world, FLOOR_Z_M + 0.005, rgba, 1.5 * width)

    def _add_rays(self, scene: mujoco.MjvScene, state: OverlayState, width: float) -> None:
        robot = self.robot
        ranges = np.asarray(state.ranges_m, dtype=float)
        valid = (ranges >= robot.lidar_range_min_m) & (ranges <= robot.lidar_range_max_m)
        beams = np.flatnonzero(valid[:: self.ray_stride]) * self.ray_stride
        if len(beams) == 0 and state.nearest_beam < 0:
            return
        x, y = state.xy
        c, s = math.cos(state.yaw_rad), math.sin(state.yaw_rad)
        z = robot.lidar_height_m
        origin = np.array([x + c * robot.lidar_x_m, y + s * robot.lidar_x_m, z])
        r = ranges[beams]
        # beam directions in the world: beam angle + heading
        dx = c * self._cos[beams] - s * self._sin[beams]
        dy = s * self._cos[beams] + c * self._sin[beams]
        ends = np.column_stack([origin[0] + r * dx, origin[1] + r * dy, np.full(len(beams), z)])
        colors = range_colors(r).astype(np.float32)
        for end, rgba in zip(ends, colors, strict=True):
            self._line(scene, origin, end, rgba, width * 0.5)
        k = state.nearest_beam
        if 0 <= k < len(ranges) and valid[k]:
            rk = ranges[k]
            ex = origin[0] + rk * (c * self._cos[k] - s * self._sin[k])
            ey = origin[1] + rk * (s * self._cos[k] + c * self._sin[k])
            self._line(scene, origin, np.array([ex, ey, z]), NEAREST_RAY_RGBA, 1.5 * width)
