from __future__ import annotations

import mujoco
import numpy as np
import pytest
from mujoco import batch as mjbatch

from warehouse_mj import assets
from warehouse_mj.errors import UserError
from warehouse_mj.privileged import DRAW_TERMS
from warehouse_mj.randomization import (
    TERMS,
    PhysicsFields,
    RandomizationPreset,
    corrupt_scan,
    latency_steps,
    preset_names,
    randomize_friction,
    randomize_mass,
    randomize_motor_strength,
    randomize_wheel_radius,
    set_actuation_latency,
    set_lidar_latency,
)
from warehouse_mj.rng import BatchRNG
from warehouse_mj.robot import load_robot_spec


def test_shipped_presets_load_and_nest():
    assert preset_names() == ["nominal", "none", "rated", "reality_gap", "sim2real"]
    none, nominal, sim2real = (RandomizationPreset.load(n) for n in ("none", "nominal", "sim2real"))
    for term, spec in TERMS.items():
        assert none.ranges[term] == (spec.nominal, spec.nominal)
        lo, hi = sim2real.ranges[term]
        assert lo <= hi
    assert sim2real.maximum("lidar_latency_ms") >= nominal.maximum("lidar_latency_ms")


def test_sample_draws_within_ranges_and_is_reproducible():
    preset = RandomizationPreset.load("sim2real")
    a = preset.sample(np.random.default_rng(3))
    b = preset.sample(np.random.default_rng(3))
    assert a == b
    for key, value in a.items():
        term = key.removesuffix("_left").removesuffix("_right")
        lo, hi = preset.ranges[term]
        assert lo <= value <= hi


def test_user_file(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("lidar_noise_std_m: [0.0, 0.1]\npayload_kg: 25\n")
    preset = RandomizationPreset.load(str(path))
    assert preset.ranges["lidar_noise_std_m"] == (0.0, 0.1)
    assert preset.ranges["payload_kg"] == (25.0, 25.0)
    assert preset.ranges["mass_scale"] == (1.0, 1.0)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("lidar_nosie_std_m: 0.1\n", "unknown randomization term 'lidar_nosie_std_m'"),
        ("payload_kg: -5\n", "payload_kg must be >= 0"),
        ("mass_scale: 0\n", "mass_scale must be positive"),
        ("wheel_radius_error: 0.7\n", "wheel_radius_error must be <= 0.5"),
        ("floor_friction_scale: [1.2, 0.8]\n", "low <= high"),
        ("lidar_latency_ms: [1, 2, 3]\n", r"\[low, high\]"),
        ("lidar_latency_ms: fast\n", "finite number"),
        ("- a\n- b\n", "expected a mapping"),
        ("a: [\n", "not valid YAML"),
    ],
)
def test_bad_files_are_one_line_errors(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(UserError, match=message) as info:
        RandomizationPreset.load(str(path))
    assert "\n" not in str(info.value)


def test_unknown_preset_names_the_choices():
    with pytest.raises(UserError, match="nominal, none, rated, reality_gap, sim2real"):
        RandomizationPreset.load("chaos")


@pytest.fixture
def fields():
    model = mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_SCENE_XML))
    batch = mjbatch.Batch(model, nsim=3, nthread=1)
    wheel_geoms = np.array([model.geom(n).id for n in assets.WHEEL_GEOMS])
    return batch, PhysicsFields(
        nominal=model,
        geom_friction=batch.expand("geom_friction"),
        geom_size=batch.expand("geom_size"),
        geom_rbound=batch.expand("geom_rbound"),
        geom_aabb=batch.expand("geom_aabb"),
        body_mass=batch.expand("body_mass"),
        body_inertia=batch.expand("body_inertia"),
        actuator_forcerange=batch.expand("actuator_forcerange"),
        actuator_delay=batch.expand("actuator_delay"),
        sensor_interval=batch.expand("sensor_interval"),
        sensor_delay=batch.expand("sensor_delay"),
        floor_geom=model.geom(assets.FLOOR_GEOM).id,
        chassis_body=model.body(assets.ROBOT_BASE_BODY).id,
        wheel_geoms=wheel_geoms,
        wheel_actuators=np.array([model.actuator(n).id for n in assets.WHEEL_ACTUATORS]),
        lidar_sensors=np.array([model.sensor(assets.lidar_name(k)).id for k in range(360)]),
    )


