"""The deploy side: run an exported policy on a robot (or in the evaluation) without torch.

- ``spec``: ``DeploySpec`` and ``ScanDefinition``, the robot parameters an export records so that
  the observation can be rebuilt from sensor readings.
- ``laserscan``: ``LaserScan``, a robot's scan in its own beam layout, and its resampling onto a
  policy's beams.
- ``graph``: ``OnnxGraph``, an exported file on onnxruntime (imported when a file is opened).
- ``runner``: ``PolicyRunner``, called once per control period: scan, odometry, subgoal -> (v, w).
- ``onnx_policy``: ``OnnxPolicy``, an export as an evaluation ``Policy``, through the runner.

Importing this package needs numpy only: no torch, no MuJoCo, and onnxruntime only once a file
is opened.
"""

from __future__ import annotations

from warehouse_mj.deploy.graph import OnnxGraph
from warehouse_mj.deploy.laserscan import LaserScan, ScanResampler
from warehouse_mj.deploy.onnx_policy import OnnxPolicy
from warehouse_mj.deploy.runner import PolicyRunner
from warehouse_mj.deploy.spec import DeploySpec, ScanDefinition

__all__ = ["DeploySpec", "LaserScan", "OnnxGraph", "OnnxPolicy", "PolicyRunner", "ScanDefinition", "ScanResampler"]
