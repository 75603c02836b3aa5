"""The viewer's adapter, without a display: the Physics the viewer draws is the batch's simulation."""

from __future__ import annotations

import warnings

import dm_env
import mujoco
import numpy as np
import pytest

from warehouse_mj import assets
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.evaluation.runner import EvalSpec, Task, run_task
from warehouse_mj.obstacles import AGVConfig
from warehouse_mj.policies import load_policy
from warehouse_mj.render.recorder import eval_episode, eval_episode_env
from warehouse_mj.render.viewer import VIEW_ELEVATION_DEG, VIEWER_ZOOM_FACTOR, EpisodeViewerEnv

SEED, DENSITY, EPISODE = 0, "low", 0
BASE = EnvConfig(layout_preset="small", threads=1)  # small layouts build fast; the episode logic is the same


class FullSpeed:
    """Straight ahead at top speed: the episode ends within seconds."""

    name = "full_speed"

    def reset(self, done: np.ndarray) -> None:
        """Stateless."""

    def act(self, obs: dict[str, np.ndarray], state=None) -> np.ndarray:
        """Top speed, no turn."""
        return np.tile([1.5, 0.0], (obs["proprio"].shape[0], 1))


@pytest.fixture
def batch():
    env = eval_episode_env(SEED, DENSITY, EPISODE, BASE)
    yield env
    env.close()


def _viewer_env(batch, policy, **kwargs) -> EpisodeViewerEnv:
    return EpisodeViewerEnv(batch, policy, eval_episode(SEED, DENSITY, EPISODE).episode_index, **kwargs)


def _simulation_data(batch) -> mujoco.MjData:
    """The batch's physics now, decoded independently of the adapter."""
    model = batch.physics_model(0)
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, batch.physics_state(0), mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_kinematics(model, data)
    return data


def test_the_picture_is_the_simulation_step_after_step(batch):
    viewer_env = _viewer_env(batch, load_policy("dwa", 1, batch.robot, batch.control_period_s))
    time_step = viewer_env.reset()
    assert time_step.first()
    start_qpos = viewer_env.physics.data.qpos.copy()
    base_body = viewer_env.physics.model.ptr.body(assets.ROBOT_BASE_BODY).id
    for _ in range(6):
        time_step = viewer_env.step(viewer_env.act(time_step))
        assert time_step.mid()
        simulation = _simulation_data(batch)
        np.testing.assert_array_equal(viewer_env.physics.data.qpos, simulation.qpos)
        np.testing.assert_array_equal(viewer_env.physics.data.qvel, simulation.qvel)
        assert viewer_env.physics.data.time == simulation.time
        # and where the state record says the robot is
        np.testing.assert_allclose(viewer_env.physics.data.xpos[base_body, :2], batch.state().xy_m[0], atol=1e-9)
    assert not np.array_equal(viewer_env.physics.data.qpos, start_qpos)  # the robot moved
    assert set(time_step.observation) == set(viewer_env.observation_spec())
    for name, spec in viewer_env.observation_spec().items():
        spec.validate(time_step.observation[name])
    viewer_env.action_spec().validate(viewer_env.act(time_step))
    viewer_env.close()


def test_the_viewer_shows_the_people_and_agvs_where_the_simulation_has_them(batch):
    """The display copy's obstacles stand on the floor at the obstacle simulations' poses, not parked."""
    world = batch.worlds[0]  # the ground truth: the people's and AGVs' own simulations
    people, agvs = world.people.num_people, world.agvs.num_agvs
    assert people and agvs, "the episode has no people or no AGVs to check"
    person_z_m = 0.5 * batch.config.people_config().height_m
    agv_z_m = 0.5 * AGVConfig().height_m
    viewer_env = _viewer_env(batch, load_policy("dwa", 1, batch.robot, batch.control_period_s))
    time_step = viewer_env.reset()
    model, data = viewer_env.physics.model.ptr, viewer_env.physics.data.ptr
    for _ in range(4):
        time_step = viewer_env.step(viewer_env.act(time_step))
        person_xpos = np.array([data.xpos[model.body(f"person_{k}").id] for k in range(people)])
        agv_xpos = np.array([data.xpos[model.body(f"agv_{k}").id] for k in range(agvs)])
        np.testing.assert_allclose(person_xpos[:, :2], world.people.xy[0], atol=1e-6)
        np.testing.assert_allclose(person_xpos[:, 2], person_z_m, atol=1e-6)
        np.testing.assert_allclose(agv_xpos[:, :2], world.agvs.xy[0], atol=1e-6)
        np.testing.assert_allclose(agv_xpos[:, 2], agv_z_m, atol=1e-6)
    viewer_env.close()


