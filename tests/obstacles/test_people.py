from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.errors import UserError
from warehouse_mj.layout import PRESETS, generate_layout
from warehouse_mj.obstacles.debris import place_debris
from warehouse_mj.obstacles.people import PeopleConfig, PeopleSim
from warehouse_mj.obstacles.walk import box_distance, nearest_box
from warehouse_mj.rng import BatchRNG


@pytest.fixture(scope="module")
def layouts(robot):
    seeds = {"small": 2, "medium": 0, "large": 1}
    return {name: generate_layout(PRESETS[name], seed, robot, preset=name) for name, seed in seeds.items()}


def _rng(num_envs: int, base: int, ids=None) -> BatchRNG:
    """Env i's key is base + ids[i] (ids defaults to 0..num_envs-1)."""
    ids = np.arange(num_envs) if ids is None else np.asarray(ids)
    rng = BatchRNG(num_envs)
    rng.seed(np.arange(num_envs), ids.astype(np.uint64) + np.uint64(base))
    return rng


def _sim(layout, num_envs=8, people=14, seed=0, cfg=None, keepout=None, keepout_radius_m=0.0):
    sim = PeopleSim(layout, num_envs, people, cfg)
    sim.reset(
        np.arange(num_envs),
        [np.random.default_rng([seed, i]) for i in range(num_envs)],
        keepout,
        keepout_radius_m,
    )
    return sim, _rng(num_envs, 1000 + seed)


def _pair_distances(xy: np.ndarray) -> np.ndarray:
    d = np.linalg.norm(xy[:, :, None, :] - xy[:, None, :, :], axis=-1)
    d[:, np.arange(xy.shape[1]), np.arange(xy.shape[1])] = np.inf
    return d


def test_people_stay_out_of_racks_and_walls_and_apart(layouts):
    cfg = PeopleConfig()
    for name, layout in layouts.items():
        for seed in range(2):
            sim, rng = _sim(layout, seed=seed)
            xmin, ymin, xmax, ymax = layout.bounds_m
            for _ in range(400):
                sim.step(rng)
                clearance = layout.grid.clearance_at(sim.xy)
                assert clearance.min() >= cfg.radius_m + cfg.clearance_margin_m, name
                assert np.all(sim.xy[..., 0] > xmin) and np.all(sim.xy[..., 0] < xmax)
                assert np.all(sim.xy[..., 1] > ymin) and np.all(sim.xy[..., 1] < ymax)
                assert _pair_distances(sim.xy).min() >= sim.min_separation_m - 1e-9


def test_speeds_in_range_zero_while_paused_and_pauses_happen(layouts):
    cfg = PeopleConfig()
    sim, rng = _sim(layouts["medium"], num_envs=16)
    lo, hi = cfg.speed_range_mps
    assert np.all((sim.walk_speed_mps >= lo) & (sim.walk_speed_mps <= hi))
    paused_steps, moving_steps = 0, 0
    for _ in range(600):
        sim.step(rng)
        speed = np.linalg.norm(sim.xy - sim.previous_xy, axis=-1) / sim.dt_s
        moving = speed > 1e-9
        assert np.all((speed[moving] >= lo - 1e-9) & (speed[moving] <= hi + 1e-9))
        np.testing.assert_allclose(speed, sim.speed_mps, atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(sim.velocity_xy, axis=-1), speed, atol=1e-9)
        assert not np.any(moving & sim.paused)
        paused_steps += int(sim.paused.sum())
        moving_steps += int(moving.sum())
    total = 600 * sim.xy.shape[0] * sim.xy.shape[1]
    # pause_rate 0.05/s with a mean pause of 2.5 s: about one step in nine is a pause.
    assert 0.03 < paused_steps / total < 0.25
    assert moving_steps / total > 0.7


def test_people_cover_ground(layouts):
    for layout in layouts.values():
        sim, rng = _sim(layout, num_envs=8)
        start = sim.xy.copy()
        for _ in range(300):  # 30 s
            sim.step(rng)
        assert np.linalg.norm(sim.xy - start, axis=-1).mean() > 3.0


def test_reset_keeps_out_of_the_keepout_and_apart(layouts):
    layout = layouts["small"]
    cfg = PeopleConfig()
    poses = np.array([[p.x_m, p.y_m] for p in layout.candidates])
    num_envs = 12
    picks = np.random.default_rng(5).integers(len(poses), size=(num_envs, 2))
    keepout = poses[picks]
    sim, _ = _sim(layout, num_envs=num_envs, people=20, keepout=keepout, keepout_radius_m=2.0)
    distance = np.linalg.norm(sim.xy[:, :, None, :] - keepout[:, None, :, :], axis=-1)
    assert distance.min() > 2.0 + cfg.radius_m
    assert layout.grid.clearance_at(sim.xy).min() > cfg.radius_m + cfg.clearance_margin_m
    assert _pair_distances(sim.xy).min() >= sim.min_separation_m
    np.testing.assert_array_equal(sim.previous_xy, sim.xy)


