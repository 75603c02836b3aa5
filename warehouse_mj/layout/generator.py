"""Seeded warehouse generation: from LayoutParams and a seed to a checked Layout.

The stack of bands along +y is described in params.py. The seed decides how the spare floor is
spread, the length of each rack segment, which cross-aisle gaps racks close (T-junctions),
which cross-aisles the inner AGV loops use, and where sorting stations and docks stand.

AGV tracks, all closed loops on lane centrelines:
  track_a: the front loop, east along the main aisle's south lane, north up the east perimeter
           cross-aisle, west along the dock corridor, south down the west perimeter cross-aisle;
  track_b*: inner loops, east along the bottom aisle, north up one interior cross-aisle to the
           main aisle's north lane, west along it, south down another interior cross-aisle.
Each inner loop crosses track_a twice on the main aisle, and runs through every blind
intersection of its cross-aisles. Loops never share a stretch of lane.
"""

from __future__ import annotations

import math

import numpy as np

from warehouse_mj.layout.grid import OccupancyGrid
from warehouse_mj.layout.params import (
    AISLE_SIDE_CLEARANCE_M,
    CONVEYOR_SIZE_M,
    DOCK_SIZE_M,
    DOCK_SPACING_M,
    TABLE_SIZE_M,
    LayoutError,
    LayoutParams,
)
from warehouse_mj.layout.types import Aisle, Box, Intersection, Layout, Pose, Track
from warehouse_mj.robot import RobotSpec, load_robot_spec

GRID_RESOLUTION_M = 0.05
# Margin around the footprint that a candidate pose keeps free of fixed obstacles.
CANDIDATE_MARGIN_M = 0.1
# Gap between a docked or station-side robot and the equipment it faces.
APPROACH_GAP_M = AISLE_SIDE_CLEARANCE_M


def _spread(rng: np.random.Generator, slack: float, parts: int) -> np.ndarray:
    """Split ``slack`` metres into ``parts`` random non-negative gaps that sum to it."""
    if parts <= 0:
        return np.zeros(0)
    return slack * rng.dirichlet(np.ones(parts))


