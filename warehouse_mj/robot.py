"""The diffbot as code sees it: parameters read from its MJCF and the drive's kinematics.

The MJCF is the one source of truth. ``RobotSpec.from_model`` reads the ``<custom><numeric>``
parameters of a compiled model, so a warehouse model that contains the robot yields the same
numbers as the robot's own file, and nobody copies a wheel radius into Python.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from warehouse_mj import assets


@dataclass(frozen=True)
class RobotSpec:
    """Physical parameters of the differential-drive robot, in SI units."""

    wheel_radius_m: float
    track_width_m: float
    max_linear_speed_mps: float
    max_angular_speed_radps: float
    max_accel_mps2: float
    max_decel_mps2: float
    max_wheel_torque_nm: float
    footprint_length_m: float
    footprint_width_m: float
    lidar_beams: int
    lidar_angle_min_rad: float
    lidar_angle_increment_rad: float
    lidar_range_min_m: float
    lidar_range_max_m: float
    lidar_no_return_m: float
    lidar_x_m: float
    lidar_height_m: float
    lidar_rate_hz: float
    # The conditions the robot is specified for (ISO 3691-4: it must stop within its detection
    # range in the worst of them): the load it may carry, the most slippery floor (a share of the
    # floor's nominal tyre friction), the weakest drive (a share of the nominal wheel torque, at
    # an end-of-discharge battery and hot windings) and the delays of its scan and its drive loop.
    rated_payload_kg: float
    min_floor_friction_scale: float
    min_motor_strength_scale: float
    lidar_latency_budget_ms: float
    actuation_latency_budget_ms: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> RobotSpec:
        """Read every field from the model's custom numerics of the same name."""
        values = {}
        for field in dataclasses.fields(cls):
            try:
                value = float(model.numeric(field.name).data[0])
            except KeyError as exc:
                raise ValueError(f"model has no <numeric name={field.name!r}>") from exc
            values[field.name] = int(value) if field.type == "int" else value
        return cls(**values)

    @property
    def max_wheel_speed_radps(self) -> float:
        """Wheel speed that gives the top linear speed: the wheel actuators' ctrl limit."""
        return self.max_linear_speed_mps / self.wheel_radius_m

    @property
    def inscribed_radius_m(self) -> float:
        """Radius of the largest circle inside the footprint: half its width."""
        return 0.5 * min(self.footprint_length_m, self.footprint_width_m)

    @property
    def circumscribed_radius_m(self) -> float:
        """Radius of the circle around the footprint: room the robot needs to turn in place."""
        return 0.5 * math.hypot(self.footprint_length_m, self.footprint_width_m)

    @property
    def footprint_half_extents_m(self) -> tuple[float, float]:
        """Half length (along +x) and half width (along +y) of the footprint."""
        return 0.5 * self.footprint_length_m, 0.5 * self.footprint_width_m

    @property
    def effective_mass_kg(self) -> float:
        """The unloaded robot's mass as the torque limit sees it (kg): 48.4 kg plus the wheels' inertia.

        ``max_wheel_torque_nm`` was sized to decelerate the robot at ``max_decel_mps2`` (README), so
        two wheels' torque over the rim is this mass times that deceleration.
        """
        return 2.0 * self.max_wheel_torque_nm / (self.max_decel_mps2 * self.wheel_radius_m)

    def drive_decel_mps2(self, motor_strength_scale=1.0, mass_scale=1.0, payload_kg=0.0):
        """The deceleration the torque limit gives a robot of this drive and load (m/s^2; arrays broadcast).

        ``max_decel_mps2`` for the unloaded robot; it scales with the motors' strength and inversely
        with the mass (``mass_scale`` times the robot, plus the payload): the randomization terms of
        the same names.
        """
        mass_kg = self.effective_mass_kg
        return self.max_decel_mps2 * motor_strength_scale * mass_kg / (mass_scale * mass_kg + payload_kg)

    def worst_case_decel_mps2(self, mass_scale: float = 1.0) -> float:
        """The deceleration the drive can still give at the rated payload and the weakest motors (m/s^2).

        The tyres are not the limit on the specified floors: even the most slippery one holds
        several times this (``tests/test_robot.py`` checks it from the scene's floor friction), so
        the torque sets the worst case.
        """
        return float(self.drive_decel_mps2(self.min_motor_strength_scale, mass_scale, self.rated_payload_kg))

    @property
    def latency_budget_s(self) -> float:
        """The scan's and the drive loop's delays together, in seconds: what a worst-case reaction adds."""
        return 1e-3 * (self.lidar_latency_budget_ms + self.actuation_latency_budget_ms)

    def stopping_distance_m(self, speed_mps: float) -> float:
        """Braking distance from ``speed_mps`` at the declared maximum deceleration."""
        return speed_mps**2 / (2.0 * self.max_decel_mps2)

    def beam_angles_rad(self) -> np.ndarray:
        """Beam angles in the robot frame, counter-clockwise from +x (ROS LaserScan order)."""
        return self.lidar_angle_min_rad + self.lidar_angle_increment_rad * np.arange(self.lidar_beams)


@lru_cache(maxsize=4)
def load_robot_spec(path: Path = assets.DIFFBOT_XML) -> RobotSpec:
    """Compile the robot's MJCF and read its parameters."""
    return RobotSpec.from_model(mujoco.MjModel.from_xml_path(str(path)))


class DiffDrive:
    """Converts body velocity commands (v, w) into wheel angular velocities and back.

    Commands beyond the limits are clipped: |v| to the top linear speed, |w| to the top turn
    rate, and then both scaled down together if a wheel would exceed its speed limit, which
    keeps the commanded curvature. All methods take and return numpy arrays (vectorized over
    any leading shape).
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self._half_track_m = 0.5 * spec.track_width_m

    def clip(self, v_mps: np.ndarray, w_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clip a command to the robot's speed limits, keeping curvature at the wheel limit."""
        spec = self.spec
        v = np.clip(v_mps, -spec.max_linear_speed_mps, spec.max_linear_speed_mps)
        w = np.clip(w_radps, -spec.max_angular_speed_radps, spec.max_angular_speed_radps)
        rim_speed = np.abs(v) + np.abs(w) * self._half_track_m
        scale = np.minimum(1.0, spec.max_linear_speed_mps / np.maximum(rim_speed, 1e-12))
        return v * scale, w * scale

    def wheel_speeds(self, v_mps: np.ndarray, w_radps: np.ndarray) -> np.ndarray:
        """Return (..., 2) wheel angular velocities [left, right] in rad/s for a clipped command."""
        v, w = self.clip(np.asarray(v_mps, dtype=float), np.asarray(w_radps, dtype=float))
        left = (v - w * self._half_track_m) / self.spec.wheel_radius_m
        right = (v + w * self._half_track_m) / self.spec.wheel_radius_m
        return np.stack([left, right], axis=-1)

    def body_velocity(self, wheel_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Odometry: (v in m/s, w in rad/s) from (..., 2) wheel angular velocities [left, right]."""
        wheel = np.asarray(wheel_radps, dtype=float)
        rim_left = wheel[..., 0] * self.spec.wheel_radius_m
        rim_right = wheel[..., 1] * self.spec.wheel_radius_m
        return 0.5 * (rim_left + rim_right), (rim_right - rim_left) / self.spec.track_width_m
