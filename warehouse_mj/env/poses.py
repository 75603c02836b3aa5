"""The moving obstacles' pose for every physics substep of a control period, compiled.

The rollout's controls carry each substep's mocap poses. Substep k starts at t + k dt, so its
poses interpolate linearly from the obstacles' previous control-step poses (k = 0) toward their
current ones, which the next period's k = 0 uses. As numpy this was a dozen array operations on
(envs, substeps, obstacles) arrays every control step; here it is one loop writing straight into
the controls buffer.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def fill_moving_poses(
    previous_xy: np.ndarray,
    xy: np.ndarray,
    previous_yaw_rad: np.ndarray,
    yaw_rad: np.ndarray,
    fractions: np.ndarray,
    first_mocap: int,
    first_turning: int,
    pos: np.ndarray,
    quat: np.ndarray,
) -> None:
    """Write (N, S, M) interpolated positions and (N, S, T) yaw quaternions into the controls.

    ``previous_xy`` / ``xy``: (N, M, 2) the M moving obstacles' poses (people then AGVs), written to
    mocap bodies first_mocap ... first_mocap + M - 1 of ``pos`` (N, S, nmocap, 3), x and y only.
    ``previous_yaw_rad`` / ``yaw_rad``: (N, T) the turning ones' (the AGVs'), the last T of the M;
    their quaternions go to mocap bodies from first_turning in ``quat`` (N, S, nmocap, 4). The yaw
    turns the short way round.
    """
    num_envs, num_moving = xy.shape[0], xy.shape[1]
    num_turning = yaw_rad.shape[1]
    for e in range(num_envs):
        for k in range(len(fractions)):
            f = fractions[k]
            for m in range(num_moving):
                for c in range(2):
                    start = previous_xy[e, m, c]
                    pos[e, k, first_mocap + m, c] = start + f * (xy[e, m, c] - start)
            for m in range(num_turning):
                delta = yaw_rad[e, m] - previous_yaw_rad[e, m]
                turn = math.atan2(math.sin(delta), math.cos(delta))
                half = 0.5 * (previous_yaw_rad[e, m] + f * turn)
                quat[e, k, first_turning + m, 0] = math.cos(half)
                quat[e, k, first_turning + m, 1] = 0.0
                quat[e, k, first_turning + m, 2] = 0.0
                quat[e, k, first_turning + m, 3] = math.sin(half)