class _Builder:
    """Holds the intermediate geometry while one layout is generated."""

    def __init__(self, params: LayoutParams, seed: int, robot: RobotSpec) -> None:
        self.p = params
        self.robot = robot
        self.rng = np.random.default_rng(seed)
        self.boxes: list[Box] = []

    # ----- bands and columns ---------------------------------------------------------------
    def bands(self) -> None:
        """Place every band along y and every cross-aisle along x."""
        p, rng = self.p, self.rng
        t, c = p.wall_thickness_m, p.cross_aisle_width_m
        y = t
        self.bottom_y = y + 0.5 * c
        y += c
        self.rows: list[tuple[float, float]] = []
        for r in range(p.rack_rows):
            self.rows.append((y, y + p.rack_depth_m))
            y += p.rack_depth_m + (p.aisle_width_m if r < p.rack_rows - 1 else 0.0)
        self.storage_top = y
        self.main_y = y + 0.5 * p.main_aisle_width_m
        y += p.main_aisle_width_m
        slack_y = p.floor_width_m - p.required_width_m()
        self.sorting_band = (y, y + p.sorting_zone_depth_m + slack_y)
        y = self.sorting_band[1]
        self.dock_corridor_y = y + 0.5 * p.dock_corridor_width_m
        y += p.dock_corridor_width_m
        self.dock_band = (y, y + p.dock_zone_depth_m)

        lengths = p.rack_length_m * (1.0 + p.segment_jitter * rng.uniform(-1.0, 1.0, p.rack_segments))
        lengths *= p.rack_segments * p.rack_length_m / lengths.sum()
        slack_x = p.floor_length_m - p.required_length_m()
        x = t + rng.uniform(0.0, slack_x)
        self.cross_x: list[float] = []
        self.segments: list[tuple[float, float]] = []
        for k in range(p.rack_segments + 1):
            self.cross_x.append(x + 0.5 * c)
            x += c
            if k < p.rack_segments:
                self.segments.append((x, x + lengths[k]))
                x += lengths[k]
        self.lane_offset = 0.25 * p.main_aisle_width_m

    def inner_loop_columns(self) -> list[tuple[int, int]]:
        """Pairs of interior cross-aisles (i < j) that carry inner AGV loops, disjoint in x."""
        interior = list(range(1, self.p.rack_segments))
        if len(interior) < 2:
            return []
        loops = 2 if len(interior) >= 4 else 1
        # Cut the interior columns into `loops` disjoint runs and pick a pair in each.
        cuts = np.array_split(np.array(interior), loops)
        pairs = []
        for run in cuts:
            if len(run) < 2:
                continue
            i, j = sorted(self.rng.choice(run, size=2, replace=False).tolist())
            pairs.append((int(i), int(j)))
        return pairs

    # ----- fixed obstacles ------------------------------------------------------------------
    def add_box(self, name: str, kind: str, x0: float, x1: float, y0: float, y1: float, height: float) -> None:
        """Add an axis-aligned box spanning [x0, x1] x [y0, y1] from the floor to ``height``."""
        self.boxes.append(
            Box(
                name=name,
                kind=kind,
                center_m=(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * height),
                half_size_m=(0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.5 * height),
            )
        )

    def walls(self) -> None:
        """The four outer walls, inside the floor's bounds."""
        p = self.p
        t, length, width, h = p.wall_thickness_m, p.floor_length_m, p.floor_width_m, p.wall_height_m
        self.add_box("wall_south", "wall", 0.0, length, 0.0, t, h)
        self.add_box("wall_north", "wall", 0.0, length, width - t, width, h)
        self.add_box("wall_west", "wall", 0.0, t, t, width - t, h)
        self.add_box("wall_east", "wall", length - t, length, t, width - t, h)

    def racks(self, reserved_columns: set[int]) -> None:
        """Rack rows, cut at every cross-aisle except the gaps the seed closes."""
        p = self.p
        for r, (y0, y1) in enumerate(self.rows):
            start = 0
            piece = 0
            for j in range(p.rack_segments):
                gap = j + 1  # the cross-aisle after segment j
                closed = (
                    gap < p.rack_segments and gap not in reserved_columns and self.rng.random() < p.blocked_gap_fraction
                )
                if closed:
                    continue
                x0 = self.segments[start][0]
                x1 = self.segments[j][1]
                self.add_box(f"rack_r{r}_{piece}", "rack", x0, x1, y0, y1, p.rack_height_m)
                piece += 1
                start = j + 1

    def sorting_stations(self) -> list[Pose]:
        """Tables and conveyors in the sorting band; returns the pose in front of each."""
        p, rng = self.p, self.rng
        if p.sorting_stations == 0:
            return []
        c = p.cross_aisle_width_m
        lo = self.cross_x[0] + 0.5 * c
        hi = self.cross_x[-1] - 0.5 * c
        sizes = [CONVEYOR_SIZE_M if rng.random() < 0.5 else TABLE_SIZE_M for _ in range(p.sorting_stations)]
        gap = p.aisle_width_m
        # Conveyors that do not fit become tables (validate() guarantees tables fit).
        for n in range(len(sizes)):
            if sum(s[0] for s in sizes) + gap * (len(sizes) - 1) <= hi - lo:
                break
            sizes[n] = TABLE_SIZE_M
        slack = hi - lo - sum(s[0] for s in sizes) - gap * (len(sizes) - 1)
        spare = _spread(rng, slack, len(sizes) + 1)
        band_hi = self.sorting_band[1]
        poses = []
        x = lo + spare[0]
        for n, (length, depth, height) in enumerate(sizes):
            kind = "conveyor" if length == CONVEYOR_SIZE_M[0] else "sorting_table"
            y1 = band_hi - 0.1
            y0 = y1 - depth
            self.add_box(f"{kind}_{n}", kind, x, x + length, y0, y1, height)
            pose_y = y0 - APPROACH_GAP_M - 0.5 * self.robot.footprint_length_m
            poses.append(Pose(f"sorting_{n}", "sorting", x + 0.5 * length, pose_y, 0.5 * math.pi))
            x += length + gap + spare[n + 1]
        return poses

    def docks(self) -> list[Pose]:
        """Charging docks against the north wall; returns the docking pose in front of each."""
        p = self.p
        if p.docks == 0:
            return []
        t = p.wall_thickness_m
        lo, hi = t, p.floor_length_m - t
        slack = hi - lo - p.docks * DOCK_SPACING_M
        spare = _spread(self.rng, slack, p.docks + 1)
        width, depth, height = DOCK_SIZE_M
        wall_y = p.floor_width_m - t
        poses = []
        x = lo + spare[0]
        for n in range(p.docks):
            cx = x + 0.5 * DOCK_SPACING_M
            self.add_box(f"dock_{n}", "dock", cx - 0.5 * width, cx + 0.5 * width, wall_y - depth, wall_y, height)
            pose_y = wall_y - depth - APPROACH_GAP_M - 0.5 * self.robot.footprint_length_m
            poses.append(Pose(f"dock_{n}", "dock", cx, pose_y, 0.5 * math.pi))
            x += DOCK_SPACING_M + spare[n + 1]
        return poses

    # ----- topology -------------------------------------------------------------------------
    def aisles(self) -> list[Aisle]:
        """Centrelines of every aisle, corridor and cross-aisle."""
        p = self.p
        x_w, x_e = self.cross_x[0], self.cross_x[-1]
        out = [
            Aisle("bottom_aisle", "perimeter_aisle", (x_w, self.bottom_y), (x_e, self.bottom_y), p.cross_aisle_width_m)
        ]
        for r in range(1, p.rack_rows):
            y = self.rows[r - 1][1] + 0.5 * p.aisle_width_m
            out.append(Aisle(f"aisle_{r}", "aisle", (x_w, y), (x_e, y), p.aisle_width_m))
        for k, x in enumerate(self.cross_x):
            top = self.dock_corridor_y if k in (0, len(self.cross_x) - 1) else self.main_y
            out.append(Aisle(f"cross_aisle_{k}", "cross_aisle", (x, self.bottom_y), (x, top), p.cross_aisle_width_m))
        out.append(Aisle("main_aisle", "main_aisle", (x_w, self.main_y), (x_e, self.main_y), p.main_aisle_width_m))
        out.append(
            Aisle(
                "dock_corridor",
                "dock_corridor",
                (x_w, self.dock_corridor_y),
                (x_e, self.dock_corridor_y),
                p.dock_corridor_width_m,
            )
        )
        return out

    def tracks(self, pairs: list[tuple[int, int]]) -> list[Track]:
        """The AGV loops (see the module docstring)."""
        x_w, x_e = self.cross_x[0], self.cross_x[-1]
        south_lane = self.main_y - self.lane_offset
        north_lane = self.main_y + self.lane_offset
        out = [
            Track(
                "track_a",
                ((x_w, south_lane), (x_e, south_lane), (x_e, self.dock_corridor_y), (x_w, self.dock_corridor_y)),
            )
        ]
        for n, (i, j) in enumerate(pairs):
            xi, xj = self.cross_x[i], self.cross_x[j]
            out.append(
                Track(f"track_b{n}", ((xi, self.bottom_y), (xj, self.bottom_y), (xj, north_lane), (xi, north_lane)))
            )
        return out


