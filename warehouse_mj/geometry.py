"""Small planar geometry shared by the obstacle models (AGV track crossings, debris placement)."""

from __future__ import annotations

import numpy as np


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
