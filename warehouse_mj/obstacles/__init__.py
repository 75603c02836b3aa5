"""Dynamic obstacles, simulated in numpy and vectorized over a batch of environments.

Three kinds, after the paper the project follows:

* people (``PeopleSim``): walkers on random walks through the free floor, attentive (they notice
  a robot in view and give way, ``obstacles.attention``) or distracted (the paper's
  non-cooperative humans);
* AGVs (``AGVSim``): vehicles on the layout's fixed, intersecting loops that do not yield to
  the robot but never collide among themselves (car-following and crossing reservations);
* debris (``place_debris``): small static boxes dropped in the narrow aisles at each reset.

``obstacle_counts`` turns a named density (none, low, medium, high) into counts for a layout.
Nothing here imports MuJoCo: the environment places mocap bodies where these modules say,
interpolating between ``previous_xy`` and ``xy`` over the physics substeps of a control step.
Per-episode randomness comes from one ``np.random.Generator`` per environment at reset,
per-step randomness from a ``BatchRNG``, so an environment's obstacles move the same in any batch.
"""

from __future__ import annotations

from warehouse_mj.obstacles.agvs import AGVConfig, AGVSim, CrossingZone, TrackPath, oriented_boxes_overlap
from warehouse_mj.obstacles.debris import Debris, DebrisConfig, debris_grid, place_debris
from warehouse_mj.obstacles.density import DENSITIES, Density, ObstacleCounts, obstacle_counts
from warehouse_mj.obstacles.people import PeopleConfig, PeopleSim

__all__ = [
    "DENSITIES",
    "AGVConfig",
    "AGVSim",
    "CrossingZone",
    "Debris",
    "DebrisConfig",
    "Density",
    "ObstacleCounts",
    "PeopleConfig",
    "PeopleSim",
    "TrackPath",
    "debris_grid",
    "obstacle_counts",
    "oriented_boxes_overlap",
    "place_debris",
]
