"""The obstacle densities and people's behaviours: the tables experiments vary, in report order.

Experiments vary the density systematically, so every count is derived from the layout and
this table, never typed in by hand (``warehouse_mj.obstacles.density.obstacle_counts`` does the
arithmetic). People and debris scale with the layout, AGVs with its tracks. Counts per 100 m^2
of free floor (``Layout.free_floor_area_m2``):

    ========  ========================  ==========================  =========================
    density   people per 100 m^2        AGVs                        debris
    ========  ========================  ==========================  =========================
    none      0                         none                        none
    low       0.5                       1 on the first track only   in 10 % of the aisles
    medium    1.0                       1 per track                 in 20 % of the aisles
    high      2.0 (a busy shift)        1 per track, +1 on the      in 34 % of the aisles
                                        first track                 (about one in three)
    ========  ========================  ==========================  =========================

Each row also sets the share of people who are attentive under the default ``mixed`` behaviour
(they notice a robot in view and give way; the others are distracted): three in four at every
density, an assumption for a trained workforce in which some people are always busy carrying,
picking or scanning. ``people_attentive_fraction`` turns a behaviour name into the share:

    ==========  =====================================================
    behaviour   attentive share
    ==========  =====================================================
    mixed       the density's (0.75), the default
    oblivious   0: nobody reacts (the paper's worst case, the old behaviour)
    attentive   1: everybody reacts
    ==========  =====================================================

"Aisles" are the layout's narrow aisles (``Aisle.kind == "aisle"``), where debris is placed.
Every count is rounded to the nearest integer (halves up). The values are placeholders to be
calibrated against a baseline planner; keep them in this one table.

The table lives in a module of its own, which imports nothing, because the command line's
``--density`` choices come from it while ``warehouse-mj --help`` is built: importing the
obstacles package would load numba.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Density:
    """One row of the density table (see the module docstring)."""

    name: str
    people_per_100m2: float
    agvs_per_track: int
    extra_agvs_on_first_track: int
    debris_aisle_fraction: float
    mixed_attentive_fraction: float = 0.75  # share of attentive people under the "mixed" behaviour


DENSITIES: dict[str, Density] = {
    row.name: row
    for row in (
        Density("none", 0.0, 0, 0, 0.0),
        Density("low", 0.5, 0, 1, 0.10),
        Density("medium", 1.0, 1, 0, 0.20),
        Density("high", 2.0, 1, 1, 0.34),
    )
}

# The names, sparsest first: command-line choices, the evaluation's density check, report order.
DENSITY_NAMES: tuple[str, ...] = tuple(DENSITIES)

# People's behaviours, the default first: command-line choices and report order.
PEOPLE_BEHAVIOURS: tuple[str, ...] = ("mixed", "oblivious", "attentive")
DEFAULT_PEOPLE_BEHAVIOUR = PEOPLE_BEHAVIOURS[0]


def people_attentive_fraction(behaviour: str, density: str) -> float:
    """The share of attentive people of a behaviour at a density (see the module docstring).

    Raises KeyError on an unknown name; callers turn it into their one-line error.
    """
    if behaviour not in PEOPLE_BEHAVIOURS:
        raise KeyError(behaviour)
    if behaviour == "oblivious":
        return 0.0
    if behaviour == "attentive":
        return 1.0
    return DENSITIES[density].mixed_attentive_fraction


__all__ = [
    "DEFAULT_PEOPLE_BEHAVIOUR",
    "DENSITIES",
    "DENSITY_NAMES",
    "PEOPLE_BEHAVIOURS",
    "Density",
    "people_attentive_fraction",
]
