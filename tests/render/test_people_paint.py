"""People painted by state, and the HUD's people legend and collision line (no GL needed)."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.interface import PeopleAwareness
from warehouse_mj.render.hud import HudState, collision_detail, draw_hud
from warehouse_mj.render.people import PeopleCounts, PeoplePainter
from warehouse_mj.scene import DISTRACTED_PERSON_RGBA, NOTICED_PERSON_RGBA, PERSON_RGBA


@pytest.fixture(scope="module")
def env():
    config = EnvConfig(layout_preset="small", layout_seeds=(3,), people=3, agvs=0, debris=0, threads=1)
    batch = WarehouseNavBatch(config, 1, auto_reset=False)
    batch.reset()
    yield batch
    batch.close()


def test_each_state_gets_its_colour_on_the_render_copy_only(env):
    model = env.physics_model(0)
    painter = PeoplePainter(model)
    assert len(painter.geom_ids) == 3
    counts = painter.paint(
        PeopleAwareness(
            attentive=np.array([True, True, False]),
            noticed=np.array([False, True, False]),
            giving_way=np.zeros(3, dtype=bool),
        )
    )
    assert counts == PeopleCounts(unaware=1, noticed=1, distracted=1)
    np.testing.assert_allclose(
        model.geom_rgba[painter.geom_ids], [PERSON_RGBA, NOTICED_PERSON_RGBA, DISTRACTED_PERSON_RGBA]
    )
    untouched = env.physics_model(0)
    np.testing.assert_allclose(untouched.geom_rgba[painter.geom_ids], [PERSON_RGBA] * 3)


def test_the_painter_reads_the_batch_s_awareness(env):
    painter = PeoplePainter(env.physics_model(0))
    awareness = env.people_awareness(0)
    counts = painter.paint(awareness)
    assert counts.unaware + counts.noticed + counts.distracted == 3
    assert counts.distracted == int(np.count_nonzero(~awareness.attentive))
    with pytest.raises(ValueError, match="person geoms"):
        painter.paint(PeopleAwareness(np.ones(2, bool), np.ones(2, bool), np.ones(2, bool)))


def test_the_hud_draws_the_people_legend_and_what_a_collision_hit():
    base = dict(time_s=3.0, speed_mps=0.0, yaw_rate_radps=0.0, clearance_m=0.0, msd_m=0.5, near_misses=0)
    plain = draw_hud(np.zeros((240, 320, 3), np.uint8), HudState(**base, near_miss=False, in_danger=False), "t")
    people = PeopleCounts(unaware=2, noticed=1, distracted=1)
    legend = draw_hud(
        np.zeros((240, 320, 3), np.uint8), HudState(**base, near_miss=False, in_danger=False, people=people), "t"
    )
    assert (legend != plain).any()

    def green(image):
        r, g, b = (image[..., k].astype(int) for k in range(3))
        return np.any((g > 100) & (g > 2 * r) & (g > 1.5 * b))

    assert green(legend) and not green(plain)  # the "noticed" count, in the noticed people's green
    standing = {"with": "person", "robot_standing": True, "closing_speed_mps": 1.04}
    assert collision_detail(standing) == "person hit the standing robot at 1.0 m/s"
    moving = {"with": "agv", "robot_standing": False, "closing_speed_mps": 1.6}
    assert collision_detail(moving) == "robot hit agv at 1.6 m/s closing"
    assert collision_detail(None) == ""
