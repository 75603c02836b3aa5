"""The policy's observation, defined once: what the environment builds and the robot's runner rebuilds.

Table 1 of the paper: the last ``SCAN_STACK`` lidar scans, oldest first, and ``PROPRIO_DIM``
proprioceptive values. ``ObservationSpec`` widens it, for the method issue's policies: the stacked
scans taken ``scan_spacing_steps`` control periods apart (three scans 0.1 s apart show an AGV at
11 m move 1.5 beams; 0.3 s apart, 4.5), and the last command sent in the proprioception (what a
planner like DWA keeps as its memory). The default spec is the paper's observation, which every
policy exported before it reads. The simulation (``warehouse_mj.env``) and the torch-free deploy runner
(``warehouse_mj.deploy``) both call these functions, so a policy sees on the robot exactly the
numbers it was trained and evaluated on. Numpy only: a robot computer needs neither MuJoCo nor
torch to import this module.

Scan preprocessing: a range is clipped to [range_min, range_max]; a beam with no return (the
rangefinder's -1, or any value <= 0) reads range_max, as a ROS LaserScan's out-of-range reading is
"nothing there"; the result is divided by range_max, so every value lies in [range_min / range_max, 1].
Near-field channels, when a model uses them, are computed inside the model from this scan (they
travel in its ONNX graph), not here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from warehouse_mj.errors import UserError

SCAN_STACK = 3  # the policy sees the last 3 scans (the paper's temporal stack)
MAX_DRIVE_HISTORY_STEPS = 50  # 5 s of control periods: more is a sequence model's job
PROPRIO_DIM = 4  # v / v_max, w / w_max, subgoal distance (m), subgoal heading (rad)
PROPRIO_FIELDS = ("speed_fraction", "yaw_rate_fraction", "subgoal_distance_m", "subgoal_heading_rad")
# with ObservationSpec.last_command: the command sent last period, over the robot's limits like the odometry
LAST_COMMAND_FIELDS = ("last_speed_command_fraction", "last_yaw_rate_command_fraction")
# with ObservationSpec.drive_history_steps: the odometry and last command of earlier periods
DRIVE_FIELDS = PROPRIO_FIELDS[:2] + LAST_COMMAND_FIELDS
DRIVE_COLUMNS = (0, 1, PROPRIO_DIM, PROPRIO_DIM + 1)  # where DRIVE_FIELDS sit in the proprioception


def drive_history_fields(steps: int) -> tuple[str, ...]:
    """The drive history's names, oldest first: ``<field>_<k>_ago`` for k = steps ... 1 periods ago."""
    return tuple(f"{name}_{k}_ago" for k in range(steps, 0, -1) for name in DRIVE_FIELDS)


