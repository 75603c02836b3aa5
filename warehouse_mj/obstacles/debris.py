"""Debris: dropped packages, small static boxes placed in the narrow aisles at each reset.

Debris makes the map wrong (it is not in the layout's occupancy grid) without making a task
impossible. Each piece stands against one side of a narrow aisle (``Aisle.kind == "aisle"``),
next to a rack face, at a random place along the aisle, so that the aisle keeps a passage of
at least the robot's width + 2 x ``side_clearance_m`` (the layout's 2 x 0.2 m rule). Rules:

* at most one piece per aisle segment (the stretch between two cross-aisles), and the pieces
  are spread round-robin over the aisles before a second segment of an aisle is used;
* no piece within a robot's turning circle of a candidate start/goal pose (the poses sit on
  the aisle centrelines), nor within ``keepout_radius_m`` of the given keepout points;
* after placing, the pieces are rasterised into a copy of the layout grid and every candidate
  pose must still lie in one connected component of free space inflated by the robot's
  inscribed radius; a piece that breaks this is dropped.

The rules already guarantee that check: each piece leaves a straight passage wider than the
robot beside it, in a segment open at both ends, with no other piece in that segment. The
environment therefore skips the global check (``verify=False``) on its reset path, where the
check's distance transform of the whole floor would cost more than the rest of a reset; the
tests run it over many seeds.

When fewer spots exist than requested, as many pieces as fit are placed: ``Debris.count`` may be
smaller than asked. Pieces are taller than the lidar plane so the robot can see them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from warehouse_mj import validation
from warehouse_mj.errors import UserError
from warehouse_mj.geometry import line_parameters, pairwise_distances_m

if TYPE_CHECKING:  # the layout package imports MuJoCo (through the robot spec); obstacles do not
    from warehouse_mj.layout.grid import OccupancyGrid
    from warehouse_mj.layout.types import Aisle, Layout
    from warehouse_mj.robot import RobotSpec

_POSITIONS = 64  # candidate positions along a segment


@dataclass(frozen=True)
class DebrisConfig:
    """Sizes of the debris pieces and how they are placed."""

    edge_range_m: tuple[float, float] = (0.3, 0.5)  # footprint edges, drawn independently
    height_range_m: tuple[float, float] = (0.25, 0.4)  # above the 0.2 m lidar plane
    yaw_jitter_rad: float = 0.3  # a piece is turned by up to this from the aisle's direction
    side_gap_m: float = 0.03  # between a piece and the rack face it stands against
    side_clearance_m: float = 0.2  # free floor on each side of the robot in the passage left
    pose_margin_m: float = 0.1  # kept beyond the robot's turning circle around candidate poses

    @property
    def max_size_m(self) -> tuple[float, float, float]:
        """Largest (length, width, height) a piece can have: what a geom slot must be able to hold."""
        return (self.edge_range_m[1], self.edge_range_m[1], self.height_range_m[1])

    def validate(self, robot: RobotSpec | None = None) -> None:
        """Raise UserError, with a one-line reason, unless every field is usable."""
        owner = "DebrisConfig"
        validation.number_pair(self.edge_range_m, "edge_range_m", owner, low=0.0, low_open=True)
        validation.number_pair(self.height_range_m, "height_range_m", owner, low=0.0, low_open=True)
        for name in ("yaw_jitter_rad", "side_gap_m", "side_clearance_m", "pose_margin_m"):
            validation.non_negative(getattr(self, name), name, owner)
        if robot is not None and self.height_range_m[0] <= robot.lidar_height_m:
            raise UserError(
                f"DebrisConfig.height_range_m starts at {self.height_range_m[0]:g} m, not above the lidar "
                f"plane at {robot.lidar_height_m:g} m: the robot could not see the debris"
            )


@dataclass(frozen=True, eq=False)
class Debris:
    """Debris boxes of one episode, standing on the floor."""

    center_xy: np.ndarray  # (count, 2) m
    half_size_m: np.ndarray  # (count, 3): half length, half width, half height
    yaw_rad: np.ndarray  # (count,)

    @property
    def count(self) -> int:
        """Number of pieces."""
        return len(self.center_xy)

    @property
    def center_xyz(self) -> np.ndarray:
        """(count, 3) box centres: each box stands on the floor."""
        return np.concatenate([self.center_xy, self.half_size_m[:, 2:3]], axis=1)

    @classmethod
    def empty(cls) -> Debris:
        """No debris."""
        return cls(np.zeros((0, 2)), np.zeros((0, 3)), np.zeros(0))


def debris_grid(layout: Layout, debris: Debris) -> OccupancyGrid:
    """The layout's occupancy grid with the debris rasterised into it (a copy)."""
    if debris.count == 0:
        return layout.grid.with_boxes(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    return layout.grid.with_boxes(debris.center_xy, debris.half_size_m[:, :2], debris.yaw_rad)


def _aisle_frame(aisle: Aisle) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Start point, unit direction, left normal and length of an aisle's centreline."""
    start = np.asarray(aisle.start_m, dtype=np.float64)
    along = np.asarray(aisle.end_m, dtype=np.float64) - start
    length = float(np.linalg.norm(along))
    direction = along / max(length, 1e-12)
    return start, direction, np.array([-direction[1], direction[0]]), length


def aisle_segments(layout: Layout, aisle: Aisle) -> list[tuple[float, float]]:
    """Stretches [t0, t1] (m along the centreline) of an aisle between the cross-aisles over it."""
    return list(_segments(layout.aisles, aisle))


@lru_cache(maxsize=1024)
def _segments(aisles: tuple[Aisle, ...], aisle: Aisle) -> tuple[tuple[float, float], ...]:
    """aisle_segments, cached: a layout's aisles never change, and every episode reset asks again."""
    start, direction, _, length = _aisle_frame(aisle)
    crossed = []  # intervals of the centreline inside a cross-aisle
    for other in aisles:
        if other.kind != "cross_aisle":
            continue
        o_start, o_dir, _, o_len = _aisle_frame(other)
        meet = line_parameters(start, direction, o_start, o_dir, parallel_tol=1e-9)
        if meet is None:
            continue
        t, u, denom = meet
        if -1e-6 <= t <= length + 1e-6 and -1e-6 <= u <= o_len + 1e-6:
            half = 0.5 * other.width_m / abs(denom)
            crossed.append((t - half, t + half))
    segments = []
    cursor = 0.0
    for a, b in sorted(crossed):
        if a > cursor + 1e-6:
            segments.append((cursor, min(a, length)))
        cursor = max(cursor, b)
    if length > cursor + 1e-6:
        segments.append((cursor, length))
    return tuple(segments)


def _connected(grid: OccupancyGrid, candidates_xy: np.ndarray, radius_m: float) -> bool:
    """Whether every candidate lies in one component of free space inflated by radius_m."""
    if len(candidates_xy) == 0:
        return True
    labels = grid.components(radius_m)
    cells = grid.world_to_cell(candidates_xy)
    found = labels[cells[:, 0], cells[:, 1]]
    return bool(np.all(found > 0) and np.all(found == found[0]))


def place_debris(
    layout: Layout,
    rng: np.random.Generator,
    count: int,
    keepout_xy: np.ndarray | None,
    keepout_radius_m: float,
    robot: RobotSpec,
    cfg: DebrisConfig | None = None,
    verify: bool = True,
) -> Debris:
    """Place up to ``count`` debris pieces in the narrow aisles (see the module docstring).

    ``verify=False`` skips the global connectivity check that the placement rules make redundant.
    """
    cfg = cfg or DebrisConfig()
    cfg.validate(robot)
    validation.count(count, "debris count")
    if count == 0:
        return Debris.empty()
    keepout = np.zeros((0, 2)) if keepout_xy is None else np.asarray(keepout_xy, dtype=np.float64).reshape(-1, 2)
    candidates_xy = np.array([[p.x_m, p.y_m] for p in layout.candidates]).reshape(-1, 2)
    passage_m = robot.footprint_width_m + 2.0 * cfg.side_clearance_m
    pose_reach_m = robot.circumscribed_radius_m + cfg.pose_margin_m
    grid = layout.grid

    # Every (aisle, segment) slot, visited round-robin over the aisles in a random order.
    aisles = [a for a in layout.aisles if a.kind == "aisle"]
    slots = [(a, seg) for a in aisles for seg in _segments(layout.aisles, a)]
    order = rng.permutation(len(slots))
    seen: dict[str, int] = {}
    rank = []
    for index in order:
        name = slots[index][0].name
        rank.append(seen.get(name, 0))
        seen[name] = rank[-1] + 1
    order = order[np.argsort(rank, kind="stable")]

    centers, halves, yaws = [], [], []
    for index in order:
        if len(centers) == count:
            break
        aisle, (lo, hi) = slots[index]
        piece = _place_in_segment(
            grid, aisle, lo, hi, rng, cfg, passage_m, candidates_xy, pose_reach_m, keepout, keepout_radius_m
        )
        if piece is not None:
            centers.append(piece[0])
            halves.append(piece[1])
            yaws.append(piece[2])
    if not centers:
        return Debris.empty()
    debris = Debris(np.array(centers), np.array(halves), np.array(yaws))
    radius_m = robot.inscribed_radius_m
    if not verify or _connected(debris_grid(layout, debris), candidates_xy, radius_m):
        return debris
    # Some piece cuts the floor: add them one at a time and keep those that leave it connected.
    keep: list[int] = []
    for k in range(debris.count):
        trial = Debris(debris.center_xy[[*keep, k]], debris.half_size_m[[*keep, k]], debris.yaw_rad[[*keep, k]])
        if _connected(debris_grid(layout, trial), candidates_xy, radius_m):
            keep.append(k)
    return Debris(debris.center_xy[keep], debris.half_size_m[keep], debris.yaw_rad[keep])


def _place_in_segment(
    grid: OccupancyGrid,
    aisle: Aisle,
    lo: float,
    hi: float,
    rng: np.random.Generator,
    cfg: DebrisConfig,
    passage_m: float,
    candidates_xy: np.ndarray,
    pose_reach_m: float,
    keepout: np.ndarray,
    keepout_radius_m: float,
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """One piece against a rack face in the aisle stretch [lo, hi], or None if none fits."""
    start, direction, normal, _ = _aisle_frame(aisle)
    room_across = aisle.width_m - passage_m - cfg.side_gap_m
    e_lo, e_hi = cfg.edge_range_m
    if room_across < e_lo:
        return None
    along_m, across_m = rng.uniform(e_lo, e_hi, 2)
    height_m = rng.uniform(*cfg.height_range_m)
    turn = rng.uniform(-cfg.yaw_jitter_rad, cfg.yaw_jitter_rad)
    c, s = abs(math.cos(turn)), abs(math.sin(turn))
    extent_across = c * across_m + s * along_m
    if extent_across > room_across:  # too wide turned: straighten it and trim it to the room left
        turn, c, s = 0.0, 1.0, 0.0
        across_m = min(across_m, room_across)
        extent_across = across_m
    extent_along = c * along_m + s * across_m
    side = 1.0 if rng.random() < 0.5 else -1.0
    offset = side * (0.5 * aisle.width_m - cfg.side_gap_m - 0.5 * extent_across)

    # Positions along the stretch that keep clear of the candidate poses and the keepout.
    t = np.linspace(lo + 0.5 * extent_along + 0.05, hi - 0.5 * extent_along - 0.05, _POSITIONS)
    if t.size == 0 or t[0] > t[-1]:
        return None
    points = start + t[:, None] * direction + offset * normal
    piece_reach = 0.5 * math.hypot(extent_along, extent_across)
    ok = np.ones(len(t), dtype=bool)
    if len(candidates_xy):
        ok &= np.all(pairwise_distances_m(points, candidates_xy) > pose_reach_m + piece_reach, axis=1)
    if len(keepout):
        ok &= np.all(pairwise_distances_m(points, keepout) > keepout_radius_m + piece_reach, axis=1)
    # Only against a rack face: the floor just behind the piece must be occupied.
    behind = side * (0.5 * aisle.width_m + 2.0 * grid.resolution_m)
    shifts = np.array([-0.5 * extent_along, 0.0, 0.5 * extent_along])
    probes = start + (t + shifts[:, None])[..., None] * direction + behind * normal  # (3, positions, 2)
    cells = grid.world_to_cell(probes)
    ok &= grid.occupied[cells[..., 0], cells[..., 1]].all(axis=0)
    choices = np.flatnonzero(ok)
    if choices.size == 0:
        return None
    center = points[choices[rng.integers(choices.size)]]
    yaw = math.atan2(direction[1], direction[0]) + turn
    return center, np.array([0.5 * along_m, 0.5 * across_m, 0.5 * height_m]), yaw


__all__ = ["Debris", "DebrisConfig", "aisle_segments", "debris_grid", "place_debris"]
