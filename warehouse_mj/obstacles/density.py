"""Obstacle counts for a layout at a named density.

The density table itself is ``warehouse_mj.densities`` (a module that imports nothing, for the
command line); this module turns a row of it into counts for a layout, with explicit counts
overriding the table. Every count is rounded to the nearest integer (halves up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from warehouse_mj import validation
from warehouse_mj.densities import DENSITIES, Density
from warehouse_mj.errors import UserError

if TYPE_CHECKING:  # the layout package imports MuJoCo (through the robot spec); obstacles do not
    from warehouse_mj.layout.types import Layout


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
