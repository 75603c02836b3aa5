"""The NavBatch interface: both batches satisfy it, and rendering and evaluation need nothing else.

``ProtocolOnly`` wraps a real batch and exposes exactly the interface's members: any consumer
that reached for a batch's insides (``worlds``, ``plans``, ``stats``, ...) would fail on it with an
AttributeError. Rendering an episode and running an evaluation task through it, and getting the
same frames and records as through the real batch, proves they read the interface alone.
"""

from __future__ import annotations

import pickle

import mujoco
import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, NavBatch, NavState, ParallelNavBatch, WarehouseNavBatch
from warehouse_mj.evaluation.episode_set import episode_config, episode_set
from warehouse_mj.evaluation.runner import EvalSpec, Task, run_episodes, run_task
from warehouse_mj.planners.dwa import DWAPolicy
from warehouse_mj.render.frames import RenderSettings
from warehouse_mj.render.recorder import EpisodeRecorder, eval_episode_env

_DATA_MEMBERS = (
    "num_envs",
    "config",
    "robot",
    "near_miss_config",
    "control_period_s",
    "auto_reset",
    "observation_spec",
)
_METHODS = (
    "reset",
    "reset_envs",
    "step",
    "observation",
    "state",
    "route_m",
    "people_awareness",
    "obstacles",
    "physics_model",
    "physics_state",
    "warm_route_planners",
    "close",
)


class ProtocolOnly:
    """A stand-in with nothing but NavBatch's members, each delegated to a real batch."""

    def __init__(self, inner: NavBatch) -> None:
        self._inner = inner
        for name in _DATA_MEMBERS:
            setattr(self, name, getattr(inner, name))
        for name in _METHODS:
            setattr(self, name, getattr(inner, name))

    @property
    def action_low(self) -> np.ndarray:
        return self._inner.action_low

    @property
    def action_high(self) -> np.ndarray:
        return self._inner.action_high


def test_the_stand_in_covers_the_protocol_and_nothing_more():
    members = {n for n in vars(NavBatch) if not n.startswith("_")} | set(NavBatch.__annotations__)
    assert members == set(_DATA_MEMBERS) | set(_METHODS) | {"action_low", "action_high"}


@pytest.mark.parametrize("kind", ["single", "parallel"])
def test_both_batches_satisfy_the_interface(small_config, kind):
    env = WarehouseNavBatch(small_config, 2) if kind == "single" else ParallelNavBatch(small_config, 2, workers=2)
    try:
        assert isinstance(env, NavBatch)
        env.reset()
        state = env.state()
        assert isinstance(state, NavState)
        assert state.near_miss is None  # no step yet
        assert state.ranges_m.shape == (2, env.robot.lidar_beams)
        with pytest.raises(ValueError):
            state.xy_m[0, 0] = 1.0  # a read-only snapshot
        env.step(np.tile([0.5, 0.0], (2, 1)))
        assert env.state().near_miss.msd_m.shape == (2,)
        route = env.route_m(1)
        assert route.ndim == 2 and route.shape[1] == 2
        np.testing.assert_allclose(route[-1], env.state().goal_xy_m[1], atol=1e-9)
        model = env.physics_model(0)
        assert isinstance(model, mujoco.MjModel)
        assert len(env.physics_state(0)) == mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_INTEGRATION)
    finally:
        env.close()