def test_same_inputs_same_motion(layouts):
    layout = layouts["medium"]
    runs = []
    for _ in range(2):
        sim, rng = _sim(layout, seed=3)
        for _ in range(200):
            sim.step(rng)
        runs.append((sim.xy.copy(), sim.heading_rad.copy(), sim.pause_left_s.copy()))
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a, b)


def test_an_env_moves_the_same_alone_or_in_a_batch(layouts):
    layout = layouts["medium"]
    batch = PeopleSim(layout, 8, 14)
    batch.reset(np.arange(8), [np.random.default_rng([7, i]) for i in range(8)])
    batch_rng = _rng(8, 50)
    alone = PeopleSim(layout, 1, 14)
    alone.reset(np.array([0]), [np.random.default_rng([7, 5])])
    alone_rng = _rng(1, 50, ids=[5])
    for _ in range(200):
        batch.step(batch_rng)
        alone.step(alone_rng)
    np.testing.assert_array_equal(batch.xy[5], alone.xy[0])
    np.testing.assert_array_equal(batch.heading_rad[5], alone.heading_rad[0])


def test_reset_touches_only_the_given_envs(layouts):
    sim, rng = _sim(layouts["small"], num_envs=4)
    for _ in range(20):
        sim.step(rng)
    before = sim.xy.copy()
    sim.reset(np.array([2]), [np.random.default_rng(99)])
    np.testing.assert_array_equal(sim.xy[[0, 1, 3]], before[[0, 1, 3]])
    assert not np.array_equal(sim.xy[2], before[2])
    np.testing.assert_array_equal(sim.previous_xy[2], sim.xy[2])


def test_no_people_is_fine(layouts):
    sim, rng = _sim(layouts["small"], num_envs=3, people=0)
    sim.step(rng)
    assert sim.xy.shape == (3, 0, 2)


@pytest.mark.parametrize(
    "change",
    [
        {"radius_m": 0.0},
        {"height_m": -1.0},
        {"speed_range_mps": (1.4, 0.5)},
        {"speed_range_mps": (0.0, 1.0)},
        {"pause_duration_s": (4.0, 1.0)},
        {"pause_rate_per_s": -0.1},
        {"lookahead_m": float("nan")},
    ],
)
def test_bad_configs_are_refused(layouts, change):
    with pytest.raises(UserError, match="PeopleConfig"):
        PeopleSim(layouts["small"], 2, 3, PeopleConfig(**change))


def test_an_impossible_crowd_is_refused(layouts):
    sim = PeopleSim(layouts["small"], 1, 3000)
    with pytest.raises(UserError, match="cannot place"):
        sim.reset(np.array([0]), [np.random.default_rng(0)])


def test_people_walk_around_debris(layouts, robot):
    layout = layouts["medium"]
    cfg = PeopleConfig()
    num_envs = 6
    pieces = [place_debris(layout, np.random.default_rng(i), 100, None, 0.0, robot) for i in range(num_envs)]
    sim = PeopleSim(layout, num_envs, 20)
    sim.reset(np.arange(num_envs), [np.random.default_rng([9, i]) for i in range(num_envs)], debris=pieces)
    rng = _rng(num_envs, 77)
    closest = np.inf
    for step in range(600):
        if step:
            sim.step(rng)
        for env, debris in enumerate(pieces):
            cos, sin = np.cos(debris.yaw_rad), np.sin(debris.yaw_rad)
            half = np.ascontiguousarray(debris.half_size_m[:, :2])
            d = np.array([nearest_box(x, y, debris.center_xy, cos, sin, half)[1] for x, y in sim.xy[env]])
            assert d.min() >= cfg.radius_m + cfg.clearance_margin_m
            closest = min(closest, float(d.min()))
    assert closest < 0.5  # they did come by the debris
    # A reset without debris forgets it.
    sim.reset(np.arange(num_envs), [np.random.default_rng([9, i]) for i in range(num_envs)])
    assert np.all(sim._debris_xy > 1e5)


def test_box_distance_is_signed_distance_to_a_rotated_box():
    points = [(1.0, 2.0), (2.0, 2.0), (1.0, 3.0), (1.6, 2.35), (1.0, 2.1)]
    d = [box_distance(x, y, 1.0, 2.0, 1.0, 0.0, 0.5, 0.25) for x, y in points]
    np.testing.assert_allclose(d, [-0.25, 0.5, 0.75, np.hypot(0.1, 0.1), -0.15])
    turned = [box_distance(x, y, 1.0, 2.0, 0.0, 1.0, 0.5, 0.25) for x, y in points[:3]]  # 90 degrees
    np.testing.assert_allclose(turned, [-0.25, 0.75, 0.5])


def test_nearest_box_picks_the_closest_piece():
    centers = np.array([[0.0, 0.0], [3.0, 0.0]])
    half = np.array([[0.5, 0.5], [0.25, 0.25]])
    index, distance = nearest_box(2.5, 0.0, centers, np.ones(2), np.zeros(2), half)
    assert index == 1 and distance == pytest.approx(0.25)
    assert nearest_box(0.0, 0.0, np.zeros((0, 2)), np.ones(0), np.zeros(0), np.zeros((0, 2)))[1] == np.inf