def test_each_physics_term_changes_what_it_says_for_its_envs_only(fields):
    _, f = fields
    model = f.nominal
    ids = np.array([1])
    randomize_friction(f, ids, np.array([0.5]))
    assert f.geom_friction[1, f.floor_geom, 0] == pytest.approx(0.5 * model.geom_friction[f.floor_geom, 0])
    assert f.geom_friction[0, f.floor_geom, 0] == pytest.approx(model.geom_friction[f.floor_geom, 0])
    randomize_mass(f, ids, np.array([1.1]), np.array([20.0]))
    assert f.body_mass[1, f.chassis_body] == pytest.approx(1.1 * model.body_mass[f.chassis_body] + 20.0)
    randomize_motor_strength(f, ids, np.array([0.8]))
    np.testing.assert_allclose(
        f.actuator_forcerange[1, f.wheel_actuators], 0.8 * model.actuator_forcerange[f.wheel_actuators]
    )
    randomize_wheel_radius(f, ids, np.array([[0.02, -0.01]]))
    np.testing.assert_allclose(f.geom_size[1, f.wheel_geoms, 0], model.geom_size[f.wheel_geoms, 0] * [1.02, 0.99])
    set_actuation_latency(f, ids, np.array([3]), 0.01)
    np.testing.assert_allclose(f.actuator_delay[1, f.wheel_actuators], 0.03)
    whole = set_lidar_latency(f, ids, np.array([13]), 0.1, 0.01)
    assert whole[0] == 1
    np.testing.assert_allclose(f.sensor_interval[1, f.lidar_sensors, 1], -0.035)
    np.testing.assert_allclose(f.sensor_delay[1, f.lidar_sensors], 0.095)
    for other in (0, 2):
        assert f.body_mass[other, f.chassis_body] == pytest.approx(model.body_mass[f.chassis_body])
        np.testing.assert_allclose(f.geom_size[other, f.wheel_geoms], model.geom_size[f.wheel_geoms])


def test_a_larger_wheel_drives_faster(fields):
    batch, f = fields
    randomize_wheel_radius(f, np.array([1]), np.array([[0.05, 0.05]]))
    batch.reset(keyframe=np.zeros(3, dtype=int))
    batch.ctrl = np.tile([10.0, 10.0], (3, 1))
    batch.step(nstep=200)  # up to speed
    start = batch.bind("qpos")[:, 0].copy()
    batch.step(nstep=200)
    travelled_m = batch.bind("qpos")[:, 0] - start
    assert travelled_m[1] / travelled_m[0] == pytest.approx(1.05, rel=0.01)


def test_lower_friction_and_weaker_motors_brake_longer(fields):
    batch, f = fields
    randomize_motor_strength(f, np.array([1]), np.array([0.5]))
    randomize_friction(f, np.array([2]), np.array([0.1]))
    batch.reset(keyframe=np.zeros(3, dtype=int))
    batch.ctrl = np.tile([20.0, 20.0], (3, 1))
    batch.step(nstep=300)
    start = batch.bind("qpos")[:, 0].copy()
    batch.ctrl = np.zeros((3, 2))
    batch.step(nstep=300)
    distance = batch.bind("qpos")[:, 0] - start
    assert distance[1] > 1.5 * distance[0]
    assert distance[2] > 1.5 * distance[0]


def test_latency_steps_rounds_to_physics_steps():
    np.testing.assert_array_equal(latency_steps(np.array([0, 14, 16, 100]), 0.01), [0, 1, 2, 10])


def test_corrupt_scan_noise_and_dropout():
    rng_a, rng_b = BatchRNG(2), BatchRNG(2)
    rng_a.seed(np.arange(2), [1, 2])
    rng_b.seed(np.arange(2), [3, 4])
    ranges = np.full((2, 360), 5.0)
    ranges[:, :10] = -1.0
    out = corrupt_scan(ranges.copy(), np.array([0.0, 0.05]), np.array([0.0, 0.2]), rng_a, rng_b, -1.0)
    np.testing.assert_array_equal(out[0], ranges[0])
    valid = out[1] > 0
    assert 0.1 < 1 - valid[10:].mean() < 0.3
    assert 0.03 < np.std(out[1][valid]) < 0.07
    assert np.all(out[1][:10] == -1.0)


def test_reality_gap_is_beyond_every_training_preset_on_every_term():
    gap = RandomizationPreset.load("reality_gap")
    harsher_when_lower = {"floor_friction_scale", "motor_strength_scale"}
    for training in ("nominal", "sim2real"):
        train = RandomizationPreset.load(training)
        for term in TERMS:
            if term == "wheel_radius_error":
                assert gap.ranges[term][1] > train.ranges[term][1]
            elif term in harsher_when_lower:
                assert gap.ranges[term][1] < train.ranges[term][0], term
            else:
                assert gap.ranges[term][0] > train.ranges[term][1], term


def test_reality_gap_against_the_rated_preset_lies_beyond_it_on_all_but_floor_and_scan_delay():
    """What the README says: the gap's floor and scan delay overlap the specified ones, the rest lie beyond."""
    gap, rated = RandomizationPreset.load("reality_gap"), RandomizationPreset.load("rated")
    overlap = {"floor_friction_scale", "lidar_latency_ms"}
    for term, spec in TERMS.items():
        (g_lo, g_hi), (r_lo, r_hi) = gap.ranges[term], rated.ranges[term]
        if term == "wheel_radius_error":
            assert g_hi > r_hi
        elif term in overlap:
            assert g_lo < r_hi and g_hi > r_lo, term  # the ranges overlap
        elif spec.adverse == "low":
            assert g_hi < r_lo, term
        else:
            assert g_lo > r_hi, term


