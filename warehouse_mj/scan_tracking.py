"""The near-miss monitor's per-scan work, compiled: nearest obstacle, its cluster and its velocity.

``NearMissMonitor.update`` (warehouse_mj/nearmiss.py, which documents the method step by step)
runs every control step for every robot. Written as numpy over (robots, beams) arrays it took
about 150 array operations per step, 0.76 ms for 64 robots on one core, most of it per-call
overhead on small arrays: a quarter of the whole per-step Python. Here it is one loop per robot
compiled by numba, with the same steps in the same order: 0.21 ms for 64 robots (0.25 ms for the
whole ``update``), most of it the (1) pass over all 360 beams and the two matching passes.

Only the scan geometry lives here. The formulas applied to its results (MSD, TTC, the penalty)
stay numpy functions in nearmiss.py, where users and tests call them directly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize

# Stand-in range for invalid beams: far beyond any gate or clearance of interest, and finite, so
# that arithmetic on it stays free of NaN.
FAR_M = 1.0e9


@njit(cache=True, inline="always")
def _clearance_sq(x: float, y: float, half_x_m: float, half_y_m: float) -> float:
    """Squared footprint clearance of (x, y) (m^2): the nearest-beam search needs no square root."""
    dx = max(abs(x) - half_x_m, 0.0)
    dy = max(abs(y) - half_y_m, 0.0)
    return dx * dx + dy * dy


def _clearance_py(x: float, y: float, half_x_m: float, half_y_m: float) -> float:
    """Distance from the footprint rectangle (robot frame, centred) to the point (x, y); 0 inside.

    Surface to surface, as CrowdNav measures it: the clearance a safety engineer means by distance.
    """
    return math.sqrt(_clearance_sq(x, y, half_x_m, half_y_m))


def _valid_range_py(range_m: float, range_min_m: float, range_max_m: float) -> bool:
    """Whether a beam saw something: > 0 (MuJoCo's -1 is no return) and within the lidar's range.

    NaN fails every comparison and +inf the upper bound, so no finiteness test is needed; written
    with & so that the nearest-beam loop stays branch-free.
    """
    return (range_m > 0.0) & (range_m >= range_min_m) & (range_m <= range_max_m)


# each for compiled loops (inlined) and, as numpy ufuncs, for nearmiss's array functions
_clearance = njit(cache=True, inline="always")(_clearance_py)
_valid_range = njit(cache=True, inline="always")(_valid_range_py)
footprint_clearance = vectorize(["float64(float64, float64, float64, float64)"], cache=True)(_clearance_py)
valid_ranges = vectorize(["boolean(float64, float64, float64)"], cache=True)(_valid_range_py)


@njit(cache=True, inline="always")
def _norm(x: float, y: float) -> float:
    """Length of (x, y). Not math.hypot: its overflow guard costs more than the rest of a loop body."""
    return math.sqrt(x * x + y * y)


@njit(cache=True, inline="always")
def _outside(position: int, num_beams: int, wraps: bool) -> bool:
    """Whether a window position lies beyond the edges of a scan that does not close the circle."""
    return not wraps and (position < 0 or position >= num_beams)


@njit(cache=True, inline="always")
def _beam(position: int, num_beams: int, wraps: bool) -> int:
    """Beam index of a window position: wrapped on a full-circle scanner, clamped otherwise."""
    if wraps:
        return position % num_beams
    return min(max(position, 0), num_beams - 1)


@njit(cache=True)
def _surface_spacing(x: np.ndarray, y: np.ndarray, cap_m: float, out: np.ndarray) -> None:
    """Length of surface each point of a window of adjacent beams stands for, into ``out``.

    That is the smaller of the gaps to its two neighbours, capped at ``cap_m`` (the smaller, so that
    the last point of an object, next to a jump to the background, is not weighted by the jump).
    Weighting a patch mean by it turns a mean over beams into a mean over surface: beams sample a
    wall densely abeam and sparsely ahead, and once the robot moves the two scans' samples are
    dense in different places, so an unweighted mean of a static wall would drift along it and
    read as a phantom tangential speed.
    """
    n = len(x)
    previous_gap = 0.0
    for k in range(n - 1):
        gap = min(_norm(x[k + 1] - x[k], y[k + 1] - y[k]), cap_m)
        out[k] = gap if k == 0 else min(previous_gap, gap)
        previous_gap = gap
    out[n - 1] = previous_gap


@njit(cache=True)
def _match(
    qx: np.ndarray,
    qy: np.ndarray,
    q_clear: np.ndarray,
    q_spacing: np.ndarray,
    in_cone: np.ndarray,
    centre_x: float,
    centre_y: float,
    gate_m: float,
    gate_taper: float,
    patch_band_m: float,
    disc: np.ndarray,
) -> tuple[float, float, bool]:
    """Closest patch of the previous points in the cone and the gate disc around a centre.

    Returns its surface- and disc-weighted mean, and whether any point was selected at all.
    """
    found = False
    clear_min = 0.0
    for k in range(len(qx)):
        d = (gate_m - _norm(qx[k] - centre_x, qy[k] - centre_y)) / (gate_taper * gate_m)
        d = min(max(d, 0.0), 1.0)
        if d <= 0.0 or not in_cone[k]:
            d = 0.0
        elif not found or q_clear[k] < clear_min:
            clear_min = q_clear[k]
            found = True
        disc[k] = d
    weight_sum = sum_x = sum_y = 0.0
    base = 1.0 + (clear_min if found else 0.0) / patch_band_m
    for k in range(len(qx)):
        if disc[k] > 0.0:
            weight = max(base - q_clear[k] / patch_band_m, 0.0) * q_spacing[k] * disc[k]
            weight_sum += weight
            sum_x += weight * qx[k]
            sum_y += weight * qy[k]
    weight_sum = max(weight_sum, 1e-12)
    return sum_x / weight_sum, sum_y / weight_sum, found


@njit(cache=True)
def track_nearest(
    ranges_m: np.ndarray,
    speed_mps: np.ndarray,
    yaw_rate_radps: np.ndarray,
    has_prev: np.ndarray,
    prev_x: np.ndarray,
    prev_y: np.ndarray,
    cur_x: np.ndarray,
    cur_y: np.ndarray,
    beam_cos: np.ndarray,
    beam_sin: np.ndarray,
    geometry: np.ndarray,
    settings: np.ndarray,
    wraps: bool,
    half_width: int,
    prev_half_width: int,
    clearance_m: np.ndarray,
    nearest_beam: np.ndarray,
    velocity_x: np.ndarray,
    velocity_y: np.ndarray,
    obstacle_closing_mps: np.ndarray,
    closing_mps: np.ndarray,
) -> None:
    """One scan per robot: steps (1) to (5) of ``NearMissMonitor``, results into the output arrays.

    ``geometry``: lidar x in the robot frame (m), footprint half length and half width (m), range
    min and max (m), beam increment (rad), cosine of the cone's half angle. ``settings``: scan period
    dt (s), fastest followed obstacle (m/s), cluster gap (m), patch band (m), gate slack (m), gate
    taper, closing-speed deadband (m/s). This scan's points (robot frame) go into cur_x / cur_y, the
    caller's next prev_x / prev_y. An unseen robot gets clearance inf and nearest beam -1.
    """
    lidar_x, half_x, half_y, range_min, range_max, increment, cone_cos = geometry
    dt, max_obstacle_speed, cluster_gap, band, gate_slack, gate_taper, deadband = settings
    num_envs, num_beams = ranges_m.shape
    width = 2 * half_width + 1
    prev_width = 2 * prev_half_width + 1
    scan_r = np.empty(num_beams)
    clearance_sq = np.empty(num_beams)
    win_r = np.empty(width)
    win_x = np.empty(width)
    win_y = np.empty(width)
    in_cluster = np.empty(width, dtype=np.bool_)
    spacing = np.empty(width)
    qx = np.empty(prev_width)
    qy = np.empty(prev_width)
    q_clear = np.empty(prev_width)
    q_spacing = np.empty(prev_width)
    in_cone = np.empty(prev_width, dtype=np.bool_)
    disc = np.empty(prev_width)
    for i in range(num_envs):
        v = speed_mps[i]
        w = yaw_rate_radps[i]
        # (1) points and clearance; invalid beams sit far away.
        # (branch-free so that the compiler vectorizes it: this loop is most of the work)
        for b in range(num_beams):
            r = float(ranges_m[i, b])
            r = r if _valid_range(r, range_min, range_max) else FAR_M
            scan_r[b] = r
            x = r * beam_cos[b] + lidar_x
            y = r * beam_sin[b]
            cur_x[i, b] = x
            cur_y[i, b] = y
            clearance_sq[b] = _clearance_sq(x, y, half_x, half_y)
        nearest = int(np.argmin(clearance_sq))

        # (2) the cluster around the nearest beam, within the gate, and its closest patch.
        for k in range(width):
            position = nearest + k - half_width
            b = _beam(position, num_beams, wraps)
            win_r[k] = FAR_M if _outside(position, num_beams, wraps) else scan_r[b]
            win_x[k] = cur_x[i, b]
            win_y[k] = cur_y[i, b]
        star_x = win_x[half_width]
        star_y = win_y[half_width]
        clear_min = _clearance(star_x, star_y, half_x, half_y)
        seen = win_r[half_width] < 0.5 * FAR_M
        gate = (max_obstacle_speed + abs(v)) * dt + gate_slack
        in_cluster[half_width] = True
        linked = True
        for k in range(half_width, width - 1):
            linked = linked and abs(win_r[k + 1] - win_r[k]) < cluster_gap
            in_cluster[k + 1] = linked
        linked = True
        for k in range(half_width - 1, -1, -1):
            linked = linked and abs(win_r[k + 1] - win_r[k]) < cluster_gap
            in_cluster[k] = linked
        _surface_spacing(win_x, win_y, cluster_gap, spacing)
        weight_sum = sum_x = sum_y = 0.0
        for k in range(width):
            if not in_cluster[k]:
                continue
            weight = max(1.0 - (_clearance(win_x[k], win_y[k], half_x, half_y) - clear_min) / band, 0.0)
            distance = _norm(win_x[k] - star_x, win_y[k] - star_y)
            weight *= min(max((gate - distance) / (gate_taper * gate), 0.0), 1.0) * spacing[k]
            weight_sum += weight
            sum_x += weight * win_x[k]
            sum_y += weight * win_y[k]
        weight_sum = max(weight_sum, 1e-12)
        rep_x = sum_x / weight_sum
        rep_y = sum_y / weight_sum

        # (3) previous points in the current robot frame, from a window of beams around where
        # p*'s direction was one scan ago (the yaw turns beam indices; parallax is the margin).
        dtheta = w * dt
        shift = int(np.rint(dtheta / increment))
        if wraps:
            shift %= num_beams
        else:
            shift = min(max(shift, -num_beams), num_beams)
        cos_d = math.cos(dtheta)
        sin_d = math.sin(dtheta)
        step_x = v * dt * math.cos(0.5 * dtheta)
        step_y = v * dt * math.sin(0.5 * dtheta)
        ray_x = star_x - lidar_x
        ray_y = star_y
        ray_norm = max(_norm(ray_x, ray_y), 1e-6)
        ray_x /= ray_norm
        ray_y /= ray_norm
        for k in range(prev_width):
            position = nearest + shift + k - prev_half_width
            b = _beam(position, num_beams, wraps)
            px = (FAR_M if _outside(position, num_beams, wraps) else prev_x[i, b]) - step_x
            py = prev_y[i, b] - step_y
            x = cos_d * px + sin_d * py
            y = cos_d * py - sin_d * px
            qx[k] = x
            qy[k] = y
            lx = x - lidar_x
            in_cone[k] = lx * ray_x + y * ray_y >= _norm(lx, y) * cone_cos
            q_clear[k] = _clearance(x, y, half_x, half_y)
        _surface_spacing(qx, qy, cluster_gap, q_spacing)

        # (4) the same obstacle one scan ago, then once more with the disc moved by the
        # displacement found, so that the disc cuts the obstacle at the same place in both scans.
        match_x, match_y, found = _match(
            qx, qy, q_clear, q_spacing, in_cone, star_x, star_y, gate, gate_taper, band, disc
        )
        matched = seen and has_prev[i] and found
        if matched:
            match_x, match_y, found = _match(
                qx,
                qy,
                q_clear,
                q_spacing,
                in_cone,
                star_x - (rep_x - match_x),
                star_y - (rep_y - match_y),
                gate,
                gate_taper,
                band,
                disc,
            )
            matched = found

        # (5) obstacle velocity, its radial part, and the robot's own closing speed.
        vel_x = (rep_x - match_x) / dt if matched else 0.0
        vel_y = (rep_y - match_y) / dt if matched else 0.0
        foot_x = min(max(rep_x, -half_x), half_x)
        foot_y = min(max(rep_y, -half_y), half_y)
        ux = rep_x - foot_x
        uy = rep_y - foot_y
        if _norm(ux, uy) < 1e-9:  # tracked point inside the footprint: direction from the centre
            ux = rep_x
            uy = rep_y
        norm = _norm(ux, uy)
        if norm > 1e-12:
            ux /= norm
            uy /= norm
        else:
            ux = 1.0
            uy = 0.0
        obstacle_closing = -(vel_x * ux + vel_y * uy)
        if not seen or obstacle_closing < deadband:
            obstacle_closing = 0.0
        closing = obstacle_closing + max((v - w * foot_y) * ux + (w * foot_x) * uy, 0.0)
        if not seen or closing < deadband:
            closing = 0.0
        clearance_m[i] = clear_min if seen else math.inf
        nearest_beam[i] = nearest if seen else -1
        velocity_x[i] = vel_x
        velocity_y[i] = vel_y
        obstacle_closing_mps[i] = obstacle_closing
        closing_mps[i] = closing
