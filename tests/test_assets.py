"""Every asset compiles and steps cleanly, and its declared parameters match its geometry."""

from __future__ import annotations

import math
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from warehouse_mj import assets
from warehouse_mj.layout import PRESETS, generate_layout
from warehouse_mj.layout.mjcf import build_spec
from warehouse_mj.robot import RobotSpec

ALL_XML = sorted(assets.ASSETS_DIR.rglob("*.xml"))


def _step_with_random_controls(model: mujoco.MjModel, seconds: float, seed: int = 0) -> mujoco.MjData:
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    rng = np.random.default_rng(seed)
    low, high = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    for step in range(round(seconds / model.opt.timestep)):
        if step % 10 == 0:
            data.ctrl[:] = rng.uniform(low, high)
        mujoco.mj_step(model, data)
    return data


def test_assets_exist():
    assert assets.DIFFBOT_XML in ALL_XML and assets.DIFFBOT_SCENE_XML in ALL_XML


@pytest.mark.parametrize("path", ALL_XML, ids=lambda p: str(p.relative_to(assets.ASSETS_DIR)))
def test_every_asset_compiles_and_steps_without_warnings(path, warning_counts):
    model = mujoco.MjModel.from_xml_path(str(path))
    data = _step_with_random_controls(model, 2.0)
    assert warning_counts(data) == {}
    assert np.all(np.isfinite(data.qpos))


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_every_preset_layout_compiles_and_steps_without_warnings(preset, robot, warning_counts):
    layout = generate_layout(PRESETS[preset], seed=11, robot=robot, preset=preset)
    model = build_spec(layout, robot).compile()
    data = _step_with_random_controls(model, 2.0, seed=1)
    assert warning_counts(data) == {}
    assert np.all(np.isfinite(data.qpos))


def test_lidar_block_is_what_the_tool_writes():
    result = subprocess.run(
        [sys.executable, str(assets.ASSETS_DIR.parent / "tools" / "write_lidar_block.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr


def test_lidar_has_360_named_beams_counter_clockwise_from_x(robot: RobotSpec):
    model = mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_XML))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert robot.lidar_beams == 360
    assert math.isclose(robot.lidar_angle_increment_rad, math.radians(1.0))
    for k, angle in enumerate(robot.beam_angles_rad()):
        sensor = model.sensor(assets.lidar_name(k))
        assert sensor.type[0] == mujoco.mjtSensor.mjSENS_RANGEFINDER
        assert math.isclose(sensor.cutoff[0], robot.lidar_range_max_m)
        assert math.isclose(model.sensor_interval[sensor.id][0], 1.0 / robot.lidar_rate_hz)
        site = model.site(assets.lidar_name(k))
        assert sensor.objid[0] == site.id
        z_axis = data.site_xmat[site.id].reshape(3, 3)[:, 2]
        np.testing.assert_allclose(z_axis, [math.cos(angle), math.sin(angle), 0.0], atol=1e-8)
        np.testing.assert_allclose(data.site_xpos[site.id][2], robot.lidar_height_m, atol=1e-9)


def test_declared_parameters_match_the_geometry(robot: RobotSpec):
    model = mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_XML))
    left = model.geom("left_wheel")
    right = model.geom("right_wheel")
    assert math.isclose(left.size[0], robot.wheel_radius_m) and math.isclose(left.size[2], robot.wheel_radius_m)
    wheel_y = model.body("left_wheel").pos[1] - model.body("right_wheel").pos[1]
    assert math.isclose(wheel_y, robot.track_width_m)
    assert math.isclose(model.body(assets.ROBOT_BASE_BODY).pos[2], robot.wheel_radius_m)
    chassis = model.geom(assets.CHASSIS_GEOM)
    assert math.isclose(2 * chassis.size[0], robot.footprint_length_m)
    assert math.isclose(2 * chassis.size[1], robot.footprint_width_m)
    assert math.isclose(right.size[0], robot.wheel_radius_m)
    for name in (assets.LEFT_WHEEL_ACTUATOR, assets.RIGHT_WHEEL_ACTUATOR):
        actuator = model.actuator(name)
        np.testing.assert_allclose(actuator.ctrlrange, [-robot.max_wheel_speed_radps, robot.max_wheel_speed_radps])
        np.testing.assert_allclose(actuator.forcerange, [-robot.max_wheel_torque_nm, robot.max_wheel_torque_nm])
    # The torque limit is what bounds deceleration: it must stop the robot's mass at max_decel_mps2.
    mass = model.body_subtreemass[model.body(assets.ROBOT_BASE_BODY).id]
    wheel_inertia = model.body_inertia[model.body("left_wheel").id][1]
    torque_needed = robot.max_decel_mps2 * (0.5 * mass * robot.wheel_radius_m + wheel_inertia / robot.wheel_radius_m)
    assert abs(torque_needed - robot.max_wheel_torque_nm) / robot.max_wheel_torque_nm < 0.02


def test_chassis_touches_obstacles_and_wheels_touch_only_the_floor():
    model = mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_SCENE_XML))
    floor = model.geom(assets.FLOOR_GEOM)
    chassis = model.geom(assets.CHASSIS_GEOM)
    wheel = model.geom("left_wheel")

    def collide(a, b):
        return bool((a.contype & b.conaffinity) | (b.contype & a.conaffinity))

    assert collide(wheel, floor) and not collide(chassis, floor)
    assert chassis.contype[0] & assets.ENVELOPE_BIT and not wheel.contype[0] & assets.ENVELOPE_BIT