def test_the_rated_preset_spans_what_the_robot_is_specified_for():
    rated, robot = RandomizationPreset.load("rated"), load_robot_spec()
    assert rated.ranges["payload_kg"] == (0.0, robot.rated_payload_kg)
    assert rated.ranges["floor_friction_scale"][0] == robot.min_floor_friction_scale
    assert rated.ranges["motor_strength_scale"][0] == robot.min_motor_strength_scale
    assert rated.ranges["lidar_latency_ms"] == (0.0, robot.lidar_latency_budget_ms)
    assert rated.ranges["actuation_latency_ms"] == (0.0, robot.actuation_latency_budget_ms)
    sim2real = RandomizationPreset.load("sim2real")
    for term in TERMS:  # it reaches at least as far as sim2real on every term
        assert rated.ranges[term][0] <= sim2real.ranges[term][0] and rated.ranges[term][1] >= sim2real.ranges[term][1]
    assert set(rated.adverse.terms) == set(DRAW_TERMS)  # the drive terms: the draws a teacher reads


def test_adverse_draws_take_the_share_of_episodes_to_the_worst_corner_together():
    rated = RandomizationPreset.load("rated")
    rng = np.random.default_rng(0)
    draws = [rated.sample(rng) for _ in range(4000)]

    def at_worst(d: dict) -> bool:
        ends = [rated.adverse.bounds(t, *rated.ranges[t]) for t in rated.adverse.terms]
        return all(lo <= d[t] <= hi for t, (lo, hi) in zip(rated.adverse.terms, ends, strict=True))

    share = np.mean([at_worst(d) for d in draws])
    assert 0.23 < share < 0.28  # the 25% of joint draws (independent ones land there 0.2^6 of the time)
    lo, hi = rated.ranges["payload_kg"]
    assert min(d["payload_kg"] for d in draws) < 0.05 * hi  # the other episodes still span the whole range
    assert rated.adverse.bounds("floor_friction_scale", 0.5, 1.25) == (0.5, pytest.approx(0.65))
    assert rated.adverse.bounds("payload_kg", 0.0, 50.0) == (40.0, 50.0)
    # a preset without the block draws exactly as before it: one uniform per term, in order
    sim2real, rng_a, rng_b = RandomizationPreset.load("sim2real"), np.random.default_rng(5), np.random.default_rng(5)
    drawn = sim2real.sample(rng_a)
    lo, hi = sim2real.ranges["lidar_noise_std_m"]
    assert drawn["lidar_noise_std_m"] == float(rng_b.uniform(lo, hi))


@pytest.mark.parametrize(
    ("block", "message"),
    [
        ("[1, 2]", "adverse must be a mapping"),
        ("{share: 0.2, terms: [payload_kg], extra: 1}", "unknown adverse option 'extra'"),
        ("{share: 1.5, terms: [payload_kg]}", "adverse.share"),
        ("{share: 0.2, end: 0, terms: [payload_kg]}", "adverse.end"),
        ("{share: 0.2, terms: [cargo]}", "adverse.terms names unknown term 'cargo'"),
        ("{share: 0.2, terms: [wheel_radius_error]}", "wheel_radius_error has no adverse end"),
        ("{share: 0.2, terms: [payload_kg, payload_kg]}", "names a term twice"),
        ("{share: 0.2, terms: []}", "adverse.terms is empty"),
        ("{share: 0.2, terms: payload_kg}", "adverse.terms must be a list"),
    ],
)
def test_bad_adverse_blocks_are_one_line_errors(tmp_path, block, message):
    path = tmp_path / "mine.yaml"
    path.write_text(f"payload_kg: [0, 40]\nadverse: {block}\n")
    with pytest.raises(UserError, match=message) as caught:
        RandomizationPreset.load(str(path))
    assert "\n" not in str(caught.value) and str(path) in str(caught.value)


def test_the_rated_worst_case_decelerates_as_the_robot_spec_says(fields):
    """RobotSpec.worst_case_decel_mps2 against the physics: rated payload, weakest motors, heaviest build."""
    batch, f = fields
    robot = load_robot_spec()
    ids = np.array([1])
    randomize_mass(f, ids, np.array([1.1]), np.array([robot.rated_payload_kg]))
    randomize_motor_strength(f, ids, np.array([robot.min_motor_strength_scale]))
    randomize_friction(f, ids, np.array([robot.min_floor_friction_scale]))
    batch.reset(keyframe=np.zeros(3, dtype=int))
    batch.ctrl = np.tile([1.0 / robot.wheel_radius_m] * 2, (3, 1))  # 1 m/s
    batch.step(nstep=400)
    batch.ctrl = np.zeros((3, 2))
    start = batch.bind("qpos")[:, 0].copy()
    speed = batch.bind("qvel")[:, 0].copy()
    batch.step(nstep=400)
    distance = batch.bind("qpos")[:, 0] - start
    measured = speed**2 / (2.0 * distance)
    assert measured[0] == pytest.approx(robot.max_decel_mps2, rel=0.15)
    assert measured[1] == pytest.approx(robot.worst_case_decel_mps2(1.1), rel=0.15)
