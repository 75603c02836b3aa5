"""The people's random walk, one control step, compiled: the rules of ``PeopleSim`` (people.py).

``PeopleSim.step`` runs every control step for every person of every environment. As numpy over
(envs, people) arrays it took about 100 array operations, 0.5 ms per step for 64 environments of
7 people, nearly all of it per-call overhead; here it is one loop per environment compiled by
numba, in the same order of rules, so that the motion is the same whatever the batch size. The
random numbers are drawn by the caller (BatchRNG), so an environment's stream stays its own.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def wrap_rad(angle_rad: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, inline="always")
def _dist2(ax: float, ay: float, bx: float, by: float) -> float:
    """Squared distance between two points (m^2)."""
    dx = ax - bx
    dy = ay - by
    return dx * dx + dy * dy


@njit(cache=True, inline="always")
def cell_index(x: float, y: float, origin: np.ndarray, inv_res: float, rows: int, cols: int) -> int:
    """Flat index of the grid cell holding the world point (x, y), clipped to the grid."""
    col = min(max(math.floor((x - origin[0]) * inv_res), 0), cols - 1)
    row = min(max(math.floor((y - origin[1]) * inv_res), 0), rows - 1)
    return row * cols + col


@njit(cache=True, inline="always")
def box_distance(
    x: float, y: float, cx: float, cy: float, cos_yaw: float, sin_yaw: float, hx: float, hy: float
) -> float:
    """Signed distance (m) from the point (x, y) to a box centred at (cx, cy), rotated by yaw."""
    dx = x - cx
    dy = y - cy
    qx = abs(cos_yaw * dx + sin_yaw * dy) - hx
    qy = abs(-sin_yaw * dx + cos_yaw * dy) - hy
    ox = max(qx, 0.0)
    oy = max(qy, 0.0)
    return math.sqrt(ox * ox + oy * oy) + min(max(qx, qy), 0.0)


@njit(cache=True)
def nearest_box(
    x: float, y: float, centers: np.ndarray, cos_yaw: np.ndarray, sin_yaw: np.ndarray, half: np.ndarray
) -> tuple[int, float]:
    """(index, signed distance in m) of the box nearest to (x, y) among (D,) boxes; (0, inf) if none."""
    nearest = 0
    best = math.inf
    for d in range(len(cos_yaw)):
        dist = box_distance(x, y, centers[d, 0], centers[d, 1], cos_yaw[d], sin_yaw[d], half[d, 0], half[d, 1])
        if dist < best:
            best = dist
            nearest = d
    return nearest, best


@njit(cache=True)
def walk_step(
    xy: np.ndarray,
    previous_xy: np.ndarray,
    velocity_xy: np.ndarray,
    heading_rad: np.ndarray,
    walk_speed_mps: np.ndarray,
    speed_mps: np.ndarray,
    pause_left_s: np.ndarray,
    uniforms: np.ndarray,
    noise: np.ndarray,
    sdf_m: np.ndarray,
    away_rad: np.ndarray,
    origin_m: np.ndarray,
    inv_res: float,
    rows: int,
    cols: int,
    lo_m: np.ndarray,
    hi_m: np.ndarray,
    debris_xy: np.ndarray,
    debris_cos: np.ndarray,
    debris_sin: np.ndarray,
    debris_half: np.ndarray,
    debris_reach2: np.ndarray,
    noticed: np.ndarray,
    giving_way: np.ndarray,
    give_way_heading_rad: np.ndarray,
    give_way_speed_mps: np.ndarray,
    robot_xy: np.ndarray,
    settings: np.ndarray,
) -> None:
    """Advance every person by one step, in place (see PeopleSim.step for the rules).

    ``uniforms`` (N, P, 3): pause start, pause length, turn when blocked; ``noise`` (N, P) standard
    normals for the heading. ``noticed``, ``giving_way`` and the give-way heading and speed (N, P)
    come from ``obstacles.attention.attend_step``; ``robot_xy`` (N, 2) is the robot's centre (m).
    A person giving way walks the give-way heading and speed instead of the random walk (even
    from a pause); one who has noticed the robot never moves closer to it than the keep-off
    distance; a give-way move that is refused leaves the person standing, heading kept.
    ``settings``: dt (s), pause rate (1/s), pause duration low and high (s), heading noise per
    step (rad), lookahead (m), max turn per step (rad), min clearance (m), min separation (m),
    keep-apart reach (m), keep-off centre distance to the robot (m).
    """
    (
        dt,
        pause_rate,
        pause_lo,
        pause_hi,
        heading_noise,
        lookahead,
        max_turn,
        min_clear,
        min_sep,
        reach,
        keep_off,
    ) = settings
    keep_off2 = keep_off * keep_off
    num_envs, num_people = heading_rad.shape
    num_debris = debris_xy.shape[1]
    heading = np.empty(num_people)
    proposal = np.empty((num_people, 2))
    walking = np.empty(num_people, dtype=np.bool_)
    near_debris = np.empty(num_people, dtype=np.bool_)
    ok = np.empty(num_people, dtype=np.bool_)
    moved_ok = np.empty(num_people, dtype=np.bool_)
    pace = np.empty(num_people)
    min_sep2 = min_sep * min_sep
    reach2 = reach * reach
    for e in range(num_envs):
        for p in range(num_people):
            x = xy[e, p, 0]
            y = xy[e, p, 1]
            previous_xy[e, p, 0] = x
            previous_xy[e, p, 1] = y
            # Pauses: count down, and start new ones at pause_rate.
            if pause_left_s[e, p] <= 0.0 and uniforms[e, p, 0] < pause_rate * dt:
                pause_left_s[e, p] = pause_lo + (pause_hi - pause_lo) * uniforms[e, p, 1]
            else:
                pause_left_s[e, p] = max(pause_left_s[e, p] - dt, 0.0)
            walking[p] = pause_left_s[e, p] <= 0.0 or giving_way[e, p]

            # Heading: random walk, then steer away from an obstacle close to the lookahead point.
            h = heading_rad[e, p] + heading_noise * noise[e, p]
            if giving_way[e, p]:
                h = give_way_heading_rad[e, p]
            ax = x + lookahead * math.cos(h)
            ay = y + lookahead * math.sin(h)
            cell = cell_index(ax, ay, origin_m, inv_res, rows, cols)
            near = sdf_m[cell] < min_clear
            away = away_rad[cell]
            near_debris[p] = False
            for d in range(num_debris):
                if _dist2(x, y, debris_xy[e, d, 0], debris_xy[e, d, 1]) < debris_reach2[e, d]:
                    near_debris[p] = True
            if near_debris[p]:
                # Debris ahead: turn away from the nearest piece's centre, where it is nearer than the racks.
                nearest, d_near = nearest_box(ax, ay, debris_xy[e], debris_cos[e], debris_sin[e], debris_half[e])
                if d_near < min_clear and d_near < sdf_m[cell]:
                    near = True
                    away = math.atan2(ay - debris_xy[e, nearest, 1], ax - debris_xy[e, nearest, 0])
            if near:
                h += min(max(wrap_rad(away - h), -max_turn), max_turn)
            heading[p] = h

            # Proposed move, and the checks that refuse it.
            pace[p] = give_way_speed_mps[e, p] if giving_way[e, p] else walk_speed_mps[e, p]
            step_m = pace[p] * dt if walking[p] else 0.0
            px = x + step_m * math.cos(h)
            py = y + step_m * math.sin(h)
            proposal[p, 0] = px
            proposal[p, 1] = py
            good = walking[p] and sdf_m[cell_index(px, py, origin_m, inv_res, rows, cols)] >= min_clear
            good = good and lo_m[0] <= px <= hi_m[0] and lo_m[1] <= py <= hi_m[1]
            if good and near_debris[p]:
                good = nearest_box(px, py, debris_xy[e], debris_cos[e], debris_sin[e], debris_half[e])[1] >= min_clear
            if good and noticed[e, p]:
                # Keep off the robot: no move into the keep-off distance that brings the person closer.
                moved2 = _dist2(px, py, robot_xy[e, 0], robot_xy[e, 1])
                good = moved2 >= keep_off2 or moved2 >= _dist2(x, y, robot_xy[e, 0], robot_xy[e, 1])
            ok[p] = good

        # Keep apart: a move may not bring two people that are within reach closer than min_sep.
        # First each move against the others' current positions, then pairs of accepted moves
        # against each other (the later person of a clashing pair stays).
        for i in range(num_people):
            moved_ok[i] = ok[i]
            if not ok[i]:
                continue
            for j in range(num_people):
                if j == i:
                    continue
                now2 = _dist2(xy[e, i, 0], xy[e, i, 1], xy[e, j, 0], xy[e, j, 1])
                if now2 >= reach2:
                    continue
                moved2 = _dist2(proposal[i, 0], proposal[i, 1], xy[e, j, 0], xy[e, j, 1])
                if moved2 < min_sep2 and moved2 < now2:
                    moved_ok[i] = False
                    break
        for i in range(num_people):
            ok[i] = moved_ok[i]
            if not moved_ok[i]:
                continue
            for j in range(i):
                if not moved_ok[j]:
                    continue
                now2 = _dist2(xy[e, i, 0], xy[e, i, 1], xy[e, j, 0], xy[e, j, 1])
                if now2 >= reach2:
                    continue
                both2 = _dist2(proposal[i, 0], proposal[i, 1], proposal[j, 0], proposal[j, 1])
                if both2 < min_sep2 and both2 < now2:
                    ok[i] = False
                    break

        for p in range(num_people):
            if ok[p]:
                xy[e, p, 0] = proposal[p, 0]
                xy[e, p, 1] = proposal[p, 1]
            h = heading[p]
            if walking[p] and not ok[p] and not giving_way[e, p]:
                # A walker that could not move turns: away from the nearest obstacle, give or take 90 degrees.
                here = cell_index(xy[e, p, 0], xy[e, p, 1], origin_m, inv_res, rows, cols)
                h = away_rad[here] + (uniforms[e, p, 2] - 0.5) * math.pi
            heading_rad[e, p] = wrap_rad(h)
            speed_mps[e, p] = pace[p] if ok[p] else 0.0
            velocity_xy[e, p, 0] = (xy[e, p, 0] - previous_xy[e, p, 0]) / dt
            velocity_xy[e, p, 1] = (xy[e, p, 1] - previous_xy[e, p, 1]) / dt
