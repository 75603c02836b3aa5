"""What a runner must know to rebuild a policy's observation, recorded in the exported file.

An ONNX export carries, beside its graph, the robot parameters its observation was built from
(``DeploySpec``): the lidar's beam layout and range limits, the scan stack depth, the speed
limits that scale the proprioception and the action box. The export takes them from the robot's
MJCF (``RobotSpec``) when it is written, so a robot computer needs neither MuJoCo nor the MJCF to
run the file, and a file keeps describing the robot it was trained for if the MJCF changes later.

Plain data and numpy only: nothing here imports MuJoCo or torch.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from warehouse_mj.errors import UserError
from warehouse_mj.observation import (
    LAST_COMMAND_FIELDS,
    PROPRIO_FIELDS,
    SCAN_STACK,
    ObservationSpec,
)

if TYPE_CHECKING:
    from warehouse_mj.robot import RobotSpec

DEPLOY_KEY = "deploy"  # the block's key inside the export's warehouse_mj metadata


@dataclass(frozen=True)
class ScanDefinition:
    """The scan a policy reads: ``beams`` rays at ``angle_min_rad + k * angle_increment_rad``.

    Angles are counter-clockwise about +z from the robot's +x axis (ROS LaserScan conventions);
    ranges are clipped to [range_min_m, range_max_m] and scaled by 1 / range_max_m; a reading of
    ``no_return_m`` (or any value <= 0) means "nothing within range". ``stack`` scans, oldest first.
    """

    beams: int
    angle_min_rad: float
    angle_increment_rad: float
    range_min_m: float
    range_max_m: float
    no_return_m: float
    stack: int = SCAN_STACK

    @classmethod
    def from_robot(cls, robot: RobotSpec, stack: int = SCAN_STACK) -> ScanDefinition:
        """The robot's lidar as its MJCF declares it."""
        return cls(
            beams=robot.lidar_beams,
            angle_min_rad=robot.lidar_angle_min_rad,
            angle_increment_rad=robot.lidar_angle_increment_rad,
            range_min_m=robot.lidar_range_min_m,
            range_max_m=robot.lidar_range_max_m,
            no_return_m=robot.lidar_no_return_m,
            stack=stack,
        )

    def beam_angles_rad(self) -> np.ndarray:
        """(beams,) beam angles in the robot frame, as ``RobotSpec.beam_angles_rad``."""
        return self.angle_min_rad + self.angle_increment_rad * np.arange(self.beams)

    def check(self) -> str | None:
        """What is wrong with these numbers, or None."""
        if not (isinstance(self.beams, int) and self.beams > 0 and isinstance(self.stack, int) and self.stack > 0):
            return f"beams ({self.beams!r}) and stack ({self.stack!r}) must be positive integers"
        floats = (self.angle_min_rad, self.angle_increment_rad, self.range_min_m, self.range_max_m, self.no_return_m)
        if not all(math.isfinite(v) for v in floats):
            return "angles and ranges must be finite"
        if self.angle_increment_rad == 0.0:
            return "angle_increment_rad is 0"
        if not 0.0 < self.range_min_m < self.range_max_m:
            return f"needs 0 < range_min_m < range_max_m, got {self.range_min_m} and {self.range_max_m}"
        if self.no_return_m > 0.0:
            return f"no_return_m must be <= 0 (the observation reads <= 0 as no return), got {self.no_return_m}"
        return None


