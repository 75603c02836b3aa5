"""People painted by what they know of the robot, so that a video shows who reacts and who cannot.

A person's capsule is hi-vis yellow while attentive but unaware of the robot, green once they have
noticed it (``NavBatch.people_awareness``), and purple when distracted (they never react). The
colours are the scene's (``warehouse_mj.scene``); this module only repaints a render copy of the
model, so the simulation's model is never touched.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from warehouse_mj.interface import PeopleAwareness
from warehouse_mj.scene import DISTRACTED_PERSON_RGBA, NOTICED_PERSON_RGBA, PERSON_RGBA


@dataclass(frozen=True)
class PeopleCounts:
    """How many people are in each state, for the HUD's legend."""

    unaware: int  # attentive, has not noticed the robot
    noticed: int
    distracted: int


class PeoplePainter:
    """Repaints the person geoms (``person_0``, ``person_1``, ...) of a render copy of the scene model."""

    def __init__(self, model: mujoco.MjModel) -> None:
        ids = []
        while (geom := mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"person_{len(ids)}")) >= 0:
            ids.append(geom)
        self.model = model
        self.geom_ids = np.array(ids, dtype=np.intp)

    def paint(self, awareness: PeopleAwareness) -> PeopleCounts:
        """Colour every person by state; returns the counts."""
        attentive = np.asarray(awareness.attentive, dtype=bool)
        noticed = np.asarray(awareness.noticed, dtype=bool) & attentive
        if len(attentive) != len(self.geom_ids):
            raise ValueError(f"{len(attentive)} people's states for {len(self.geom_ids)} person geoms")
        rgba = np.where(attentive[:, None], np.array(PERSON_RGBA), np.array(DISTRACTED_PERSON_RGBA))
        rgba[noticed] = NOTICED_PERSON_RGBA
        self.model.geom_rgba[self.geom_ids] = rgba
        return PeopleCounts(
            unaware=int(np.count_nonzero(attentive & ~noticed)),
            noticed=int(np.count_nonzero(noticed)),
            distracted=int(np.count_nonzero(~attentive)),
        )
