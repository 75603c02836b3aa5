"""The generated warehouse as data: boxes, aisles, intersections, AGV tracks, candidate poses.

A Layout is plain geometry with no MuJoCo in it, so that planners, obstacle simulation, maps and
the MJCF builder all read the same description. ``to_json``/``from_json`` give layout.json.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from warehouse_mj.errors import UserError
from warehouse_mj.layout.grid import OccupancyGrid
from warehouse_mj.layout.params import LayoutParams

LAYOUT_FORMAT = "warehouse-mj/layout"
LAYOUT_VERSION = 1
_DECIMALS = 4  # 0.1 mm: positions are rounded so that files are stable and readable


def _round(values) -> list[float]:
    return [round(float(v), _DECIMALS) + 0.0 for v in values]


@dataclass(frozen=True)
class Box:
    """A fixed obstacle: a box standing on the floor."""

    name: str
    kind: str  # rack, wall, sorting_table, conveyor, dock
    center_m: tuple[float, float, float]
    half_size_m: tuple[float, float, float]
    yaw_rad: float = 0.0


@dataclass(frozen=True)
class Aisle:
    """A straight stretch of free floor with its centreline and width."""

    name: str
    kind: str  # aisle, cross_aisle, perimeter_aisle, main_aisle, dock_corridor
    start_m: tuple[float, float]
    end_m: tuple[float, float]
    width_m: float


@dataclass(frozen=True)
class Intersection:
    """Where two aisle centrelines cross. Blind when racks occlude at least two corners."""

    name: str
    position_m: tuple[float, float]
    aisles: tuple[str, str]
    open_arms: tuple[str, ...]  # of +x, -x, +y, -y
    blind: bool


@dataclass(frozen=True)
class Track:
    """A closed AGV loop: its corners in driving order (the last joins the first)."""

    name: str
    points_m: tuple[tuple[float, float], ...]

    def length_m(self) -> float:
        """Length of the closed loop."""
        pts = np.asarray(self.points_m)
        return float(np.sum(np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)))


@dataclass(frozen=True)
class Pose:
    """A candidate start or goal pose of the robot (yaw counter-clockwise from +x)."""

    name: str
    kind: str  # aisle, dock, sorting
    x_m: float
    y_m: float
    yaw_rad: float

    def as_array(self) -> np.ndarray:
        """[x, y, yaw]."""
        return np.array([self.x_m, self.y_m, self.yaw_rad])


@dataclass(frozen=True)
class Layout:
    """A generated warehouse. Coordinates in metres, the floor spans bounds_m = (xmin, ymin, xmax, ymax)."""

    seed: int
    preset: str | None
    params: LayoutParams
    bounds_m: tuple[float, float, float, float]
    boxes: tuple[Box, ...]
    aisles: tuple[Aisle, ...]
    intersections: tuple[Intersection, ...]
    tracks: tuple[Track, ...]
    candidates: tuple[Pose, ...]
    grid: OccupancyGrid

    @property
    def name(self) -> str:
        """A short identifier, e.g. warehouse_medium_seed7."""
        return f"warehouse_{self.preset or 'custom'}_seed{self.seed}"

    def boxes_of(self, *kinds: str) -> tuple[Box, ...]:
        """The boxes of the given kinds."""
        return tuple(b for b in self.boxes if b.kind in kinds)

    def free_floor_area_m2(self) -> float:
        """Area of floor not covered by fixed obstacles (inside the walls)."""
        return float(np.count_nonzero(~self.grid.occupied)) * self.grid.resolution_m**2

    # ----- JSON ----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The layout.json document."""
        return {
            "format": LAYOUT_FORMAT,
            "version": LAYOUT_VERSION,
            "seed": self.seed,
            "preset": self.preset,
            "params": self.params.to_dict(),
            "bounds_m": dict(zip(("xmin", "ymin", "xmax", "ymax"), _round(self.bounds_m), strict=True)),
            "free_floor_area_m2": round(self.free_floor_area_m2(), 2),
            "boxes": [
                {
                    "name": b.name,
                    "kind": b.kind,
                    "center_m": _round(b.center_m),
                    "half_size_m": _round(b.half_size_m),
                    "yaw_rad": _round([b.yaw_rad])[0],
                }
                for b in self.boxes
            ],
            "aisles": [
                {
                    "name": a.name,
                    "kind": a.kind,
                    "start_m": _round(a.start_m),
                    "end_m": _round(a.end_m),
                    "width_m": _round([a.width_m])[0],
                }
                for a in self.aisles
            ],
            "intersections": [
                {
                    "name": i.name,
                    "position_m": _round(i.position_m),
                    "aisles": list(i.aisles),
                    "open_arms": list(i.open_arms),
                    "blind": i.blind,
                }
                for i in self.intersections
            ],
            "agv_tracks": [
                {
                    "name": t.name,
                    "closed": True,
                    "points_m": [_round(p) for p in t.points_m],
                    "length_m": round(t.length_m(), 3),
                }
                for t in self.tracks
            ],
            "candidates": [
                {"name": p.name, "kind": p.kind, "pose": _round((p.x_m, p.y_m, p.yaw_rad))} for p in self.candidates
            ],
            "occupancy": self.grid.to_dict(),
        }

    def to_json(self) -> str:
        """Deterministic JSON text (sorted keys, fixed rounding)."""
        return json.dumps(self.to_dict(), indent=1, sort_keys=True) + "\n"

    @classmethod
    def from_dict(cls, doc: dict) -> Layout:
        """Rebuild a Layout from a layout.json document."""
        if doc.get("format") != LAYOUT_FORMAT or doc.get("version") != LAYOUT_VERSION:
            raise UserError(f"not a {LAYOUT_FORMAT} v{LAYOUT_VERSION} document")
        b = doc["bounds_m"]
        return cls(
            seed=int(doc["seed"]),
            preset=doc["preset"],
            params=LayoutParams(**doc["params"]),
            bounds_m=(b["xmin"], b["ymin"], b["xmax"], b["ymax"]),
            boxes=tuple(
                Box(x["name"], x["kind"], tuple(x["center_m"]), tuple(x["half_size_m"]), x["yaw_rad"])
                for x in doc["boxes"]
            ),
            aisles=tuple(
                Aisle(x["name"], x["kind"], tuple(x["start_m"]), tuple(x["end_m"]), x["width_m"]) for x in doc["aisles"]
            ),
            intersections=tuple(
                Intersection(x["name"], tuple(x["position_m"]), tuple(x["aisles"]), tuple(x["open_arms"]), x["blind"])
                for x in doc["intersections"]
            ),
            tracks=tuple(Track(x["name"], tuple(tuple(p) for p in x["points_m"])) for x in doc["agv_tracks"]),
            candidates=tuple(Pose(x["name"], x["kind"], *x["pose"]) for x in doc["candidates"]),
            grid=OccupancyGrid.from_dict(doc["occupancy"]),
        )


def load_layout(path: Path) -> Layout:
    """Read a layout.json file (or the layout.json inside a folder), with a clear error if it is bad."""
    path = Path(path)
    if path.is_dir():
        path = path / "layout.json"
    try:
        doc = json.loads(path.read_text())
        return Layout.from_dict(doc)
    except FileNotFoundError:
        raise UserError(f"no layout file at {path}") from None
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
        raise UserError(f"{path} is not a valid layout.json: {exc}") from None


def yaw_to_quat(yaw_rad: float) -> list[float]:
    """MuJoCo quaternion (w, x, y, z) of a rotation by yaw about +z."""
    return [math.cos(0.5 * yaw_rad), 0.0, 0.0, math.sin(0.5 * yaw_rad)]


__all__ = ["Aisle", "Box", "Intersection", "Layout", "Pose", "Track", "load_layout", "yaw_to_quat"]
