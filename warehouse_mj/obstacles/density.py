"""Obstacle densities: one table that turns a density name into obstacle counts for a layout.

Experiments vary the density systematically, so every count is derived from the layout and
this table, never typed in by hand. People and debris scale with the layout, AGVs with its
tracks. Counts per 100 m^2 of free floor (``Layout.free_floor_area_m2``):

    ========  ========================  ==========================  =========================
    density   people per 100 m^2        AGVs                        debris
    ========  ========================  ==========================  =========================
    none      0                         none                        none
    low       0.5                       1 on the first track only   in 10 % of the aisles
    medium    1.0                       1 per track                 in 20 % of the aisles
    high      2.0 (a busy shift)        1 per track, +1 on the      in 34 % of the aisles
                                        first track                 (about one in three)
    ========  ========================  ==========================  =========================

"Aisles" are the layout's narrow aisles (``Aisle.kind == "aisle"``), where debris is placed.
Every count is rounded to the nearest integer (halves up). The values are placeholders to be
calibrated against a baseline planner; keep them in this one table.

"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from warehouse_mj import validation
from warehouse_mj.errors import UserError

if TYPE_CHECKING:  # the layout package imports MuJoCo (through the robot spec); obstacles do not
    from warehouse_mj.layout.types import Layout


@dataclass(frozen=True)
class Density:
    """One row of the density table (see the module docstring)."""

    name: str
    people_per_100m2: float
    agvs_per_track: int
    extra_agvs_on_first_track: int
    debris_aisle_fraction: float


DENSITIES: dict[str, Density] = {
    "none": Density("none", 0.0, 0, 0, 0.0),
    "low": Density("low", 0.5, 0, 1, 0.10),
    "medium": Density("medium", 1.0, 1, 0, 0.20),
    "high": Density("high", 2.0, 1, 1, 0.34),
}


@dataclass(frozen=True)
class ObstacleCounts:
    """How many obstacles of each kind one episode gets."""

    people: int
    agvs_per_track: tuple[int, ...]
    debris: int

    @property
    def agvs(self) -> int:
        """Total number of AGVs over all tracks."""
        return sum(self.agvs_per_track)


def _nearest_int(value: float) -> int:
    """Round half up (Python's round() rounds halves to even, which surprises in a table)."""
    return math.floor(value + 0.5)


def _count(name: str, value: int | None) -> int | None:
    """Check an explicit count: None (use the density) or a non-negative integer."""
    return None if value is None else validation.count(value, name)


def obstacle_counts(
    layout: Layout, density: str, people: int | None = None, agvs: int | None = None, debris: int | None = None
) -> ObstacleCounts:
    """Obstacle counts for ``layout`` at a named density; explicit counts override the table.

    ``agvs`` is a total, dealt round-robin over the tracks starting with the first, so 3 AGVs on
    a 2-track layout are (2, 1).
    """
    try:
        row = DENSITIES[density]
    except (KeyError, TypeError):
        raise UserError(f"unknown obstacle density {density!r}; choose one of {', '.join(DENSITIES)}") from None
    people, agvs, debris = _count("people", people), _count("agvs", agvs), _count("debris", debris)
    num_tracks = len(layout.tracks)
    if people is None:
        people = _nearest_int(row.people_per_100m2 * layout.free_floor_area_m2() / 100.0)
    if agvs is None:
        per_track = [row.agvs_per_track] * num_tracks
        if num_tracks:
            per_track[0] += row.extra_agvs_on_first_track
    else:
        if agvs and not num_tracks:
            raise UserError(f"agvs={agvs} asked for, but layout {layout.name} has no AGV tracks")
        per_track = [agvs // num_tracks + (1 if t < agvs % num_tracks else 0) for t in range(num_tracks)]
    if debris is None:
        aisles = sum(1 for a in layout.aisles if a.kind == "aisle")
        debris = _nearest_int(row.debris_aisle_fraction * aisles)
    return ObstacleCounts(people=people, agvs_per_track=tuple(per_track), debris=debris)


__all__ = ["DENSITIES", "Density", "ObstacleCounts", "obstacle_counts"]