def _intersections(aisles: list[Aisle], grid: OccupancyGrid, robot: RobotSpec) -> list[Intersection]:
    """Crossings of horizontal and vertical centrelines with at least three open arms."""
    horizontal = [a for a in aisles if a.start_m[1] == a.end_m[1]]
    vertical = [a for a in aisles if a.start_m[0] == a.end_m[0]]
    out = []
    for h in horizontal:
        for v in vertical:
            x, y = v.start_m[0], h.start_m[1]
            if not (min(h.start_m[0], h.end_m[0]) - 1e-6 <= x <= max(h.start_m[0], h.end_m[0]) + 1e-6):
                continue
            if not (min(v.start_m[1], v.end_m[1]) - 1e-6 <= y <= max(v.start_m[1], v.end_m[1]) + 1e-6):
                continue
            reach_x = 0.5 * v.width_m + 0.6
            reach_y = 0.5 * h.width_m + 0.6
            arms = {"+x": (x + reach_x, y), "-x": (x - reach_x, y), "+y": (x, y + reach_y), "-y": (x, y - reach_y)}
            clearance = grid.clearance_at(np.array(list(arms.values())))
            open_arms = tuple(name for name, ok in zip(arms, clearance > robot.inscribed_radius_m, strict=True) if ok)
            if len(open_arms) < 3:
                continue
            corner_x = 0.5 * v.width_m + 0.4
            corner_y = 0.5 * h.width_m + 0.4
            corners = np.array([[x + sx * corner_x, y + sy * corner_y] for sx in (-1, 1) for sy in (-1, 1)])
            cells = grid.world_to_cell(corners)
            occluded = int(np.count_nonzero(grid.occupied[cells[:, 0], cells[:, 1]]))
            out.append(Intersection(f"x_{h.name}_{v.name}", (x, y), (h.name, v.name), open_arms, occluded >= 2))
    return out


