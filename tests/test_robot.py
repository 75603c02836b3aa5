from __future__ import annotations

import mujoco
import numpy as np
import pytest

from warehouse_mj import assets
from warehouse_mj.robot import DiffDrive, RobotSpec, load_robot_spec


def test_spec_reads_every_parameter_from_the_model(robot):
    model = mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_XML))
    assert RobotSpec.from_model(model) == robot
    assert robot.max_decel_mps2 == pytest.approx(2.0)
    assert 1.5 <= robot.max_decel_mps2 <= 2.5
    assert robot.lidar_range_min_m == pytest.approx(0.12) and robot.lidar_range_max_m == pytest.approx(12.0)


def test_spec_from_model_without_numerics_is_a_clear_error():
    model = mujoco.MjModel.from_xml_string("<mujoco/>")
    with pytest.raises(ValueError, match="wheel_radius_m"):
        RobotSpec.from_model(model)


def test_wheel_speeds_and_odometry_round_trip(robot):
    drive = DiffDrive(robot)
    v = np.array([0.0, 0.5, 1.0, 1.2])
    w = np.array([1.0, -0.5, 0.3, 0.0])
    v2, w2 = drive.body_velocity(drive.wheel_speeds(v, w))
    np.testing.assert_allclose(v2, v)
    np.testing.assert_allclose(w2, w)


def test_clip_keeps_every_wheel_within_its_limit_and_keeps_curvature(robot):
    drive = DiffDrive(robot)
    wheels = drive.wheel_speeds(np.array([1.5, 3.0, 0.0]), np.array([2.0, 0.0, 9.0]))
    assert np.all(np.abs(wheels) <= robot.max_wheel_speed_radps + 1e-9)
    v, w = drive.clip(np.array(1.5), np.array(2.0))
    assert float(w / v) == pytest.approx(2.0 / 1.5)
    _, w = drive.clip(np.array(0.0), np.array(9.0))
    assert float(w) == pytest.approx(robot.max_angular_speed_radps)


def test_load_robot_spec_is_cached():
    assert load_robot_spec() is load_robot_spec()


def test_the_specified_conditions_and_the_worst_case_deceleration(robot):
    assert robot.rated_payload_kg > 0
    assert 0 < robot.min_floor_friction_scale <= 1 and 0 < robot.min_motor_strength_scale <= 1
    # the torque limit was sized for the robot's mass (README): 48.4 kg and the wheels' inertia
    assert 48.4 < robot.effective_mass_kg < 51.0
    assert robot.drive_decel_mps2() == pytest.approx(robot.max_decel_mps2)
    worst = robot.worst_case_decel_mps2(1.1)
    expected = robot.max_decel_mps2 * robot.min_motor_strength_scale * robot.effective_mass_kg
    assert worst == pytest.approx(expected / (1.1 * robot.effective_mass_kg + robot.rated_payload_kg))
    assert robot.worst_case_decel_mps2() > worst
    budget_ms = robot.lidar_latency_budget_ms + robot.actuation_latency_budget_ms
    assert robot.latency_budget_s == pytest.approx(1e-3 * budget_ms)
    # the tyres are not the limit: the most slippery specified floor holds twice the worst case on
    # half the weight (the drive wheels carry more, README), so the torque sets the worst case
    floor = mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_SCENE_XML))
    mu = robot.min_floor_friction_scale * floor.geom_friction[floor.geom(assets.FLOOR_GEOM).id, 0]
    assert mu * 9.81 * 0.5 > 2.0 * worst
