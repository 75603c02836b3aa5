"""Attentive and distracted people on scripted scenes: field of view, line of sight, reaction time, giving way."""

from __future__ import annotations

import math

import numpy as np
import pytest

from warehouse_mj.errors import UserError
from warehouse_mj.layout import PRESETS, generate_layout
from warehouse_mj.obstacles.attention import line_of_sight
from warehouse_mj.obstacles.people import PeopleConfig, PeopleSim
from warehouse_mj.rng import BatchRNG

DT_S = 0.1
# Straight, steady walkers: no heading noise, no pauses, one pace, one reaction time.
STEADY = {
    "turn_noise_radps": 0.0,
    "pause_rate_per_s": 0.0,
    "speed_range_mps": (1.0, 1.0),
    "reaction_time_range_s": (0.5, 0.5),
}


@pytest.fixture(scope="module")
def layout(robot):
    return generate_layout(PRESETS["medium"], 0, robot, preset="medium")


def _sim(layout, robot, attentive_fraction: float, **changes) -> PeopleSim:
    cfg = PeopleConfig.from_dict({**STEADY, **changes})
    sim = PeopleSim(
        layout, 1, 1, cfg, DT_S, attentive_fraction=attentive_fraction, robot_radius_m=robot.circumscribed_radius_m
    )
    sim.reset(np.array([0]), [np.random.default_rng(0)])
    return sim


def _rng() -> BatchRNG:
    rng = BatchRNG(1)
    rng.seed(np.array([0]), np.array([7], dtype=np.uint64))
    return rng


def _sight(layout, a, b) -> bool:
    grid = layout.grid
    sdf = np.ascontiguousarray(grid.clearance_m, dtype=np.float64).ravel()
    origin = np.asarray(grid.origin_m, dtype=np.float64)
    rows, cols = grid.shape
    return bool(
        line_of_sight(a[0], a[1], b[0], b[1], sdf, origin, 1.0 / grid.resolution_m, rows, cols, grid.resolution_m)
    )


def _place(sim: PeopleSim, xy, heading_rad: float) -> None:
    sim.xy[0, 0] = xy
    sim.previous_xy[0, 0] = xy
    sim.heading_rad[0, 0] = heading_rad


def _hidden_pair(layout, open_floor):
    """(person xy, robot xy hidden behind a rack, robot xy in view) with both robot spots 3-8 m away."""
    points = open_floor(layout, 0.6, 3000, seed=1)
    for person in points:
        near = points[(np.linalg.norm(points - person, axis=1) > 3.0) & (np.linalg.norm(points - person, axis=1) < 8.0)]
        hidden = [q for q in near if not _sight(layout, person, q)]
        seen = [q for q in near if _sight(layout, person, q)]
        if hidden and seen:
            return person, hidden[0], seen[0]
    raise AssertionError("no blind pair found")


