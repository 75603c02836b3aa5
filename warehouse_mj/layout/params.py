"""Layout parameters, their presets, and the checks that refuse impossible warehouses.

The floor is stacked along +y, from the bottom wall up:

    bottom perimeter aisle (cross_aisle_width_m)
    storage: rack_rows rows of racks (rack_depth_m deep) with narrow aisles (aisle_width_m) between
    main aisle (main_aisle_width_m): the transit corridor, two AGV lanes
    sorting zone (sorting_zone_depth_m): sorting tables and conveyors
    dock corridor (dock_corridor_width_m): an AGV lane past the docks
    dock zone (dock_zone_depth_m): charging docks against the top wall and the apron in front

Along +x each rack row is cut into rack_segments segments by cross-aisles (cross_aisle_width_m),
with a cross-aisle at each end as well. Whatever floor is left over is spread by the seed.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from warehouse_mj import validation
from warehouse_mj.errors import UserError

if TYPE_CHECKING:  # a type only: importing the robot loads MuJoCo, which `warehouse-mj --help` must not
    from warehouse_mj.robot import RobotSpec

# Clearance on each side of the robot that an aisle must leave (the 2 x 0.2 m rule).
AISLE_SIDE_CLEARANCE_M = 0.2
# Floors beyond this make occupancy grids of tens of millions of cells: refuse them.
MAX_FLOOR_SIDE_M = 200.0
# Footprints of the fixed equipment the generator places (length along x, depth along y, height).
TABLE_SIZE_M = (1.6, 0.8, 0.9)
CONVEYOR_SIZE_M = (3.0, 0.8, 0.8)
DOCK_SIZE_M = (0.6, 0.5, 0.4)
DOCK_SPACING_M = 1.5


class LayoutError(UserError):
    """Layout parameters that describe no valid warehouse."""


def _meta(help_text: str, minimum: float | None = None, maximum: float | None = None) -> dict:
    """Field metadata: the CLI help and the bounds validate() checks (a minimum of 0.0 means > 0)."""
    return {"help": help_text, "min": minimum, "max": maximum}


def _fraction(help_text: str, maximum: float) -> dict:
    """Metadata of a fraction in [0, maximum]."""
    return {"help": help_text, "min": 0, "max": maximum}


@dataclass(frozen=True)
class LayoutParams:
    """Everything that shapes a generated warehouse. Lengths in metres; x along the rack rows."""

    floor_length_m: float = field(default=33.0, metadata=_meta("floor extent along x (rows run along x)", 0.0))
    floor_width_m: float = field(default=27.0, metadata=_meta("floor extent along y", 0.0))
    wall_thickness_m: float = field(default=0.2, metadata=_meta("outer wall thickness", 0.0))
    wall_height_m: float = field(default=2.0, metadata=_meta("outer wall height", 0.0))
    rack_rows: int = field(default=6, metadata=_meta("number of rack rows", 1, 60))
    rack_segments: int = field(default=4, metadata=_meta("segments per row, cut by cross-aisles", 1, 60))
    rack_length_m: float = field(default=5.0, metadata=_meta("nominal length of one rack segment", 0.0))
    rack_depth_m: float = field(default=1.2, metadata=_meta("depth of a rack row (back-to-back racks)", 0.0))
    rack_height_m: float = field(default=2.4, metadata=_meta("rack height", 0.0))
    aisle_width_m: float = field(default=1.4, metadata=_meta("narrow aisle between rack rows", 0.0))
    cross_aisle_width_m: float = field(default=2.2, metadata=_meta("cross-aisles and the bottom aisle", 0.0))
    main_aisle_width_m: float = field(default=3.0, metadata=_meta("transit corridor, two AGV lanes", 0.0))
    sorting_zone_depth_m: float = field(default=2.4, metadata=_meta("band holding sorting stations", 0.0))
    dock_corridor_width_m: float = field(default=2.0, metadata=_meta("corridor past the docks", 0.0))
    dock_zone_depth_m: float = field(default=1.8, metadata=_meta("docks plus the apron in front of them", 0.0))
    sorting_stations: int = field(default=4, metadata=_meta("sorting tables and conveyors", 0, 100))
    docks: int = field(default=4, metadata=_meta("charging docks on the top wall", 0, 100))
    agv_lane_width_m: float = field(default=1.0, metadata=_meta("width an AGV lane needs", 0.0))
    blocked_gap_fraction: float = field(
        default=0.15, metadata=_fraction("share of cross-aisle gaps closed by racks (T-junctions)", 0.9)
    )
    segment_jitter: float = field(default=0.15, metadata=_fraction("relative random variation of segment lengths", 0.5))

    def replace(self, **changes: float) -> LayoutParams:
        """Return a copy with some fields changed (values are not checked here: see validate)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, float | int]:
        """Plain-dict form, for layout.json."""
        return dataclasses.asdict(self)

    # ----- derived sizes -------------------------------------------------------------------
    def storage_depth_m(self) -> float:
        """Extent along y of the rack rows and the narrow aisles between them."""
        return self.rack_rows * self.rack_depth_m + (self.rack_rows - 1) * self.aisle_width_m

    def required_length_m(self) -> float:
        """Smallest floor length that holds the rack segments, every cross-aisle and the walls."""
        return (
            2 * self.wall_thickness_m
            + self.rack_segments * self.rack_length_m
            + (self.rack_segments + 1) * self.cross_aisle_width_m
        )

    def required_width_m(self) -> float:
        """Smallest floor width that holds every band of the stack (see the module docstring)."""
        return (
            2 * self.wall_thickness_m
            + self.cross_aisle_width_m
            + self.storage_depth_m()
            + self.main_aisle_width_m
            + self.sorting_zone_depth_m
            + self.dock_corridor_width_m
            + self.dock_zone_depth_m
        )

    # ----- validation ----------------------------------------------------------------------
    def validate(self, robot: RobotSpec) -> None:
        """Raise LayoutError, with a one-line reason, unless this describes a valid warehouse."""
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            low, high = f.metadata["min"], f.metadata["max"]
            strictly_positive = isinstance(low, float) and low == 0.0
            try:
                validation.bounded(value, f.name, low=low, high=high, low_open=strictly_positive)
            except UserError as exc:
                raise LayoutError(str(exc)) from None
            if f.type == "int" and value != int(value):
                raise LayoutError(f"{f.name} must be a whole number, got {value!r}")
        for name in ("floor_length_m", "floor_width_m"):
            if getattr(self, name) > MAX_FLOOR_SIDE_M:
                raise LayoutError(f"{name} must be <= {MAX_FLOOR_SIDE_M:g} m, got {getattr(self, name)!r}")

        min_aisle = robot.footprint_width_m + 2 * AISLE_SIDE_CLEARANCE_M
        for name in ("aisle_width_m", "cross_aisle_width_m", "main_aisle_width_m", "dock_corridor_width_m"):
            if getattr(self, name) < min_aisle:
                raise LayoutError(
                    f"{name}={getattr(self, name):g} m is narrower than the robot's footprint plus "
                    f"2 x {AISLE_SIDE_CLEARANCE_M:g} m ({min_aisle:.2f} m)"
                )
        if self.cross_aisle_width_m < self.agv_lane_width_m:
            raise LayoutError(
                f"cross_aisle_width_m={self.cross_aisle_width_m:g} m cannot hold an AGV lane "
                f"(agv_lane_width_m={self.agv_lane_width_m:g} m)"
            )
        if self.main_aisle_width_m < 2 * self.agv_lane_width_m:
            raise LayoutError(
                f"main_aisle_width_m={self.main_aisle_width_m:g} m cannot hold two AGV lanes "
                f"(2 x agv_lane_width_m = {2 * self.agv_lane_width_m:g} m)"
            )
        if self.dock_corridor_width_m < self.agv_lane_width_m:
            raise LayoutError(
                f"dock_corridor_width_m={self.dock_corridor_width_m:g} m cannot hold an AGV lane "
                f"(agv_lane_width_m={self.agv_lane_width_m:g} m)"
            )
        station_depth = max(TABLE_SIZE_M[1], CONVEYOR_SIZE_M[1])
        if self.sorting_stations and self.sorting_zone_depth_m < station_depth + robot.footprint_length_m:
            raise LayoutError(
                f"sorting_zone_depth_m={self.sorting_zone_depth_m:g} m leaves no room for a station "
                f"({station_depth:g} m) and a robot in front of it ({robot.footprint_length_m:g} m)"
            )
        apron = DOCK_SIZE_M[1] + robot.footprint_length_m + 2 * AISLE_SIDE_CLEARANCE_M
        if self.dock_zone_depth_m < apron:
            raise LayoutError(
                f"dock_zone_depth_m={self.dock_zone_depth_m:g} m leaves no apron for a docking robot "
                f"(needs {apron:.2f} m)"
            )
        if self.rack_height_m <= robot.lidar_height_m:
            raise LayoutError(
                f"rack_height_m={self.rack_height_m:g} m is below the lidar plane "
                f"({robot.lidar_height_m:g} m): racks would be invisible to the robot"
            )
        if self.required_length_m() > self.floor_length_m + 1e-9:
            raise LayoutError(
                f"racks do not fit the floor: {self.rack_segments} segments of {self.rack_length_m:g} m with "
                f"{self.rack_segments + 1} cross-aisles need floor_length_m >= {self.required_length_m():.2f} m, "
                f"got {self.floor_length_m:g}"
            )
        if self.required_width_m() > self.floor_width_m + 1e-9:
            raise LayoutError(
                f"racks do not fit the floor: {self.rack_rows} rows and the aisles and zones need "
                f"floor_width_m >= {self.required_width_m():.2f} m, got {self.floor_width_m:g}"
            )
        station_span = self.rack_segments * self.rack_length_m + (self.rack_segments - 1) * self.cross_aisle_width_m
        tables = self.sorting_stations * TABLE_SIZE_M[0] + max(self.sorting_stations - 1, 0) * self.aisle_width_m
        if tables > station_span + 1e-9:
            raise LayoutError(
                f"sorting_stations={self.sorting_stations} need {tables:.2f} m along x with aisles between them, "
                f"the sorting zone has {station_span:.2f} m"
            )
        inner_length = self.floor_length_m - 2 * self.wall_thickness_m
        needed_docks = self.docks * DOCK_SPACING_M
        if needed_docks > inner_length:
            raise LayoutError(
                f"docks={self.docks} need {needed_docks:g} m of wall ({DOCK_SPACING_M:g} m each), "
                f"the floor has {inner_length:.2f} m"
            )


PRESETS: dict[str, LayoutParams] = {
    "small": LayoutParams(
        floor_length_m=22.0,
        floor_width_m=21.5,
        rack_rows=4,
        rack_segments=3,
        rack_length_m=4.0,
        sorting_stations=2,
        docks=3,
    ),
    "medium": LayoutParams(),
    "large": LayoutParams(
        floor_length_m=53.0,
        floor_width_m=37.5,
        rack_rows=10,
        rack_segments=6,
        rack_length_m=6.0,
        sorting_stations=6,
        docks=6,
    ),
}
DEFAULT_PRESET = "medium"


def preset(name: str) -> LayoutParams:
    """Return a named preset, or raise LayoutError naming the ones that exist."""
    try:
        return PRESETS[name]
    except KeyError:
        raise LayoutError(f"unknown layout preset {name!r}; choose one of {', '.join(PRESETS)}") from None
