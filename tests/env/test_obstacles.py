"""``NavBatch.obstacles``: the ground truth of one environment's people, AGVs and debris.

Every expectation comes from somewhere else than ``PhysicsWorld.obstacles``: ids and order from
the compiled model's body names, positions from the people's and AGVs' own simulations and from
the physics state restored into an ``MjData`` (the bodies' ``xpos``), velocities from the
displacement between two control steps, awareness from ``people_awareness``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, ParallelNavBatch, WarehouseNavBatch
from warehouse_mj.policies import load_policy

_PREFIXES = {"person": "person_", "agv": "agv_", "debris": "debris_"}
_ARRAYS = ("xy_m", "yaw_rad", "velocity_mps", "attentive", "noticed")


def _config(**changes) -> EnvConfig:
    values = {
        "layout_preset": "small",
        "layout_seeds": (3,),
        "density": "high",
        "seed": 11,
        "randomization": "none",
        "threads": 1,
    }
    return EnvConfig(**{**values, **changes})


def _restored(env, slot: int) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The environment's model and its physics state restored into a fresh MjData, kinematics done."""
    model = env.physics_model(slot)
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, env.physics_state(slot), mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_kinematics(model, data)
    return model, data


def _body_yaw(data: mujoco.MjData, body: int) -> float:
    w, _, _, z = data.xquat[body]
    return 2.0 * math.atan2(z, w)


def _wrapped(angle: np.ndarray) -> np.ndarray:
    return (np.asarray(angle) + math.pi) % (2.0 * math.pi) - math.pi


def _expected_ids(model: mujoco.MjModel, data: mujoco.MjData) -> list[str]:
    """The model's obstacle bodies in body order, people, AGVs, debris; parked debris (under the floor) left out."""
    names = [model.body(b).name for b in range(model.nbody)]
    people = [n for n in names if n.startswith("person_")]
    agvs = [n for n in names if n.startswith("agv_")]
    debris = [n for n in names if n.startswith("debris_") and data.xpos[model.body(n).id, 2] > -1.0]
    return people + agvs + debris


def test_ids_kinds_poses_velocities_and_awareness_match_the_scene_and_the_simulations():
    # debris=10: more slots than the small layout's free floor takes, so some stay parked
    env = WarehouseNavBatch(_config(debris=10), 2, auto_reset=False)
    try:
        env.reset_envs(np.arange(2), np.array([4, 9]))
        world = env.worlds[0]
        dt = env.control_period_s
        for _ in range(5):
            env.step(np.tile([0.6, 0.2], (2, 1)))
        people_before = world.people.xy.copy()
        agvs_before = world.agvs.xy.copy()
        yaw_before = world.agvs.yaw_rad.copy()
        accel_mps2 = max(world.agv_cfg.accel_mps2, world.agv_cfg.decel_mps2)
        env.step(np.tile([0.6, 0.2], (2, 1)))
        for slot in range(2):
            truth = env.obstacles(slot)
            model, data = _restored(env, slot)
            ids = _expected_ids(model, data)
            people = sum(n.startswith("person_") for n in ids)
            agvs = sum(n.startswith("agv_") for n in ids)
            debris = len(ids) - people - agvs
            assert people > 0 and agvs > 0 and 0 < debris < 10  # a scene with every kind, some debris parked
            assert truth.ids == tuple(ids)
            assert truth.kinds == ("person",) * people + ("agv",) * agvs + ("debris",) * debris
            for name in _ARRAYS:
                assert len(getattr(truth, name)) == len(ids), name
            # every id names the body that stands where the truth says
            for k, body_name in enumerate(ids):
                np.testing.assert_allclose(truth.xy_m[k], data.xpos[model.body(body_name).id, :2], atol=1e-9)
            # positions and headings are the obstacle simulations'
            np.testing.assert_array_equal(truth.xy_m[:people], world.people.xy[slot])
            np.testing.assert_array_equal(truth.xy_m[people : people + agvs], world.agvs.xy[slot])
            np.testing.assert_array_equal(truth.yaw_rad[:people], world.people.heading_rad[slot])
            np.testing.assert_array_equal(truth.yaw_rad[people : people + agvs], world.agvs.yaw_rad[slot])
            for k in range(people, len(ids)):  # AGVs and boxes: the body's own heading
                body_yaw = _body_yaw(data, model.body(ids[k]).id)
                assert _wrapped(truth.yaw_rad[k] - body_yaw) == pytest.approx(0.0, abs=1e-9), ids[k]
            # velocity: the displacement over the last control period; debris never moves
            np.testing.assert_allclose(
                truth.velocity_mps[:people], (world.people.xy[slot] - people_before[slot]) / dt, atol=1e-9
            )
            # AGVs: along their displacement when they drove straight (a turning AGV: see the xfail below)
            displacement = world.agvs.xy[slot] - agvs_before[slot]
            straight = world.agvs.yaw_rad[slot] == yaw_before[slot]
            assert straight.any()
            velocity = truth.velocity_mps[people : people + agvs]
            cross = velocity[:, 0] * displacement[:, 1] - velocity[:, 1] * displacement[:, 0]
            np.testing.assert_allclose(cross[straight], 0.0, atol=1e-9)
            np.testing.assert_allclose(velocity[straight], displacement[straight] / dt, atol=accel_mps2 * dt)
            np.testing.assert_array_equal(truth.velocity_mps[people + agvs :], 0.0)
            assert np.abs(truth.velocity_mps[:people]).max() > 0.1  # somebody walked during that step
            awareness = env.people_awareness(slot)
            np.testing.assert_array_equal(truth.attentive[:people], awareness.attentive)
            np.testing.assert_array_equal(truth.noticed[:people], awareness.noticed)
            assert not truth.attentive[people:].any() and not truth.noticed[people:].any()
    finally:
        env.close()


