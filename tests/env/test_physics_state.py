"""The state rendering and the viewer restore (``NavBatch.physics_state``) poses the moving obstacles.

People, AGVs and debris are mocap bodies: a state that leaves their poses out shows them at
their parked places, 20 m under the floor, and a state copied from the batch's rows shows them
one physics substep behind the robot (the rollout's last substep poses). The expected poses
come from the obstacle simulations (``people.xy``, ``agvs.xy``, ``agvs.yaw_rad``) and the
configured body heights, not from the code that builds the state.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from warehouse_mj import assets
from warehouse_mj.env import EnvConfig
from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.obstacles import AGVConfig
from warehouse_mj.scene import PARK_Z_M

CONFIG = EnvConfig(layout_preset="small", layout_seeds=(3,), people=4, agvs=2, debris=3, seed=11, threads=1)
ENVS = 2
STEPS_AT = (3, 9)  # the control steps after which the state is checked: the obstacles moved between them
TOLERANCE_M = 1e-6


@pytest.fixture(scope="module")
def batch():
    env = WarehouseNavBatch(CONFIG, ENVS, auto_reset=False)
    env.reset_envs(np.arange(ENVS), np.array([0, 1]))
    yield env
    env.close()


def _restored(env: WarehouseNavBatch, row: int) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Environment ``row``'s state set into a fresh MjData of its model, forwarded."""
    model = env.physics_model(row)
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, env.physics_state(row), mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_forward(model, data)
    return model, data


def _body_xpos(model: mujoco.MjModel, data: mujoco.MjData, prefix: str, count: int) -> np.ndarray:
    return np.array([data.xpos[model.body(f"{prefix}_{k}").id] for k in range(count)])


def _agv_yaw_rad(model: mujoco.MjModel, data: mujoco.MjData, count: int) -> np.ndarray:
    """Each AGV body's heading from its world rotation matrix (its x axis in the floor plane)."""
    mats = np.array([data.xmat[model.body(f"agv_{k}").id].reshape(3, 3) for k in range(count)])
    return np.arctan2(mats[:, 1, 0], mats[:, 0, 0])


def test_the_state_has_the_integration_size(batch):
    model = batch.physics_model(0)
    assert len(batch.physics_state(0)) == mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_INTEGRATION)


def test_people_and_agvs_stand_where_their_simulations_have_them_step_after_step(batch):
    world = batch.worlds[0]
    people, agvs = CONFIG.people, CONFIG.agvs
    person_z_m = 0.5 * CONFIG.people_config().height_m
    agv_z_m = 0.5 * AGVConfig().height_m
    seen: list[np.ndarray] = []
    steps = 0
    for stop in STEPS_AT:
        while steps < stop:
            batch.step(np.tile([0.4, 0.2], (ENVS, 1)))
            steps += 1
        for row in range(ENVS):
            model, data = _restored(batch, row)
            person_xpos = _body_xpos(model, data, "person", people)
            agv_xpos = _body_xpos(model, data, "agv", agvs)
            np.testing.assert_allclose(person_xpos[:, :2], world.people.xy[row], atol=TOLERANCE_M)
            np.testing.assert_allclose(person_xpos[:, 2], person_z_m, atol=TOLERANCE_M)
            np.testing.assert_allclose(agv_xpos[:, :2], world.agvs.xy[row], atol=TOLERANCE_M)
            np.testing.assert_allclose(agv_xpos[:, 2], agv_z_m, atol=TOLERANCE_M)
            turn = np.angle(np.exp(1j * (_agv_yaw_rad(model, data, agvs) - world.agvs.yaw_rad[row])))
            np.testing.assert_allclose(turn, 0.0, atol=TOLERANCE_M)
            # the robot is the batch's: the obstacles' fix does not move it
            robot_xy = data.xpos[model.body(assets.ROBOT_BASE_BODY).id, :2]
            np.testing.assert_allclose(robot_xy, batch.state().xy_m[row], atol=1e-9)
            seen.append(np.concatenate([person_xpos[:, :2], agv_xpos[:, :2]]))
    assert np.abs(seen[0] - seen[ENVS]).max() > 0.05, "the obstacles did not move between the checked steps"


def test_debris_is_where_the_simulation_has_it(batch):
    """Debris never moves: its bodies restored from the state are the batch's debris mocap rows."""
    world = batch.worlds[0]
    for row in range(ENVS):
        model, data = _restored(batch, row)
        debris_xpos = _body_xpos(model, data, "debris", CONFIG.debris)
        np.testing.assert_allclose(debris_xpos, world.mocap_pos[row, world.index.debris_mocap], atol=TOLERANCE_M)


def test_placed_debris_lies_on_the_floor(batch):
    """A placed piece (its episode's half height, not the 5 cm of an unused slot) rests on the floor.

    Regression: the debris poses were written before ``Batch.reset`` to the keyframe, which
    parked every piece again, so no episode had debris on the floor.
    """
    model, data = _restored(batch, 0)
    placed = 0
    for k in range(CONFIG.debris):
        body = model.body(f"debris_{k}").id
        half_height_m = model.geom_size[model.body_geomadr[body], 2]
        if half_height_m > 0.05 + 1e-9:
            assert data.xpos[body, 2] == pytest.approx(half_height_m, abs=TOLERANCE_M)
            placed += 1
        else:
            assert data.xpos[body, 2] < PARK_Z_M + 1.0
    assert placed > 0, "no debris placed"


def test_the_state_is_refused_before_the_first_reset():
    env = WarehouseNavBatch(CONFIG, 1, auto_reset=False)
    try:
        with pytest.raises(RuntimeError, match="reset it first"):
            env.physics_state(0)
    finally:
        env.close()