def _aisle_candidates(builder: _Builder, inner_pairs: list[tuple[int, int]]) -> list[Pose]:
    """A pose at the middle of each rack segment along every aisle (bottom aisle off the AGV loops)."""
    p, rng = builder.p, builder.rng
    under_loops = {seg for i, j in inner_pairs for seg in range(i, j)}
    poses = []
    lanes = [("bottom", builder.bottom_y)] + [
        (f"aisle{r}", builder.rows[r - 1][1] + 0.5 * p.aisle_width_m) for r in range(1, p.rack_rows)
    ]
    for label, y in lanes:
        for s, (x0, x1) in enumerate(builder.segments):
            if label == "bottom" and s in under_loops:
                continue
            yaw = 0.0 if rng.random() < 0.5 else math.pi
            poses.append(Pose(f"{label}_seg{s}", "aisle", 0.5 * (x0 + x1), y, yaw))
    return poses


def check_candidates(layout_grid: OccupancyGrid, candidates: list[Pose], robot: RobotSpec) -> None:
    """Raise LayoutError unless every candidate is free and all are mutually reachable."""
    half = robot.footprint_half_extents_m
    for pose in candidates:
        if not layout_grid.rectangle_is_free(pose.as_array(), half, CANDIDATE_MARGIN_M):
            raise LayoutError(f"candidate pose {pose.name} at ({pose.x_m:.2f}, {pose.y_m:.2f}) is not in free space")
    labels = layout_grid.components(robot.inscribed_radius_m)
    cells = layout_grid.world_to_cell(np.array([[p.x_m, p.y_m] for p in candidates]))
    found = labels[cells[:, 0], cells[:, 1]]
    if np.any(found == 0) or len(set(found.tolist())) > 1:
        raise LayoutError("candidate poses are not all reachable from each other with the footprint inflated")


def generate_layout(
    params: LayoutParams, seed: int, robot: RobotSpec | None = None, preset: str | None = None
) -> Layout:
    """Generate and check one warehouse. Same params and seed, same layout, bit for bit."""
    robot = robot or load_robot_spec()
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise LayoutError(f"seed must be a non-negative integer, got {seed!r}")
    params.validate(robot)
    b = _Builder(params, int(seed), robot)
    b.bands()
    pairs = b.inner_loop_columns()
    b.walls()
    b.racks(reserved_columns={k for pair in pairs for k in pair})
    sorting_poses = b.sorting_stations()
    dock_poses = b.docks()
    aisle_poses = _aisle_candidates(b, pairs)
    boxes = tuple(b.boxes)
    grid = OccupancyGrid.empty(params.floor_length_m, params.floor_width_m, GRID_RESOLUTION_M).with_boxes(
        np.array([bx.center_m[:2] for bx in boxes]),
        np.array([bx.half_size_m[:2] for bx in boxes]),
        np.array([bx.yaw_rad for bx in boxes]),
    )
    candidates = aisle_poses + sorting_poses + dock_poses
    if len(candidates) < 2:
        raise LayoutError(
            "the layout has fewer than 2 candidate start/goal poses: add rows, segments, docks or stations"
        )
    check_candidates(grid, candidates, robot)
    aisles = b.aisles()
    return Layout(
        seed=int(seed),
        preset=preset,
        params=params,
        bounds_m=(0.0, 0.0, params.floor_length_m, params.floor_width_m),
        boxes=boxes,
        aisles=tuple(aisles),
        intersections=tuple(_intersections(aisles, grid, robot)),
        tracks=tuple(b.tracks(pairs)),
        candidates=tuple(candidates),
        grid=grid,
    )
