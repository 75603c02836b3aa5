"""The diffbot's physics does what its parameters declare (issue 2's acceptance checks)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from warehouse_mj import assets
from warehouse_mj.robot import DiffDrive, RobotSpec


class Drive:
    """The robot alone on the scene floor, driven by (v, w) commands through DiffDrive."""

    def __init__(self, model: mujoco.MjModel, robot: RobotSpec) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, self.data, model.key(assets.HOME_KEYFRAME).id)
        self.drive = DiffDrive(robot)
        self.base = model.body(assets.ROBOT_BASE_BODY).id
        self.run(0.3)  # let the tyres settle into the floor before any command

    def command(self, v: float, w: float) -> None:
        self.data.ctrl[:] = self.drive.wheel_speeds(v, w)

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds / self.model.opt.timestep)):
            mujoco.mj_step(self.model, self.data)

    def forward_speed(self) -> float:
        """Speed of the whole robot's centre of mass along its heading, over the ground.

        The chassis pitches on its sprung casters, which moves the axle back and forth relative to
        the mass; the centre of mass is what the wheels' torque-limited traction accelerates.
        """
        mujoco.mj_subtreeVel(self.model, self.data)
        heading = self.data.xmat[self.base].reshape(3, 3)[:, 0]
        direction = heading[:2] / np.linalg.norm(heading[:2])
        return float(self.data.subtree_linvel[self.base][:2] @ direction)

    def yaw_rate(self) -> float:
        """Turn rate about the world's vertical axis."""
        rot = self.data.xmat[self.base].reshape(3, 3)
        return float((rot @ self.data.qvel[3:6])[2])

    def position(self) -> np.ndarray:
        return self.data.qpos[:2].copy()


@pytest.mark.parametrize("speed", [1.0, 1.5])
def test_stop_command_stops_within_declared_braking_distance(scene_model, robot, speed, warning_counts):
    sim = Drive(scene_model, robot)
    sim.command(speed, 0.0)
    sim.run(3.0)
    assert math.isclose(sim.forward_speed(), speed, rel_tol=0.02)
    start = sim.position()
    sim.command(0.0, 0.0)
    sim.run(2.0)
    assert abs(sim.forward_speed()) < 0.01  # at rest: what is left is the tyres' contact compliance
    distance = float(np.linalg.norm(sim.position() - start))
    expected = robot.stopping_distance_m(speed)
    assert abs(distance - expected) / expected < 0.15, (distance, expected)
    assert warning_counts(sim.data) == {}


@pytest.mark.parametrize(("v", "w"), [(1.0, 0.0), (0.5, 0.0), (1.5, 0.0), (0.5, 1.0), (0.0, 2.0), (1.0, -1.0)])
def test_speed_and_turn_rate_follow_the_command(scene_model, robot, v, w):
    sim = Drive(scene_model, robot)
    sim.command(v, w)
    sim.run(3.0)
    if v:
        assert abs(sim.forward_speed() - v) <= 0.1 * v
    else:
        assert abs(sim.forward_speed()) < 0.02
    if w:
        assert abs(sim.yaw_rate() - w) <= 0.1 * abs(w)
    else:
        assert abs(sim.yaw_rate()) < 0.02


@pytest.mark.parametrize(("v", "w"), [(3.0, 0.0), (0.0, 5.0), (2.0, -3.0), (-4.0, 0.0)])
def test_commands_beyond_the_limits_are_not_exceeded(scene_model, robot, v, w):
    sim = Drive(scene_model, robot)
    sim.command(v, w)
    speeds, rates = [], []
    for _ in range(300):
        sim.run(0.01)
        speeds.append(abs(sim.forward_speed()))
        rates.append(abs(sim.yaw_rate()))
    # Steady state at or under the limit; the tyres' compliance allows a transient of about 2%.
    assert np.mean(speeds[-100:]) <= robot.max_linear_speed_mps * 1.005
    assert np.mean(rates[-100:]) <= robot.max_angular_speed_radps * 1.005
    assert max(speeds) <= robot.max_linear_speed_mps * 1.03
    assert max(rates) <= robot.max_angular_speed_radps * 1.03


def test_wheel_ctrl_beyond_its_range_is_clamped_by_the_model(scene_model, robot):
    sim = Drive(scene_model, robot)
    sim.data.ctrl[:] = 10 * robot.max_wheel_speed_radps
    sim.run(3.0)
    assert sim.forward_speed() <= robot.max_linear_speed_mps * 1.02


def test_acceleration_is_bounded_by_the_torque_limit(scene_model, robot):
    sim = Drive(scene_model, robot)
    sim.command(1.5, 0.0)
    speeds = []
    for _ in range(100):
        sim.run(0.01)
        speeds.append(sim.forward_speed())
    accel = np.diff(speeds) / 0.01
    assert accel.max() <= robot.max_accel_mps2 * 1.05


