"""The policy's observation, defined once: what the environment builds and the robot's runner rebuilds.

Table 1 of the paper: the last ``SCAN_STACK`` lidar scans, oldest first, and ``PROPRIO_DIM``
proprioceptive values. The simulation (``warehouse_mj.env``) and the torch-free deploy runner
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

import numpy as np

SCAN_STACK = 3  # the policy sees the last 3 scans (the paper's temporal stack)
PROPRIO_DIM = 4  # v / v_max, w / w_max, subgoal distance (m), subgoal heading (rad)
PROPRIO_FIELDS = ("speed_fraction", "yaw_rate_fraction", "subgoal_distance_m", "subgoal_heading_rad")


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
) -> None:
    """Fill ``out`` (N, PROPRIO_DIM) float32 with the proprioception in PROPRIO_FIELDS order.

    Speeds are odometry (wheel encoders) divided by the robot's limits; the subgoal is the route's
    lookahead point in the robot's frame (distance in metres, heading in radians, wrapped to (-pi, pi]).
    """
    out[:, 0] = speed_mps / max_linear_speed_mps
    out[:, 1] = yaw_rate_radps / max_angular_speed_radps
    out[:, 2] = subgoal_distance_m
    out[:, 3] = subgoal_heading_rad