def test_the_window_opens_above_the_robot_on_a_display_copy(batch):
    simulation_model = batch.physics_model(0)
    viewer_env = _viewer_env(batch, FullSpeed())
    shown = viewer_env.physics.model.ptr
    np.testing.assert_allclose(shown.stat.center[:2], batch.state().xy_m[0])
    assert shown.vis.global_.elevation == VIEW_ELEVATION_DEG
    assert shown.stat.extent < simulation_model.stat.extent  # closer than the whole warehouse
    after = batch.physics_model(0)  # the simulation's own model is untouched
    np.testing.assert_array_equal(after.stat.center, simulation_model.stat.center)
    np.testing.assert_array_equal(after.geom_size, simulation_model.geom_size)
    viewer_env.close()


def test_the_episode_ends_then_replays_from_its_start(batch):
    ended: list[dict] = []
    viewer_env = _viewer_env(batch, FullSpeed(), on_episode_end=ended.append)
    time_step = viewer_env.reset()
    first_qpos = viewer_env.physics.data.qpos.copy()
    steps = 0
    while not time_step.last():
        time_step = viewer_env.step(viewer_env.act(time_step))
        steps += 1
        assert steps < 2000, "the episode never ended"
    assert ended == [viewer_env.summary]
    assert ended[0]["outcome"] in ("collision", "success")
    assert time_step.discount == 0.0  # terminated, not cut by the timeout
    assert viewer_env.steps == steps
    # dm_env: a step after LAST starts over; the viewer's Backspace calls reset(): the same episode
    restarted = viewer_env.step(viewer_env.act(time_step))
    assert restarted.step_type == dm_env.StepType.FIRST
    np.testing.assert_array_equal(viewer_env.physics.data.qpos, first_qpos)
    assert viewer_env.reset().first() and viewer_env.summary is None
    np.testing.assert_array_equal(viewer_env.physics.data.qpos, first_qpos)
    viewer_env.close()


def test_the_viewer_runs_the_episode_eval_runs(batch):
    """DWA through the adapter ends as the evaluation's record of the same episode does."""
    spec = EvalSpec(
        policy="dwa",
        episodes=1,
        densities=(DENSITY,),
        randomization="nominal",
        seed=SEED,
        layout_preset="small",
        envs_per_worker=1,
    )
    (record,) = run_task(Task(spec, (eval_episode(SEED, DENSITY, EPISODE),)))
    viewer_env = _viewer_env(batch, load_policy("dwa", 1, batch.robot, batch.control_period_s))
    time_step = viewer_env.reset()
    while not time_step.last():
        time_step = viewer_env.step(viewer_env.act(time_step))
    summary = viewer_env.summary
    assert summary["outcome"] == record["outcome"]
    assert summary["time_s"] == pytest.approx(record["time_s"])
    assert summary["near_misses"] == record["near_misses"]
    np.testing.assert_allclose(batch.state().xy_m[0], record["trajectory"][-1][1:3], atol=1e-3)  # records keep mm
    viewer_env.close()


def test_the_zoom_factor_is_the_viewers():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # importing dm_control's viewer initialises GLFW, which warns without a display
        from dm_control.viewer import renderer

    assert renderer._FULL_SCENE_ZOOM_FACTOR == VIEWER_ZOOM_FACTOR


def test_one_environment_without_auto_reset_only():
    from warehouse_mj.env.batched import WarehouseNavBatch

    env = WarehouseNavBatch(BASE, 1, auto_reset=True)
    try:
        with pytest.raises(ValueError, match="without auto-reset"):
            EpisodeViewerEnv(env, FullSpeed(), 0)
    finally:
        env.close()