@dataclass(frozen=True)
class DeploySpec:
    """Everything beyond the graph that turns sensor readings into the policy's input and its output into commands."""

    scan: ScanDefinition
    max_linear_speed_mps: float  # proprio[0] = odometry speed / this
    max_angular_speed_radps: float  # proprio[1] = odometry yaw rate / this
    action_low: tuple[float, float]  # (v m/s, w rad/s): the runner's commands lie in [low, high]
    action_high: tuple[float, float]
    scan_spacing_steps: int = 1  # control periods between the stacked scans
    last_command: bool = False  # the proprioception ends with the last command sent (LAST_COMMAND_FIELDS)
    drive_history_steps: int = 0  # ... and then earlier periods' odometry and commands (drive_history_fields)

    @classmethod
    def from_robot(
        cls, robot: RobotSpec, stack: int = SCAN_STACK, observation: ObservationSpec | None = None
    ) -> DeploySpec:
        """The robot's parameters and the environment's action box (``interface.action_bounds``).

        ``observation`` (when given, its ``scan_stack`` replaces ``stack``) is what the policy reads.
        """
        from warehouse_mj.interface import action_bounds

        low, high = action_bounds(robot)
        observation = observation or ObservationSpec(scan_stack=stack)
        return cls(
            scan=ScanDefinition.from_robot(robot, observation.scan_stack),
            max_linear_speed_mps=robot.max_linear_speed_mps,
            max_angular_speed_radps=robot.max_angular_speed_radps,
            action_low=(float(low[0]), float(low[1])),
            action_high=(float(high[0]), float(high[1])),
            scan_spacing_steps=observation.scan_spacing_steps,
            last_command=observation.last_command,
            drive_history_steps=observation.drive_history_steps,
        )

    @property
    def observation(self) -> ObservationSpec:
        """What the policy reads, as the environment's ``ObservationSpec``."""
        return ObservationSpec(self.scan.stack, self.scan_spacing_steps, self.last_command, self.drive_history_steps)

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the export's JSON metadata (the proprioception by name; no flag for the last command)."""
        out = asdict(self)
        out["action_low"], out["action_high"] = list(self.action_low), list(self.action_high)
        del out["last_command"], out["drive_history_steps"]
        out["proprio_fields"] = list(self.observation.proprio_fields)
        return out

    @classmethod
    def from_dict(cls, data: object, where: str) -> DeploySpec:
        """The block an export recorded; one-line UserError naming ``where`` if it is malformed."""

        def bad(problem: str) -> UserError:
            return UserError(f"{where}: bad deploy metadata: {problem}")

        if not isinstance(data, Mapping):
            raise bad(f"expected a mapping, got {type(data).__name__}")
        fields = data.get("proprio_fields", list(PROPRIO_FIELDS))  # exports before the field: the paper's
        layout = ObservationSpec.proprio_layout(fields) if isinstance(fields, list) else None
        if layout is None:
            known = (list(PROPRIO_FIELDS), list(PROPRIO_FIELDS + LAST_COMMAND_FIELDS))
            raise bad(
                f"its proprioception is {fields}, this code builds {' or '.join(map(str, known))}, "
                "the latter followed by drive_history_fields(k)"
            )
        last_command, history_steps = layout
        try:
            scan = dict(data["scan"])
            scan_def = ScanDefinition(
                beams=_integer(scan["beams"]),
                angle_min_rad=float(scan["angle_min_rad"]),
                angle_increment_rad=float(scan["angle_increment_rad"]),
                range_min_m=float(scan["range_min_m"]),
                range_max_m=float(scan["range_max_m"]),
                no_return_m=float(scan["no_return_m"]),
                stack=_integer(scan["stack"]),
            )
            low = tuple(float(v) for v in data["action_low"])
            high = tuple(float(v) for v in data["action_high"])
            spec = cls(
                scan=scan_def,
                max_linear_speed_mps=float(data["max_linear_speed_mps"]),
                max_angular_speed_radps=float(data["max_angular_speed_radps"]),
                action_low=low,  # type: ignore[arg-type]
                action_high=high,  # type: ignore[arg-type]
                scan_spacing_steps=_integer(data.get("scan_spacing_steps", 1)),
                last_command=last_command,
                drive_history_steps=history_steps,
            )
        except KeyError as exc:
            raise bad(f"lacks {exc.args[0]!r}") from None
        except (TypeError, ValueError) as exc:
            raise bad(str(exc)) from None
        problem = scan_def.check() or spec._check()
        if problem:
            raise bad(problem)
        return spec

    def _check(self) -> str | None:
        if not (isinstance(self.scan_spacing_steps, int) and self.scan_spacing_steps >= 1):
            return f"scan_spacing_steps must be a positive integer, got {self.scan_spacing_steps!r}"
        speeds = (self.max_linear_speed_mps, self.max_angular_speed_radps)
        if not all(math.isfinite(v) and v > 0.0 for v in speeds):
            return f"speed limits must be positive, got {speeds}"
        box = (*self.action_low, *self.action_high)
        if len(self.action_low) != 2 or len(self.action_high) != 2 or not all(math.isfinite(v) for v in box):
            return "the action box must be two finite (v, w) pairs"
        if not all(lo < hi for lo, hi in zip(self.action_low, self.action_high, strict=True)):
            return f"the action box needs low < high, got {self.action_low} and {self.action_high}"
        return None


def _integer(value: object) -> int:
    """``value`` as an int if it is one (JSON may give 360.0); ValueError otherwise."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value % 1:
        raise ValueError(f"expected an integer, got {value!r}")
    return int(value)
