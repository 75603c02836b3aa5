"""Who hit whom, in full physics: scripted scenes for every contact kind, and people who see the robot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.errors import UserError

STEADY_PEOPLE = {
    "turn_noise_radps": 0.0,
    "pause_rate_per_s": 0.0,
    "speed_range_mps": (1.0, 1.0),
    "reaction_time_range_s": (0.3, 0.3),
}


def _env(people=0, agvs=0, debris=0, **changes) -> WarehouseNavBatch:
    config = EnvConfig(
        layout_preset="medium",
        layout_seeds=(0,),
        density="high",
        people=people,
        agvs=agvs,
        debris=debris,
        randomization="none",
        threads=1,
        **changes,
    )
    env = WarehouseNavBatch(config, 1, auto_reset=False)
    env.reset()
    return env


def _place_person(env: WarehouseNavBatch, xy: np.ndarray, heading_rad: float) -> None:
    people = env.worlds[0].people
    people.xy[0, 0] = xy
    people.previous_xy[0, 0] = xy
    people.heading_rad[0, 0] = heading_rad


def _run(env: WarehouseNavBatch, action, steps: int) -> dict | None:
    """Step with a constant (v, w) until the episode ends; its summary, or None if it did not end."""
    for _ in range(steps):
        *_, terminated, truncated, info = env.step(np.array([action], dtype=np.float64))
        if terminated[0] or truncated[0]:
            return info["episodes"][0]
    return None


def _heading(a: np.ndarray, b: np.ndarray) -> float:
    return math.atan2(b[1] - a[1], b[0] - a[0])


def test_a_distracted_person_walks_into_the_standing_robot_and_the_record_says_so(corridor, place_robot):
    robot_xy, person_xy = corridor
    env = _env(people=1, attentive_fraction=0.0, people_settings=STEADY_PEOPLE)
    place_robot(env, robot_xy, 0.3)
    _place_person(env, person_xy, _heading(person_xy, robot_xy))
    summary = _run(env, (0.0, 0.0), 80)
    assert summary is not None and summary["outcome"] == "collision"
    hit = summary["collision"]
    assert hit["with"] == "person"
    assert hit["robot_standing"] is True and hit["robot_speed_mps"] < 0.01
    assert hit["robot_stopped_s"] is None  # standing since the episode started: no braking to time
    assert hit["other_attentive"] is False and hit["other_noticed"] is False
    assert hit["other_speed_mps"] == pytest.approx(1.0, abs=1e-6)
    assert hit["closing_speed_mps"] == pytest.approx(1.0, abs=0.05)  # head on, along the contact normal
    assert summary["people_behaviour"] == "mixed" and summary["attentive_fraction"] == 0.0


def test_an_attentive_person_walking_at_the_standing_robot_gives_way_and_never_touches_it(corridor, place_robot):
    robot_xy, person_xy = corridor
    env = _env(people=1, attentive_fraction=1.0, people_settings=STEADY_PEOPLE)
    place_robot(env, robot_xy, 0.3)
    _place_person(env, person_xy, _heading(person_xy, robot_xy))
    gave_way = False
    for _ in range(150):
        *_, terminated, _, info = env.step(np.zeros((1, 2)))
        assert not info["collision"][0]
        assert not terminated[0]
        gave_way |= bool(env.people_awareness(0).giving_way[0])
    awareness = env.people_awareness(0)
    assert awareness.attentive[0] and gave_way
    assert env.state().min_clearance_m[0] > 0.1  # ground truth: the person kept off the chassis


def test_the_robot_driving_into_a_person_is_a_collision_with_the_robot_moving(corridor, place_robot):
    robot_xy, person_xy = corridor
    env = _env(people=1, attentive_fraction=0.0, people_settings={**STEADY_PEOPLE, "speed_range_mps": (0.05, 0.05)})
    place_robot(env, robot_xy, _heading(robot_xy, person_xy))
    _place_person(env, person_xy, _heading(robot_xy, person_xy))  # walking slowly away, ahead of the robot
    summary = _run(env, (1.0, 0.0), 100)
    hit = summary["collision"]
    assert summary["outcome"] == "collision" and hit["with"] == "person"
    assert hit["robot_standing"] is False and hit["robot_speed_mps"] > 0.8
    assert hit["closing_speed_mps"] == pytest.approx(hit["robot_speed_mps"] - 0.05, abs=0.1)


def test_driving_into_a_rack_is_a_static_collision(corridor, place_robot):
    robot_xy, _ = corridor
    env = _env()
    world = env.worlds[0]
    toward_nearest_obstacle = world.people._away_rad[world.people._cells(robot_xy)] + math.pi
    place_robot(env, robot_xy, float(toward_nearest_obstacle))
    summary = _run(env, (0.6, 0.0), 100)
    assert summary["outcome"] == "collision"
    hit = summary["collision"]
    assert hit["with"] == "static" and hit["other_speed_mps"] == 0.0 and hit["other_attentive"] is None
    assert 0.3 < hit["closing_speed_mps"] <= hit["robot_speed_mps"] + 1e-9


def test_driving_into_an_agv_is_an_agv_collision(corridor, monkeypatch, place_robot):
    robot_xy, ahead_xy = corridor
    env = _env(agvs=1)
    world = env.worlds[0]
    place_robot(env, robot_xy, _heading(robot_xy, ahead_xy))
    agvs = world.agvs
    monkeypatch.setattr(agvs, "step", lambda rng=None: None)  # parked across the corridor
    stop = robot_xy + 0.6 * (ahead_xy - robot_xy) / np.linalg.norm(ahead_xy - robot_xy) * 3.0
    agvs.xy[0, 0] = stop
    agvs.previous_xy[0, 0] = stop
    agvs.velocity_xy[0, 0] = 0.0
    summary = _run(env, (0.8, 0.0), 100)
    assert summary["outcome"] == "collision"
    assert summary["collision"]["with"] == "agv" and summary["collision"]["robot_standing"] is False


def test_driving_into_debris_is_a_debris_collision(corridor, place_robot):
    robot_xy, ahead_xy = corridor
    env = _env(debris=1)
    world = env.worlds[0]
    place_robot(env, robot_xy, _heading(robot_xy, ahead_xy))
    slot = world.index.debris_mocap[0]
    geom = world.index.debris_geoms[0]
    half = world.fields.geom_size[0, geom]
    spot = robot_xy + 1.5 * (ahead_xy - robot_xy) / np.linalg.norm(ahead_xy - robot_xy)
    world.controls.pos[0, :, slot] = [spot[0], spot[1], half[2]]
    summary = _run(env, (0.8, 0.0), 100)
    assert summary["outcome"] == "collision"
    assert summary["collision"]["with"] == "debris" and summary["collision"]["other_speed_mps"] == 0.0


def test_episodes_without_collision_carry_none(corridor):
    env = _env()
    summary = _run(env, (0.0, 0.0), 1000)
    assert summary["outcome"] == "timeout" and summary["collision"] is None


def test_same_seed_same_people_and_attributions():
    def rollout():
        config = EnvConfig(layout_preset="small", layout_seeds=(3,), density="high", seed=5, threads=1)
        env = WarehouseNavBatch(config, 3)
        env.reset()
        episodes, awareness = [], []
        for _ in range(150):
            *_, info = env.step(np.tile([0.6, 0.2], (3, 1)))
            episodes += info.get("episodes", [])
            awareness.append(np.concatenate([env.people_awareness(e).noticed for e in range(3)]))
        return episodes, np.array(awareness)

    first, second = rollout(), rollout()
    assert first[0] == second[0] and any(e["collision"] for e in first[0])
    np.testing.assert_array_equal(first[1], second[1])
    assert first[1].any()  # somebody noticed a robot


def test_an_environment_s_people_react_the_same_alone_or_in_a_batch():
    config = EnvConfig(layout_preset="small", layout_seeds=(3,), density="high", seed=5, threads=1)
    alone = WarehouseNavBatch(config, 1, auto_reset=False)
    batch = WarehouseNavBatch(config, 3, auto_reset=False)
    alone.reset_envs(np.array([0]), np.array([2]))
    batch.reset_envs(np.arange(3), np.array([0, 1, 2]))
    for _ in range(60):
        alone.step(np.array([[0.5, 0.1]]))
        batch.step(np.tile([0.5, 0.1], (3, 1)))
    np.testing.assert_array_equal(alone.worlds[0].people.xy[0], batch.worlds[0].people.xy[2])
    np.testing.assert_array_equal(alone.people_awareness(0).noticed, batch.people_awareness(2).noticed)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"attentive_fraction": 1.5}, "attentive_fraction"),
        ({"attentive_fraction": -0.1}, "attentive_fraction"),
        ({"people_behaviour": "sleepy"}, "unknown people behaviour 'sleepy'"),
        ({"people_settings": {"reaction_time_range_s": [-0.2, 0.5]}}, "reaction_time_range_s"),
        ({"people_settings": {"reaction_s": 0.5}}, "unknown people setting 'reaction_s'"),
        ({"standing_speed_mps": -1.0}, "standing_speed_mps"),
    ],
)
def test_bad_people_settings_get_a_one_line_error(change, message):
    with pytest.raises(UserError, match=message) as error:
        EnvConfig(**change).validate()
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("behaviour, fraction", [("mixed", 0.75), ("oblivious", 0.0), ("attentive", 1.0)])
def test_named_behaviours_set_the_attentive_share(behaviour, fraction):
    assert EnvConfig(people_behaviour=behaviour, density="high").people_attentive_fraction() == fraction
    assert EnvConfig(people_behaviour=behaviour, attentive_fraction=0.4).people_attentive_fraction() == 0.4


# ----- standing: a robot that has just braked, and one at speed -----------------------------------
def _ground_truth_speed(env: WarehouseNavBatch) -> float:
    """The robot's ground-truth planar speed now (its free joint's linear velocity)."""
    world = env.worlds[0]
    root = world.index.root_qvel
    return float(np.hypot(*world.qvel[0, root : root + 2]))


def _walk_into(env: WarehouseNavBatch, drive_mps: float, brake_within_m: float | None, steps: int = 120):
    """Drive at ``drive_mps`` until the person is ``brake_within_m`` away (centres), then command v = 0.

    Returns the episode summary and the robot's ground-truth speed at the start of every period.
    """
    world = env.worlds[0]
    root = world.index.root_qpos
    braking, speeds = False, []
    for _ in range(steps):
        speeds.append(_ground_truth_speed(env))
        gap = np.linalg.norm(world.people.xy[0, 0] - world.qpos[0, root : root + 2])
        braking |= brake_within_m is not None and gap < brake_within_m
        action = (0.0, 0.0) if braking else (drive_mps, 0.0)
        *_, terminated, truncated, info = env.step(np.array([action]))
        if terminated[0] or truncated[0]:
            return info["episodes"][0], np.array(speeds)
    raise AssertionError("the episode did not end")


def _stopped_periods(speeds: np.ndarray, standing_mps: float) -> int:
    """Control periods, up to and including the contact's, that started with the robot below ``standing_mps``."""
    moving = np.flatnonzero(speeds >= standing_mps)
    assert len(moving), "the robot never moved"
    return len(speeds) - 1 - int(moving[-1])