def test_an_agv_s_velocity_is_its_speed_along_its_heading_at_the_period_s_end():
    """What ObstacleTruth documents for AGVs: the speed they drive at now, not last period's mean (a curve)."""
    env = WarehouseNavBatch(_config(debris=10), 1, auto_reset=False)
    try:
        env.reset_envs(np.array([0]), np.array([9]))  # at step 8 an AGV of episode 9 is on a curve
        world = env.worlds[0]
        for _ in range(8):
            env.step(np.array([[0.6, 0.2]]))
        truth = env.obstacles(0)
        agvs = np.array([kind == "agv" for kind in truth.kinds])
        speed, yaw = world.agvs.speed_mps[0], world.agvs.yaw_rad[0]
        expected = np.column_stack([speed * np.cos(yaw), speed * np.sin(yaw)])
        np.testing.assert_allclose(truth.velocity_mps[agvs], expected, atol=1e-12)
        assert speed.max() > 0.1
    finally:
        env.close()


def test_placed_debris_lies_where_the_model_s_debris_bodies_are():
    env = WarehouseNavBatch(_config(people=0, agvs=0, debris=4), 1, auto_reset=False)
    try:
        env.reset_envs(np.array([0]), np.array([3]))
        env.step(np.zeros((1, 2)))
        truth = env.obstacles(0)
        model, data = _restored(env, 0)
        assert truth.ids == tuple(f"debris_{k}" for k in range(4)) and truth.kinds == ("debris",) * 4
        for k, name in enumerate(truth.ids):
            body = model.body(name).id
            geom = model.geom(name)
            np.testing.assert_allclose(truth.xy_m[k], data.xpos[body, :2], atol=1e-9)
            # standing on the floor, inside the warehouse, the box's own size and heading
            assert data.xpos[body, 2] == pytest.approx(geom.size[2], abs=1e-9)
            xmin, ymin, xmax, ymax = env.layouts[0].bounds_m
            assert xmin < truth.xy_m[k, 0] < xmax and ymin < truth.xy_m[k, 1] < ymax
            assert _wrapped(truth.yaw_rad[k] - _body_yaw(data, body)) == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_array_equal(truth.velocity_mps, 0.0)
    finally:
        env.close()