@dataclass(frozen=True)
class ObservationSpec:
    """What a policy reads: how many scans, how far apart, and whether its last command is in the proprioception.

    ``scan_stack`` scans, oldest first, ``scan_spacing_steps`` control periods apart (the newest is
    this period's); ``last_command`` appends ``LAST_COMMAND_FIELDS`` to ``PROPRIO_FIELDS``;
    ``drive_history_steps`` (with ``last_command``) appends the odometry and last command of that
    many earlier periods (``drive_history_fields``): how the robot answered its recent commands,
    from which a policy can tell a weak or loaded drive from a strong one before it must brake. The
    environment (``EnvConfig.observation``), a checkpoint's metadata and an export's deploy block
    record it as ``to_dict()``; the default is the paper's observation.
    """

    scan_stack: int = SCAN_STACK
    scan_spacing_steps: int = 1
    last_command: bool = False
    drive_history_steps: int = 0

    @classmethod
    def from_dict(cls, values: Mapping[str, Any] | None, source: str) -> ObservationSpec:
        """A checked spec from a plain mapping (missing keys: the defaults); one-line UserError otherwise."""
        values = {} if values is None else values
        if not isinstance(values, Mapping):
            raise UserError(f"{source}: observation must be a mapping, got {type(values).__name__}")
        known = ("scan_stack", "scan_spacing_steps", "last_command", "drive_history_steps")
        unknown = sorted(set(values) - set(known))
        if unknown:
            raise UserError(f"{source}: unknown observation option {unknown[0]!r}; known: {', '.join(known)}")
        spec = cls(**values)
        for name in ("scan_stack", "scan_spacing_steps"):
            value = getattr(spec, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise UserError(f"{source}: observation.{name} must be a positive integer, got {value!r}")
        if not isinstance(spec.last_command, bool):
            raise UserError(f"{source}: observation.last_command must be true or false, got {spec.last_command!r}")
        steps = spec.drive_history_steps
        if isinstance(steps, bool) or not isinstance(steps, int) or not 0 <= steps <= MAX_DRIVE_HISTORY_STEPS:
            raise UserError(
                f"{source}: observation.drive_history_steps must be an integer from 0 to {MAX_DRIVE_HISTORY_STEPS}, "
                f"got {steps!r}"
            )
        if steps and not spec.last_command:
            raise UserError(
                f"{source}: observation.drive_history_steps needs last_command: true (its history is of both)"
            )
        return spec

    def to_dict(self) -> dict[str, Any]:
        """Plain data for configs and metadata (without ``drive_history_steps`` when it is 0, as before it)."""
        out = asdict(self)
        if not self.drive_history_steps:
            del out["drive_history_steps"]
        return out

    @property
    def proprio_fields(self) -> tuple[str, ...]:
        """The proprioception's values, in order."""
        return (
            PROPRIO_FIELDS
            + (LAST_COMMAND_FIELDS if self.last_command else ())
            + drive_history_fields(self.drive_history_steps)
        )

    @staticmethod
    def proprio_layout(fields: object) -> tuple[bool, int] | None:
        """(last_command, drive_history_steps) of the spec whose ``proprio_fields`` are ``fields``, or None.

        The inverse of ``proprio_fields``, for readers of recorded field lists (an export's deploy
        block, a model card): the one place that knows which lists this code builds.
        """
        if not isinstance(fields, list | tuple):
            return None
        fields = tuple(fields)
        if fields == PROPRIO_FIELDS:
            return False, 0
        head = PROPRIO_FIELDS + LAST_COMMAND_FIELDS
        steps, rest = divmod(len(fields) - len(head), len(DRIVE_FIELDS))
        if fields[: len(head)] != head or rest or not 0 <= steps <= MAX_DRIVE_HISTORY_STEPS:
            return None
        return (True, steps) if fields[len(head) :] == drive_history_fields(steps) else None

    @property
    def proprio_dim(self) -> int:
        """How many proprioceptive values."""
        return len(self.proprio_fields)

    @property
    def history_steps(self) -> int:
        """Scans kept to pick the stack from: the newest and the oldest are this many minus one periods apart."""
        return (self.scan_stack - 1) * self.scan_spacing_steps + 1


class ScanHistory:
    """The last ``spec.history_steps`` normalised scans of N robots, and the stack a policy reads from them.

    One class for the environment and the deploy runner, so that both stack the same scans. A
    start fills the whole history with its first scan (the environment's and the runner's
    convention at an episode's start).
    """

    def __init__(self, num: int, beams: int, spec: ObservationSpec) -> None:
        self.spec = spec
        self.buffer = np.zeros((num, spec.history_steps, beams), dtype=np.float32)

    def push(self, scan: np.ndarray) -> None:
        """A new period's scans (N, beams) for every robot: the oldest drops out."""
        self.buffer[:, :-1] = self.buffer[:, 1:]
        self.buffer[:, -1] = scan

    def fill(self, ids: np.ndarray, scan: np.ndarray) -> None:
        """Robots ``ids`` start anew: their whole history is ``scan`` (len(ids), beams)."""
        self.buffer[ids] = scan[:, None, :]

    def stack(self, ids: np.ndarray | slice = slice(None)) -> np.ndarray:
        """(N, scan_stack, beams) float32 copy: every ``scan_spacing_steps``-th scan, oldest first, newest last."""
        return self.buffer[ids, :: self.spec.scan_spacing_steps].copy()


class DriveHistory:
    """The drive part (``DRIVE_FIELDS``) of N robots' last ``steps`` proprioceptions, oldest first.

    One class for the environment and the deploy runner, like ``ScanHistory``: each period,
    ``push`` the proprioception the policy read last period before writing this period's, whose
    history columns ``write_proprio`` fills from ``flat()``. A start fills the whole history with
    the start's own drive values (the robot at rest, no command yet).
    """

    def __init__(self, num: int, steps: int) -> None:
        self.buffer = np.zeros((num, steps, len(DRIVE_FIELDS)), dtype=np.float32)
        self._columns = np.array(DRIVE_COLUMNS)

    def push(self, proprio: np.ndarray) -> None:
        """Last period's proprioception (N, proprio_dim) of every robot: its drive values become the newest."""
        self.buffer[:, :-1] = self.buffer[:, 1:]
        self.buffer[:, -1] = proprio[:, self._columns]

    def start(self, ids: np.ndarray, speed_fraction: np.ndarray, yaw_rate_fraction: np.ndarray) -> None:
        """Robots ``ids`` start anew: every entry is their odometry now (over the limits) and no command yet."""
        self.buffer[ids] = 0.0
        self.buffer[ids, :, 0] = np.asarray(speed_fraction)[:, None]
        self.buffer[ids, :, 1] = np.asarray(yaw_rate_fraction)[:, None]

    def flat(self) -> np.ndarray:
        """(N, steps * len(DRIVE_FIELDS)) view, oldest first: the proprioception's history columns."""
        return self.buffer.reshape(len(self.buffer), -1)


def normalize_scan(ranges_m: np.ndarray, range_min_m: float, range_max_m: float) -> np.ndarray:
    """Ranges (..., B) in metres -> float32 scan in [range_min / range_max, 1]; no return reads 1.

    A new array; ``ranges_m`` is left as it is.
    """
    scan = np.clip(ranges_m, range_min_m, range_max_m).astype(np.float32, copy=False)
    np.copyto(scan, np.float32(range_max_m), where=ranges_m <= 0.0)
    scan *= np.float32(1.0 / range_max_m)
    return scan


def write_proprio(
    out: np.ndarray,
    speed_mps: np.ndarray,
    yaw_rate_radps: np.ndarray,
    subgoal_distance_m: np.ndarray,
    subgoal_heading_rad: np.ndarray,
    max_linear_speed_mps: float,
    max_angular_speed_radps: float,
    last_command: np.ndarray | None = None,
    drive_history: np.ndarray | None = None,
) -> None:
    """Fill ``out`` (N, PROPRIO_DIM or more) float32 with the proprioception, ``ObservationSpec.proprio_fields``.

    Speeds are odometry (wheel encoders) divided by the robot's limits; the subgoal is the route's
    lookahead point in the robot's frame (distance in metres, heading in radians, wrapped to (-pi, pi]).
    An ``out`` with the last command's columns also needs ``last_command`` (N, 2): the [v m/s,
    w rad/s] sent last period (zeros at a start), divided by the same limits; one with the drive
    history's columns also needs ``drive_history`` (N, 4 k: ``DriveHistory.flat()``).
    """
    out[:, 0] = speed_mps / max_linear_speed_mps
    out[:, 1] = yaw_rate_radps / max_angular_speed_radps
    out[:, 2] = subgoal_distance_m
    out[:, 3] = subgoal_heading_rad
    if out.shape[1] > PROPRIO_DIM:
        if last_command is None:
            raise ValueError("this proprioception has the last command's columns: pass last_command")
        out[:, 4] = last_command[:, 0] / max_linear_speed_mps
        out[:, 5] = last_command[:, 1] / max_angular_speed_radps
    history_start = PROPRIO_DIM + len(LAST_COMMAND_FIELDS)
    if out.shape[1] > history_start:
        if drive_history is None:
            raise ValueError("this proprioception has the drive history's columns: pass drive_history")
        out[:, history_start:] = drive_history
