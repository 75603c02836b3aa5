"""Occupancy grid of a layout: rasterised boxes, clearance field, inflation and connectivity.

Row ``i`` of the grid is y = origin_y + (i + 0.5) * resolution, column ``j`` is
x = origin_x + (j + 0.5) * resolution: row 0 is the bottom of the floor (y up, as in the world).
"""

from __future__ import annotations

import base64
from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np

GRID_ENCODING = "base64-packbits-row-major-y-up"


@dataclass(frozen=True)
class OccupancyGrid:
    """A boolean grid of occupied cells with its origin (metres) and resolution (metres/cell)."""

    occupied: np.ndarray
    origin_m: tuple[float, float]
    resolution_m: float

    @classmethod
    def empty(cls, width_m: float, height_m: float, resolution_m: float, origin_m=(0.0, 0.0)) -> OccupancyGrid:
        """A free grid covering width_m x height_m from origin_m."""
        cols = int(np.ceil(width_m / resolution_m - 1e-9))
        rows = int(np.ceil(height_m / resolution_m - 1e-9))
        return cls(np.zeros((rows, cols), dtype=bool), (float(origin_m[0]), float(origin_m[1])), resolution_m)

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) = (cells along y, cells along x)."""
        return self.occupied.shape

    def cell_centers(self) -> tuple[np.ndarray, np.ndarray]:
        """Centres of every column (x) and every row (y), in metres."""
        rows, cols = self.shape
        xs = self.origin_m[0] + (np.arange(cols) + 0.5) * self.resolution_m
        ys = self.origin_m[1] + (np.arange(rows) + 0.5) * self.resolution_m
        return xs, ys

    def world_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """(..., 2) world points to (..., 2) integer (row, col) indices, clipped to the grid."""
        xy = np.asarray(xy, dtype=float)
        rows, cols = self.shape
        cells = np.empty((*xy.shape[:-1], 2), dtype=int)
        # minimum(maximum()) rather than np.clip and np.stack: the same integers, a fraction of the
        # call overhead (resets call this thousands of times on a few points each)
        np.floor((xy[..., 1] - self.origin_m[1]) / self.resolution_m, out=cells[..., 0], casting="unsafe")
        np.floor((xy[..., 0] - self.origin_m[0]) / self.resolution_m, out=cells[..., 1], casting="unsafe")
        np.minimum(np.maximum(cells, 0, out=cells), (rows - 1, cols - 1), out=cells)
        return cells

    def cell_to_world(self, cells: np.ndarray) -> np.ndarray:
        """(..., 2) (row, col) indices to (..., 2) world points at the cell centres."""
        cells = np.asarray(cells)
        x = self.origin_m[0] + (cells[..., 1] + 0.5) * self.resolution_m
        y = self.origin_m[1] + (cells[..., 0] + 0.5) * self.resolution_m
        return np.stack([x, y], axis=-1)

    # ----- rasterisation -----------------------------------------------------------------
    def _box_window(
        self, center_xy: tuple[float, float], half_xy: tuple[float, float], yaw_rad: float
    ) -> tuple[slice, slice, np.ndarray] | None:
        """Rows, cols and mask of the cells whose centre lies in a rotated box (None if none)."""
        xs, ys = self.cell_centers()
        (cx, cy), (hx, hy) = center_xy, half_xy
        c, s = np.cos(yaw_rad), np.sin(yaw_rad)
        reach_x = abs(c) * hx + abs(s) * hy
        reach_y = abs(s) * hx + abs(c) * hy
        j0, j1 = np.searchsorted(xs, [cx - reach_x, cx + reach_x])
        i0, i1 = np.searchsorted(ys, [cy - reach_y, cy + reach_y])
        if j0 >= j1 or i0 >= i1:
            return None
        dx = xs[None, j0:j1] - cx
        dy = ys[i0:i1, None] - cy
        local_x = c * dx + s * dy
        local_y = -s * dx + c * dy
        inside = (np.abs(local_x) <= hx + 1e-9) & (np.abs(local_y) <= hy + 1e-9)
        return slice(i0, i1), slice(j0, j1), inside

    def with_boxes(self, centers_xy: np.ndarray, half_sizes_xy: np.ndarray, yaws_rad: np.ndarray) -> OccupancyGrid:
        """Return a copy with every cell whose centre lies in one of the (rotated) boxes occupied."""
        occupied = self.occupied.copy()
        for center, half, yaw in zip(centers_xy, half_sizes_xy, yaws_rad, strict=True):
            window = self._box_window(tuple(center), tuple(half), float(yaw))
            if window is not None:
                rows, cols, inside = window
                occupied[rows, cols] |= inside
        return OccupancyGrid(occupied, self.origin_m, self.resolution_m)

    # ----- clearance and connectivity ----------------------------------------------------
    @cached_property
    def clearance_m(self) -> np.ndarray:
        """Distance in metres from each cell centre to the nearest occupied cell (0 on obstacles)."""
        free = (~self.occupied).astype(np.uint8)
        dist = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        return dist.astype(np.float64) * self.resolution_m

    def free_with_clearance(self, radius_m: float) -> np.ndarray:
        """Cells whose centre is more than radius_m from every obstacle: the inflated free space."""
        return self.clearance_m > radius_m

    def components(self, radius_m: float) -> np.ndarray:
        """Label of the 8-connected component of each cell in the space inflated by radius_m.

        Label 0 marks cells that are not free at that inflation.
        """
        free = self.free_with_clearance(radius_m).astype(np.uint8)
        _, labels = cv2.connectedComponents(free, connectivity=8)
        return labels

    def clearance_at(self, xy: np.ndarray) -> np.ndarray:
        """Clearance in metres at world points (nearest cell)."""
        cells = self.world_to_cell(xy)
        return self.clearance_m[cells[..., 0], cells[..., 1]]

    def rectangle_is_free(self, pose_xyyaw: np.ndarray, half_extents_m: tuple[float, float], margin_m: float) -> bool:
        """Whether a rectangle at a pose, grown by margin_m, covers no occupied cell centre."""
        x, y, yaw = (float(v) for v in pose_xyyaw)
        half = (half_extents_m[0] + margin_m, half_extents_m[1] + margin_m)
        window = self._box_window((x, y), half, yaw)
        if window is None:
            return True
        rows, cols, inside = window
        return not bool(np.any(self.occupied[rows, cols] & inside))

    # ----- serialisation -----------------------------------------------------------------
    def to_dict(self) -> dict:
        """JSON form: packed bits of the row-major grid, base64, row 0 at the bottom."""
        rows, cols = self.shape
        data = base64.b64encode(np.packbits(self.occupied.ravel()).tobytes()).decode("ascii")
        return {
            "encoding": GRID_ENCODING,
            "resolution_m": self.resolution_m,
            "origin_m": list(self.origin_m),
            "rows": rows,
            "cols": cols,
            "data": data,
        }

    @classmethod
    def from_dict(cls, payload: dict) -> OccupancyGrid:
        """Inverse of to_dict."""
        if payload.get("encoding") != GRID_ENCODING:
            raise ValueError(f"unknown occupancy encoding {payload.get('encoding')!r}")
        rows, cols = int(payload["rows"]), int(payload["cols"])
        bits = np.unpackbits(np.frombuffer(base64.b64decode(payload["data"]), dtype=np.uint8))
        occupied = bits[: rows * cols].reshape(rows, cols).astype(bool)
        origin = payload["origin_m"]
        return cls(occupied, (float(origin[0]), float(origin[1])), float(payload["resolution_m"]))