def test_a_person_walking_into_a_robot_that_just_braked_finds_it_standing(corridor, place_robot):
    robot_xy, person_xy = corridor
    env = _env(people=1, attentive_fraction=0.0, people_settings=STEADY_PEOPLE)
    place_robot(env, robot_xy, _heading(robot_xy, person_xy))
    _place_person(env, person_xy, _heading(person_xy, robot_xy))  # walking at 1 m/s at the robot
    # 1 m/s, braking with the person 1.6 m away (centres): below standing speed 0.2 s before they arrive
    summary, speeds = _walk_into(env, 1.0, 1.6)
    hit = summary["collision"]
    assert summary["outcome"] == "collision" and hit["with"] == "person" and hit["other_id"] == "person_0"
    assert speeds.max() > 0.9  # it did drive at speed first
    standing = env.config.standing_speed_mps
    periods = _stopped_periods(speeds, standing)
    assert 0 < periods * env.control_period_s < 0.5  # the premise: it had only just stopped
    assert hit["robot_speed_mps"] == pytest.approx(speeds[-1], abs=1e-9) and hit["robot_speed_mps"] < standing
    assert hit["robot_standing"] is True
    assert hit["robot_stopped_s"] == pytest.approx(periods * env.control_period_s, abs=1e-9)
    assert 0.0 < hit["robot_stopped_s"] < 0.5


def test_a_robot_at_full_speed_hitting_a_person_is_not_standing(corridor, place_robot):
    robot_xy, person_xy = corridor
    env = _env(people=1, attentive_fraction=0.0, people_settings=STEADY_PEOPLE)
    place_robot(env, robot_xy, _heading(robot_xy, person_xy))
    _place_person(env, person_xy, _heading(person_xy, robot_xy))
    top = env.robot.max_linear_speed_mps
    summary, speeds = _walk_into(env, top, None)
    hit = summary["collision"]
    assert summary["outcome"] == "collision" and hit["other_id"] == "person_0"
    assert speeds[0] < env.config.standing_speed_mps  # it started at rest, so it had stood before
    assert speeds[-1] > 0.9 * top and hit["robot_speed_mps"] == pytest.approx(speeds[-1], abs=1e-9)
    assert hit["robot_standing"] is False
    assert hit["robot_stopped_s"] == 0.0
