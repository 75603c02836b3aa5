"""Small planar geometry shared across the package: angle wrapping, line crossings."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize


def _wrap_angle_py(angle_rad: float) -> float:
    """Angle wrapped to (-pi, pi], the short way round."""
    return math.atan2(math.sin(angle_rad), math.cos(angle_rad))


# for compiled loops (inlined) and, as a numpy ufunc, for arrays
wrap_angle_scalar = njit(cache=True, inline="always")(_wrap_angle_py)
wrap_angle = vectorize(["float64(float64)"], cache=True)(_wrap_angle_py)


def line_parameters(
    p: np.ndarray, r: np.ndarray, q: np.ndarray, s: np.ndarray, parallel_tol: float
) -> tuple[float, float, float] | None:
    """Where the lines p + u r and q + v s meet: (u, v, r x s), or None when |r x s| < parallel_tol.

    u and v are in units of r and s, so segments [p, p + r] and [q, q + s] intersect when both lie
    in [0, 1]; the cross product r x s is returned because callers use the crossing angle too.
    """
    cross = float(r[0] * s[1] - r[1] * s[0])
    if abs(cross) < parallel_tol:
        return None
    qp0, qp1 = q[0] - p[0], q[1] - p[1]
    u = (qp0 * s[1] - qp1 * s[0]) / cross
    v = (qp0 * r[1] - qp1 * r[0]) / cross
    return float(u), float(v), cross


def yaw_of(quat_wxyz: np.ndarray) -> np.ndarray:
    """Heading (yaw, rad) of (..., 4) MuJoCo quaternions (w, x, y, z)."""
    w, x, y, z = quat_wxyz[..., 0], quat_wxyz[..., 1], quat_wxyz[..., 2], quat_wxyz[..., 3]
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def pairwise_distances_m(a_xy: np.ndarray, b_xy: np.ndarray) -> np.ndarray:
    """(A, B) distances between (A, 2) and (B, 2) points: ``np.linalg.norm``'s floats, bit for bit.

    sqrt(dx * dx + dy * dy), as numpy's norm computes it for two components, without its per-call
    overhead (resets call this on a few points thousands of times).
    """
    d = a_xy[:, None, :] - b_xy[None, :, :]
    d *= d
    return np.sqrt(d[..., 0] + d[..., 1])
