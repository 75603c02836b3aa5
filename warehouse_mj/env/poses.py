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

from warehouse_mj.geometry import wrap_angle_scalar


@njit(cache=True, inline="always")
def _fill_positions(
    previous_xy: np.ndarray, xy: np.ndarray, e: int, k: int, f: float, first_mocap: int, pos: np.ndarray
) -> None:
    """Environment e, substep k at fraction f of the period: positions of one group of obstacles."""
    for m in range(xy.shape[1]):
        for c in range(2):
            start = previous_xy[e, m, c]
            pos[e, k, first_mocap + m, c] = start + f * (xy[e, m, c] - start)


@njit(cache=True)
def fill_moving_poses(
    people_previous_xy: np.ndarray,
    people_xy: np.ndarray,
    agv_previous_xy: np.ndarray,
    agv_xy: np.ndarray,
    agv_previous_yaw_rad: np.ndarray,
    agv_yaw_rad: np.ndarray,
    fractions: np.ndarray,
    first_person: int,
    first_agv: int,
    pos: np.ndarray,
    quat: np.ndarray,
) -> None:
    """Write (N, S, ...) interpolated obstacle poses into the rollout controls.

    People (N, P, 2) go to mocap bodies first_person ..., AGVs (N, A, 2) and their yaws (N, A) to
    first_agv ...; ``pos`` is (N, S, nmocap, 3) (x and y written), ``quat`` (N, S, nmocap, 4). An
    AGV's yaw turns the short way round.
    """
    num_envs, num_agvs = agv_yaw_rad.shape
    for e in range(num_envs):
        for k in range(len(fractions)):
            f = fractions[k]
            _fill_positions(people_previous_xy, people_xy, e, k, f, first_person, pos)
            _fill_positions(agv_previous_xy, agv_xy, e, k, f, first_agv, pos)
            for m in range(num_agvs):
                turn = wrap_angle_scalar(agv_yaw_rad[e, m] - agv_previous_yaw_rad[e, m])
                half = 0.5 * (agv_previous_yaw_rad[e, m] + f * turn)
                quat[e, k, first_agv + m, 0] = math.cos(half)
                quat[e, k, first_agv + m, 1] = 0.0
                quat[e, k, first_agv + m, 2] = 0.0
                quat[e, k, first_agv + m, 3] = math.sin(half)
