from __future__ import annotations

import mujoco
import numpy as np
import pytest
from mujoco import batch as mjbatch

from warehouse_mj import assets
from warehouse_mj.errors import UserError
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


def test_shipped_presets_load_and_nest():
    assert preset_names() == ["nominal", "none", "reality_gap", "sim2real"]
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
    with pytest.raises(UserError, match="nominal, none, reality_gap, sim2real"):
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