def _room_model(half_x: float, half_y: float) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(assets.DIFFBOT_SCENE_XML))
    thickness = 0.1
    for name, pos, size in [
        ("east", (half_x + thickness, 0.3, 1.0), (thickness, half_y + 1.0, 1.0)),
        ("west", (-half_x - thickness, 0.3, 1.0), (thickness, half_y + 1.0, 1.0)),
        ("north", (0.0, half_y + thickness + 0.3, 1.0), (half_x + 1.0, thickness, 1.0)),
        ("south", (0.0, -half_y - thickness + 0.3, 1.0), (half_x + 1.0, thickness, 1.0)),
    ]:
        spec.worldbody.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=list(pos),
            size=list(size),
            contype=0,
            conaffinity=assets.ENVELOPE_BIT,
        )
    return spec.compile()


@pytest.mark.parametrize("yaw_deg", [0.0, 30.0, -100.0])
def test_lidar_ranges_match_walls_at_known_poses(robot, yaw_deg):
    half_x, half_y = 3.0, 2.0
    model = _room_model(half_x, half_y)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    yaw = math.radians(yaw_deg)
    data.qpos[0:2] = [0.4, -0.2]
    data.qpos[3:7] = [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
    # the scan is taken every 1/lidar_rate_hz; run past the first one with the robot at rest
    while data.time < 1.0 / robot.lidar_rate_hz + model.opt.timestep:
        mujoco.mj_step(model, data)
    lidar = model.site(assets.lidar_name(0)).id
    origin = data.site_xpos[lidar][:2]
    heading = math.atan2(data.xmat[model.body(assets.ROBOT_BASE_BODY).id][3], data.xmat[model.body("base").id][0])
    angles = heading + robot.beam_angles_rad()
    c, s = np.cos(angles), np.sin(angles)
    walls_x = np.array([half_x, -half_x])
    walls_y = np.array([half_y + 0.3, -half_y + 0.3])
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = (walls_x[None, :] - origin[0]) / c[:, None]
        ty = (walls_y[None, :] - origin[1]) / s[:, None]
    candidates = np.concatenate([tx, ty], axis=1)
    candidates[~(candidates > 0)] = np.inf
    expected = candidates.min(axis=1)
    measured = np.array([data.sensor(assets.lidar_name(k)).data[0] for k in range(robot.lidar_beams)])
    np.testing.assert_allclose(measured, expected, atol=0.02)


def test_lidar_reports_no_return_beyond_its_walls(robot):
    model = mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_SCENE_XML))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    while data.time < 0.2:
        mujoco.mj_step(model, data)
    measured = np.array([data.sensor(assets.lidar_name(k)).data[0] for k in range(robot.lidar_beams)])
    assert np.all(measured == robot.lidar_no_return_m)


@pytest.mark.parametrize("radius_error", [-0.02, -0.005, 0.0, 0.02])
def test_worn_or_oversized_tyres_keep_traction(robot, radius_error):
    """The sprung casters leave the weight on the drive wheels whatever their radius (regression:
    rigid casters at wheel height lifted the wheels off the floor at 0.4 mm of wear)."""
    spec = mujoco.MjSpec.from_file(str(assets.DIFFBOT_SCENE_XML))
    for name in assets.WHEEL_GEOMS:
        geom = spec.geom(name)
        geom.size = [robot.wheel_radius_m * (1 + radius_error), geom.size[1], robot.wheel_radius_m * (1 + radius_error)]
    sim = Drive(spec.compile(), robot)
    sim.command(0.0, 1.0)
    sim.run(2.0)
    assert sim.yaw_rate() == pytest.approx(1.0 + radius_error, rel=0.05)
    sim.command(1.0, 0.0)
    sim.run(3.0)
    assert sim.forward_speed() == pytest.approx(1.0 + radius_error, rel=0.05)


@pytest.mark.parametrize(("v", "w"), [(0.4, 0.0), (0.75, 0.0), (1.5, 0.0), (1.1, 1.0)])
def test_chassis_rides_level_while_driving(scene_model, robot, v, w):
    """Regression: with a 0.5 kg caster armature the chassis pitched in a 7 Hz limit cycle at
    +-0.11 rad/s whenever it drove, a +-1.8% ripple on the forward speed and on the lidar's plane."""
    sim = Drive(scene_model, robot)
    sim.command(v, w)
    sim.run(3.0)
    pitch_rates, speeds = [], []
    for _ in range(200):
        sim.run(0.01)
        body_rates = sim.data.qvel[3:6]
        pitch_rates.append(abs(body_rates[1]))
        speeds.append(sim.forward_speed())
    assert max(pitch_rates) < 0.01
    assert np.ptp(speeds) < 0.005 * v