def test_obstacle_arrays_are_read_only_snapshots():
    env = WarehouseNavBatch(_config(debris=2), 1, auto_reset=False)
    try:
        env.reset()
        truth = env.obstacles(0)
        kept = truth.xy_m.copy()
        for name in _ARRAYS:
            with pytest.raises(ValueError):
                getattr(truth, name)[0] = 1
        for _ in range(3):
            env.step(np.array([[0.5, 0.0]]))
        np.testing.assert_array_equal(truth.xy_m, kept)  # a copy: the batch stepping on leaves it be
        assert not np.array_equal(env.obstacles(0).xy_m, kept)
    finally:
        env.close()


def test_the_parallel_batch_s_obstacle_arrays_are_read_only(small_config):
    parallel = ParallelNavBatch(small_config, 1, workers=1, auto_reset=False)
    try:
        parallel.reset()
        truth = parallel.obstacles(0)
        for name in _ARRAYS:
            assert not getattr(truth, name).flags.writeable, name
    finally:
        parallel.close()


# ----- a spawn pose in the near-miss zone ---------------------------------------------------------
# Small layout 3, seed 11, medium density: episode 0 starts at dock_1, 0.2 m from the dock's
# structure (below the 0.3 m event threshold); DWA drives it out and reaches the goal in ~9 s with
# two near-misses of its own on the way (found by scanning episodes 0-40 of that config).
_SPAWN_EPISODE = 0


def _count_events(clearance: np.ndarray, collided: np.ndarray, threshold: float, hysteresis: float) -> int:
    """Near-miss events of one episode from its per-step clearance (index 0: the spawn pose).

    A visit starts below ``threshold`` and ends above ``threshold + hysteresis``; it is an event if it
    ends (or the episode ends during it) without a collision, unless it was already on at the spawn.
    """
    events = 0
    in_zone = spawn = clearance[0] < threshold
    hit = False
    for c, collision in zip(clearance[1:], collided[1:], strict=True):
        if not in_zone and c < threshold:
            in_zone, hit = True, False
        hit |= in_zone and collision
        if in_zone and c > threshold + hysteresis:
            events += not spawn and not hit
            in_zone = spawn = False
    if in_zone:
        events += not spawn and not hit
    return events


def test_a_spawn_pose_in_the_event_zone_is_a_spawn_visit_not_a_near_miss():
    env = WarehouseNavBatch(_config(density="medium"), 1, auto_reset=False)
    try:
        cfg = env.near_miss_config
        obs = env.reset(np.array([_SPAWN_EPISODE]))
        state = env.state()
        assert state.clearance_m[0] < cfg.event_clearance_m  # the premise: it starts in the zone
        assert state.in_near_miss_zone[0] and state.near_misses[0] == 0
        policy = load_policy("dwa", 1, env.robot, env.control_period_s)
        policy.reset(np.array([True]))
        clearance, collided = [state.clearance_m[0]], [False]
        summary = None
        for _ in range(600):
            obs, _, terminated, truncated, info = env.step(policy.act(obs, state))
            state = env.state()
            clearance.append(state.clearance_m[0])
            collided.append(bool(info["collision"][0]))
            if terminated[0] or truncated[0]:
                summary = info["episodes"][0]
                break
        assert summary is not None
        clearance = np.array(clearance)
        left = np.flatnonzero(clearance > cfg.event_clearance_m + cfg.event_hysteresis_m)
        assert len(left) and left[0] > 0  # the robot did leave the spawn visit
        expected = _count_events(clearance, np.array(collided), cfg.event_clearance_m, cfg.event_hysteresis_m)
        assert summary["spawn_visits"] == 1
        assert summary["near_misses"] == expected
        assert expected >= 1  # events of its own, so a spawn visit counted as one would show
        assert sum(summary["near_misses_by_kind"].values()) == summary["near_misses"]
    finally:
        env.close()
