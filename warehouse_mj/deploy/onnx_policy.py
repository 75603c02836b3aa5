"""An exported ONNX policy as the evaluation sees it, driven through the robot's runner.

The evaluation could feed the environment's observation straight to the graph; instead
``OnnxPolicy`` hands the ``PolicyRunner`` what a robot would: the latest lidar ranges as the
policy received them, wheel odometry and the route's subgoal. The runner rebuilds the scan stack
and the proprioception itself, so every evaluated episode exercises the code that runs on the
robot (a test shows the two paths give bit-identical actions).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from warehouse_mj.deploy.runner import PolicyRunner

if TYPE_CHECKING:
    from warehouse_mj.interface import NavState


class OnnxPolicy:
    """An ``export_onnx`` file as an evaluation ``Policy`` for ``num_envs`` environments."""

    def __init__(self, path: str | Path, num_envs: int, threads: int = 1) -> None:
        path = Path(path)
        self.runner = PolicyRunner.from_file(path, num_envs, threads)
        self.graph = self.runner.graph
        self.name = path.stem
        self.num_envs = num_envs

    def reset(self, done: np.ndarray) -> None:
        """Environments whose mask is true start anew: their next scan fills the runner's stack."""
        self.runner.reset(done)

    def act(self, obs: Mapping[str, np.ndarray], state: NavState) -> np.ndarray:
        """(N, 2) float64 commands from the sensor side only: ranges, odometry and the subgoal."""
        subgoal = np.asarray(obs["proprio"])[:, 2:4]  # distance (m), heading (rad) in the robot frame
        return self.runner.act(
            state.ranges_m,
            speed_mps=state.speed_mps,
            yaw_rate_radps=state.yaw_rate_radps,
            subgoal_distance_m=subgoal[:, 0],
            subgoal_heading_rad=subgoal[:, 1],
        )