def test_the_parallel_batch_reports_the_same_state_and_physics(small_config):
    single = WarehouseNavBatch(small_config, 3, auto_reset=False)
    parallel = ParallelNavBatch(small_config, 3, workers=2, auto_reset=False)
    try:
        episodes = np.array([7, 2, 11])
        single.reset_envs(np.arange(3), episodes)
        parallel.reset_envs(np.arange(3), episodes)
        for k in range(15):
            actions = np.tile([0.6, 0.3 * np.cos(0.3 * k)], (3, 1))
            obs_s = single.step(actions)[0]
            obs_p = parallel.step(actions)[0]
        np.testing.assert_array_equal(obs_s["scan"], obs_p["scan"])
        a, b = single.state(), parallel.state()
        for name, value in vars(a).items():
            if name == "near_miss":
                for key, array in vars(value).items():
                    np.testing.assert_array_equal(array, getattr(b.near_miss, key), err_msg=key)
            else:
                np.testing.assert_array_equal(value, getattr(b, name), err_msg=name)
        assert list(b.episode_index) == [7, 2, 11]
        np.testing.assert_array_equal(single.physics_state(2), parallel.physics_state(2))
        for env in range(3):  # the ground-truth obstacles, field by field
            truth_s, truth_p = single.obstacles(env), parallel.obstacles(env)
            assert truth_s.ids == truth_p.ids and truth_s.kinds == truth_p.kinds
            for name, value in vars(truth_s).items():
                np.testing.assert_array_equal(value, getattr(truth_p, name), err_msg=name)
        np.testing.assert_array_equal(single.route_m(2), parallel.route_m(2))
        # one environment restarted in the second worker only
        single.reset_envs(np.array([2]), np.array([5]))
        parallel.reset_envs(np.array([2]), np.array([5]))
        np.testing.assert_array_equal(single.state().xy_m, parallel.state().xy_m)
        model = parallel.physics_model(2)
        assert pickle.loads(pickle.dumps(model)).nbody == model.nbody
    finally:
        single.close()
        parallel.close()


def test_rendering_reads_the_interface_alone():
    env = eval_episode_env(0, "high", 1, EnvConfig(layout_preset="small", threads=1))
    twin = eval_episode_env(0, "high", 1, EnvConfig(layout_preset="small", threads=1))
    settings = RenderSettings(width=160, height=120)
    direct = EpisodeRecorder(twin, DWAPolicy(twin.robot, 1, twin.control_period_s), settings)
    through = EpisodeRecorder(ProtocolOnly(env), DWAPolicy(env.robot, 1, env.control_period_s), settings)
    try:
        for a, b in zip(direct.frames(max_frames=6), through.frames(max_frames=6), strict=True):
            np.testing.assert_array_equal(a, b)
        assert through.steps == 5
    finally:
        direct.close()
        through.close()
        env.close()
        twin.close()


def test_an_evaluation_task_reads_the_interface_alone():
    spec = EvalSpec(
        policy="dwa", episodes=3, densities=("low",), randomization="nominal", seed=2, layout_preset="small"
    )
    episodes = tuple(
        e for e in episode_set(spec.seed, "low", 30) if e.layout_seed == episode_set(2, "low", 1)[0].layout_seed
    )[:3]
    expected = run_task(Task(spec, episodes))
    base = EnvConfig(layout_preset="small", randomization="nominal", threads=1)
    env = WarehouseNavBatch(episode_config(base, episodes[0], spec.seed), num_envs=2, auto_reset=False)
    try:
        got = run_episodes(ProtocolOnly(env), DWAPolicy(env.robot, 2, env.control_period_s), spec, episodes)
    finally:
        env.close()
    key = lambda r: r["episode"]  # noqa: E731
    assert sorted(got, key=key) == sorted(expected, key=key)
    assert len(got) == 3


def test_evaluation_and_rendering_take_the_parallel_batch_too():
    spec = EvalSpec(
        policy="dwa", episodes=2, densities=("low",), randomization="nominal", seed=2, layout_preset="small"
    )
    first = episode_set(spec.seed, "low", 1)[0]
    episodes = tuple(e for e in episode_set(spec.seed, "low", 20) if e.layout_seed == first.layout_seed)
    config = episode_config(EnvConfig(layout_preset="small", threads=1), first, spec.seed)
    single = WarehouseNavBatch(config, num_envs=2, auto_reset=False)
    parallel = ParallelNavBatch(config, num_envs=2, workers=2, auto_reset=False)
    try:
        expected = run_episodes(single, DWAPolicy(single.robot, 2, single.control_period_s), spec, episodes)
        got = run_episodes(parallel, DWAPolicy(parallel.robot, 2, parallel.control_period_s), spec, episodes)
        assert got == expected and len(got) == 2
        one = ParallelNavBatch(config, num_envs=1, workers=1, auto_reset=False)
        try:
            one.reset_envs(np.array([0]), np.array([episodes[0].episode_index]))
            recorder = EpisodeRecorder(one, DWAPolicy(one.robot, 1, one.control_period_s), RenderSettings(160, 120))
            frames = list(recorder.frames(max_frames=3))
            recorder.close()
            assert len(frames) == 3 and frames[0].shape == (120, 160, 3) and frames[0].std() > 0
        finally:
            one.close()
    finally:
        single.close()
        parallel.close()
