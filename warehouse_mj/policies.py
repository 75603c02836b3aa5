"""Policies as the evaluation, rendering and benchmark commands see them: observations in, actions out.

A policy acts for N environments at once from their observations only (what the robot senses:
lidar scans, odometry and the route's subgoal), never from ground truth. ``load_policy`` turns a
command-line POLICY into one: ``dwa`` (the classical baseline), a training checkpoint (``.pt``)
or an exported ONNX policy (``.onnx``). Torch and onnxruntime are imported only for those.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import numpy as np

from warehouse_mj.errors import UserError
from warehouse_mj.interface import NavState
from warehouse_mj.robot import RobotSpec


class Policy(Protocol):
    """What every policy provides."""

    name: str

    def reset(self, done: np.ndarray) -> None:
        """Forget the state of environments whose mask in ``done`` (N,) is true: they start anew."""

    def act(self, obs: dict[str, np.ndarray], state: NavState) -> np.ndarray:
        """(N, 2) commands [v (m/s), w (rad/s)] for observations {"scan": (N, 3, B), "proprio": (N, 4)}.

        ``state`` is the batch's state record; a policy reads only what the robot senses there
        (``ranges_m``, odometry), never ground truth (pose, clearance).
        """


def load_policy(spec: str, num_envs: int, robot: RobotSpec, control_period_s: float) -> Policy:
    """The policy a POLICY argument names; one-line UserError if it names nothing usable."""
    if spec == "dwa":
        from warehouse_mj.planners.dwa import DWAPolicy

        return DWAPolicy(robot, num_envs, control_period_s)
    path = Path(spec)
    if path.suffix not in (".pt", ".onnx"):
        raise UserError(f"policy {spec!r} is neither 'dwa' nor a .pt checkpoint nor an .onnx file")
    if not path.is_file():
        raise UserError(f"no policy file at {path}")
    if path.suffix == ".onnx":
        from training.export import OnnxPolicy

        return OnnxPolicy(path, num_envs)
    from training.checkpoint import TorchPolicy

    return TorchPolicy(path, num_envs)