def test_line_of_sight_is_blocked_by_racks_and_clear_in_open_floor(layout, open_corridor, open_floor):
    robot_xy, person_xy = open_corridor(layout, 6.0)
    assert _sight(layout, person_xy, robot_xy)
    grid = layout.grid
    occupied = np.argwhere(grid.occupied)
    row, col = occupied[len(occupied) // 2]
    inside = np.asarray(grid.origin_m) + (np.array([col, row]) + 0.5) * grid.resolution_m
    # from a free point through an occupied cell and beyond: blocked
    free = open_floor(layout, 0.6, 200)
    far = free[np.argmax(np.linalg.norm(free - inside, axis=1))]
    beyond = inside + (inside - far) / np.linalg.norm(inside - far) * 0.01
    assert not _sight(layout, far, beyond)


def test_the_reaction_time_is_respected(layout, robot, open_corridor):
    robot_xy, person_xy = open_corridor(layout, 6.0)
    sim = _sim(layout, robot, 1.0, speed_range_mps=(0.05, 0.05))  # nearly standing, looking at the robot
    toward = math.atan2(*(robot_xy - person_xy)[::-1])
    _place(sim, person_xy, toward)
    rng = _rng()
    noticed_at = None
    for step in range(1, 12):
        sim.step(rng, robot_xy[None], np.zeros((1, 2)))
        if sim.noticed[0, 0] and noticed_at is None:
            noticed_at = step
    assert sim.attentive[0, 0]
    assert noticed_at == 5  # 0.5 s of continuous sight at 10 Hz: not one step earlier


def test_a_person_looking_away_does_not_notice(layout, robot, open_corridor):
    robot_xy, person_xy = open_corridor(layout, 6.0)
    sim = _sim(layout, robot, 1.0, speed_range_mps=(0.05, 0.05))
    away = math.atan2(*(person_xy - robot_xy)[::-1])
    _place(sim, person_xy, away)
    rng = _rng()
    for _ in range(20):
        sim.step(rng, robot_xy[None], np.zeros((1, 2)))
    assert not sim.noticed[0, 0]


def test_behind_a_rack_corner_nobody_reacts_until_the_robot_is_in_line_of_sight(layout, robot, open_floor):
    person_xy, hidden_xy, seen_xy = _hidden_pair(layout, open_floor)
    sim = _sim(layout, robot, 1.0, speed_range_mps=(0.01, 0.01), field_of_view_deg=360.0)
    _place(sim, person_xy, 0.0)
    rng = _rng()
    for _ in range(30):
        sim.step(rng, hidden_xy[None], np.zeros((1, 2)))
        assert not sim.noticed[0, 0] and sim.seen_s[0, 0] == 0.0
    steps = 0
    while not sim.noticed[0, 0]:
        sim.step(rng, seen_xy[None], np.zeros((1, 2)))
        steps += 1
        assert steps <= 5
    assert steps == 5


def test_an_attentive_person_walking_at_a_standing_robot_gives_way_and_keeps_off(layout, robot, open_corridor):
    robot_xy, person_xy = open_corridor(layout, 6.0)
    sim = _sim(layout, robot, 1.0)
    _place(sim, person_xy, math.atan2(*(robot_xy - person_xy)[::-1]))
    rng = _rng()
    contact_m = sim.cfg.radius_m + robot.circumscribed_radius_m
    gaps, gave_way = [], False
    for _ in range(100):
        sim.step(rng, robot_xy[None], np.zeros((1, 2)))
        gaps.append(np.linalg.norm(sim.xy[0, 0] - robot_xy) - contact_m)
        gave_way |= bool(sim.giving_way[0, 0])
    assert gave_way
    assert min(gaps) >= sim.cfg.keep_off_m - 1e-9  # never inside the keep-off distance of the robot's disc
    assert np.linalg.norm(sim.xy[0, 0] - person_xy) > 3.0  # walked on (round the robot), did not freeze


def test_a_distracted_person_walks_straight_into_the_standing_robot(layout, robot, open_corridor):
    robot_xy, person_xy = open_corridor(layout, 6.0)
    sim = _sim(layout, robot, 0.0)
    _place(sim, person_xy, math.atan2(*(robot_xy - person_xy)[::-1]))
    rng = _rng()
    for _ in range(60):
        sim.step(rng, robot_xy[None], np.zeros((1, 2)))
        assert not sim.noticed[0, 0] and not sim.giving_way[0, 0]
    assert not sim.attentive[0, 0]
    passed = np.linalg.norm(sim.xy[0, 0] - person_xy)
    assert passed > 5.0  # people do not see the robot as an obstacle: straight through its disc


def test_a_person_in_the_path_of_a_moving_robot_steps_aside(layout, robot, open_corridor):
    robot_xy, person_xy = open_corridor(layout, 6.0)
    sim = _sim(layout, robot, 1.0, speed_range_mps=(0.8, 0.8))
    direction = (person_xy - robot_xy) / np.linalg.norm(person_xy - robot_xy)
    _place(sim, person_xy, math.atan2(-direction[1], -direction[0]))  # facing the robot
    sim.pause_left_s[0, 0] = 100.0  # standing and chatting: they still step aside
    rng = _rng()
    position = robot_xy.copy()
    velocity = direction * 1.0
    for _ in range(40):
        sim.step(rng, position[None], velocity[None])
        position = position + velocity * DT_S
        if sim.giving_way[0, 0]:
            break
    assert sim.giving_way[0, 0]
    heading = np.array([math.cos(sim.heading_rad[0, 0]), math.sin(sim.heading_rad[0, 0])])
    assert abs(float(heading @ direction)) < 1e-6  # perpendicular to the robot's path
    for _ in range(10):
        sim.step(rng, position[None], velocity[None])
        position = position + velocity * DT_S
    offset = sim.xy[0, 0] - robot_xy
    lateral = abs(offset[0] * direction[1] - offset[1] * direction[0])
    assert lateral > 0.5  # out of the robot's lane


def test_with_everybody_distracted_people_walk_exactly_as_without_a_robot(layout, robot):
    a = _sim(layout, robot, 0.0, turn_noise_radps=0.6, pause_rate_per_s=0.05, speed_range_mps=(0.5, 1.4))
    b = _sim(layout, robot, 0.0, turn_noise_radps=0.6, pause_rate_per_s=0.05, speed_range_mps=(0.5, 1.4))
    ra, rb = _rng(), _rng()
    robot_xy = a.xy[:, 0] + 0.3
    for _ in range(50):
        a.step(ra, robot_xy, np.ones((1, 2)))
        b.step(rb)
    np.testing.assert_array_equal(a.xy, b.xy)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"reaction_time_range_s": (-0.1, 0.5)}, "reaction_time_range_s"),
        ({"reaction_time_range_s": (0.8, 0.3)}, "reaction_time_range_s"),
        ({"field_of_view_deg": 0.0}, "field_of_view_deg"),
        ({"memory_s": -1.0}, "memory_s"),
        ({"min_speed_fraction": 1.5}, "min_speed_fraction"),
        ({"comfort_distance": 0.5}, "unknown people setting"),
    ],
)
def test_bad_attention_settings_get_a_one_line_error(change, message):
    with pytest.raises(UserError, match=message) as error:
        PeopleConfig.from_dict(change)
    assert "\n" not in str(error.value)


def test_the_attentive_fraction_must_be_a_share(layout, robot):
    with pytest.raises(UserError, match="attentive_fraction"):
        PeopleSim(layout, 1, 1, attentive_fraction=1.5)


def test_the_attentive_share_follows_the_fraction(layout, robot):
    sim = PeopleSim(layout, 200, 4, PeopleConfig(), DT_S, attentive_fraction=0.75, robot_radius_m=0.4)
    sim.reset(np.arange(200), [np.random.default_rng([3, i]) for i in range(200)])
    assert 0.7 < sim.attentive.mean() < 0.8
    low, high = PeopleConfig().reaction_time_range_s
    assert low <= sim.reaction_s.min() and sim.reaction_s.max() <= high
