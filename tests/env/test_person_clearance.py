"""Clearance to people: the episode's least ground-truth distance from the chassis to a person.

Scripted scenes as in test_collision_attribution: a standing robot and a person held still at a
known distance, so the expected clearance follows from the chassis box and the person's capsule.
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.env.parallel import ParallelNavBatch
from warehouse_mj.scene import SceneOptions

CUTOFF_M = next(f.default for f in fields(SceneOptions) if f.name == "clearance_cutoff_m")


def _env(people: int, **changes) -> WarehouseNavBatch:
    """One environment whose episode times out after 1 s (the route term of the timeout vanishes)."""
    config = EnvConfig(
        layout_preset="medium",
        layout_seeds=(0,),
        density="high",
        people=people,
        agvs=0,
        debris=0,
        randomization="none",
        timeout_base_s=1.0,
        timeout_speed_fraction=1e9,
        threads=1,
        **changes,
    )
    env = WarehouseNavBatch(config, 1, auto_reset=False)
    env.reset()
    return env


def _hold_people(env: WarehouseNavBatch, monkeypatch, xy: np.ndarray) -> None:
    """Put the people at ``xy`` (P, 2) and keep them there: their simulation no longer steps."""
    people = env.worlds[0].people
    people.xy[0] = xy
    people.previous_xy[0] = xy
    people.velocity_xy[0] = 0.0
    monkeypatch.setattr(people, "step", lambda *args, **kwargs: None)


def _summary(env: WarehouseNavBatch) -> dict:
    for _ in range(100):
        *_, terminated, truncated, info = env.step(np.zeros((1, 2)))
        if terminated[0] or truncated[0]:
            return info["episodes"][0]
    raise AssertionError("the episode did not end")


def test_a_person_standing_ahead_gives_the_distance_from_the_chassis_to_their_surface(
    corridor, robot, monkeypatch, place_robot
):
    start, end = corridor
    ahead = (end - start) / np.linalg.norm(end - start)
    env = _env(people=2)
    place_robot(env, start, math.atan2(ahead[1], ahead[0]))
    # the near person 2 m ahead on the robot's axis, the other farther behind
    _hold_people(env, monkeypatch, np.array([start + 2.0 * ahead, start - 3.0 * ahead]))
    radius_m = env.worlds[0].people_cfg.radius_m
    expected_m = 2.0 - 0.5 * robot.footprint_length_m - radius_m  # box face to capsule surface
    summary = _summary(env)
    assert summary["outcome"] == "timeout"
    assert summary["min_person_clearance_m"] == pytest.approx(expected_m, abs=2e-3)
    assert summary["min_clearance_m"] <= summary["min_person_clearance_m"]  # to anything: the racks count too
    assert env.state().min_person_clearance_m[0] == pytest.approx(expected_m, abs=2e-3)
    assert env.person_clearance_m[0] == pytest.approx(expected_m, abs=2e-3)


def test_a_person_beyond_the_cutoff_reads_the_cutoff_meaning_at_least_that(corridor, monkeypatch, place_robot):
    start, end = corridor
    ahead = (end - start) / np.linalg.norm(end - start)
    env = _env(people=1)
    place_robot(env, start, 0.0)
    _hold_people(env, monkeypatch, (start + (CUTOFF_M + 3.0) * ahead)[None])
    summary = _summary(env)
    assert summary["min_person_clearance_m"] == CUTOFF_M
    assert env.worlds[0].clearance_cutoff_m == CUTOFF_M


def test_an_episode_without_people_says_none_and_its_state_inf():
    env = _env(people=0)
    summary = _summary(env)
    assert summary["min_person_clearance_m"] is None
    assert math.isfinite(summary["min_clearance_m"])
    assert np.isinf(env.state().min_person_clearance_m[0])
    assert len(env.worlds[0].index.people_clearance_adr) == 0


def test_the_density_without_people_says_none():
    config = EnvConfig(layout_preset="small", layout_seeds=(3,), density="none", threads=1)
    env = WarehouseNavBatch(config, 2, auto_reset=False)
    env.reset()
    episodes = []
    for _ in range(2000):
        *_, info = env.step(np.tile([1.0, 0.0], (2, 1)))
        episodes += info.get("episodes", [])
        if len(episodes) == 2:
            break
    assert [e["min_person_clearance_m"] for e in episodes] == [None, None]


def test_the_people_columns_are_the_person_sensors_after_the_structure():
    env = _env(people=3)
    index = env.worlds[0].index
    model = env.worlds[0].model
    np.testing.assert_array_equal(index.people_clearance_adr, index.clearance_adr[1:4])
    names = [model.sensor(int(np.flatnonzero(model.sensor_adr == adr)[0])).name for adr in index.people_clearance_adr]
    assert names == ["clearance_person_0", "clearance_person_1", "clearance_person_2"]


def test_the_parallel_batch_passes_the_clearance_to_people_through(small_config):
    config = small_config.replace(density="high", timeout_base_s=1.0, timeout_speed_fraction=1e9)
    single = WarehouseNavBatch(config, num_envs=4, auto_reset=False)
    parallel = ParallelNavBatch(config, num_envs=4, workers=2, auto_reset=False)
    try:
        single.reset()
        parallel.reset()
        for _ in range(12):  # standing, every episode times out together after 1 s
            actions = np.zeros((4, 2))
            *_, info_s = single.step(actions)
            *_, info_p = parallel.step(actions)
            if "episodes" in info_s:
                break
            np.testing.assert_array_equal(
                single.state().min_person_clearance_m, parallel.state().min_person_clearance_m
            )
        clearances = [e["min_person_clearance_m"] for e in info_s["episodes"]]
        assert len(clearances) == 4 and [e["min_person_clearance_m"] for e in info_p["episodes"]] == clearances
        assert all(0.0 < c <= CUTOFF_M for c in clearances)
    finally:
        parallel.close()
