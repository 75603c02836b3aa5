"""The AGVs' control step, compiled: car-following, crossing reservations, motion along the tracks.

``AGVSim.step`` (agvs.py, whose docstring gives the rules) runs every control step. As numpy over
(envs, AGVs, zones) arrays it took about 90 array operations and a Python loop over zones, 0.18 ms
for 64 environments; here it is one loop per environment compiled by numba, with the same rules in
the same order (zones are granted in index order, ties to the lower AGV index).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def track_poses(
    arc_m: np.ndarray,
    inv_ds: np.ndarray,
    samples: np.ndarray,
    sample_offset: np.ndarray,
    path_xy: np.ndarray,
    path_tangent: np.ndarray,
    xy_out: np.ndarray,
    yaw_out: np.ndarray,
) -> None:
    """Positions (N, K, 2) and yaws (N, K) of AGVs at arc positions (N, K) in [0, length).

    Linear interpolation between a track's samples, the heading from the interpolated tangent.
    """
    num_envs, num_agvs = arc_m.shape
    for e in range(num_envs):
        for k in range(num_agvs):
            x = arc_m[e, k] * inv_ds[k]
            i = min(math.floor(x), samples[k] - 1)
            f = x - i
            flat = sample_offset[k] + i
            for c in range(2):
                xy_out[e, k, c] = path_xy[flat, c] * (1.0 - f) + path_xy[flat + 1, c] * f
            tx = path_tangent[flat, 0] * (1.0 - f) + path_tangent[flat + 1, 0] * f
            ty = path_tangent[flat, 1] * (1.0 - f) + path_tangent[flat + 1, 1] * f
            yaw_out[e, k] = math.atan2(ty, tx)


@njit(cache=True)
def _reserve(
    e: int,
    s: np.ndarray,
    to_entry: np.ndarray,
    room: np.ndarray,
    holding: np.ndarray,
    zone_owner: np.ndarray,
    zone_agvs: np.ndarray,
    zone_agv_count: np.ndarray,
    entry_m: np.ndarray,
    span_m: np.ndarray,
    track_length_m: np.ndarray,
    track_of: np.ndarray,
    request_distance_m: float,
    hold: np.ndarray,
) -> None:
    """Environment e: release zones their holders have left, then grant at most one request per zone."""
    for z in range(len(span_m)):
        span = span_m[z]
        count = zone_agv_count[z]
        any_hold = False
        for m in range(count):
            a = zone_agvs[z, m]
            hold[m] = holding[e, a] == z
            if hold[m]:
                length = track_length_m[a]
                after_entry = (s[a] - entry_m[a, z]) % length
                if after_entry >= span and after_entry < span + 0.5 * (length - span):
                    holding[e, a] = -1
                    hold[m] = False
            any_hold = any_hold or hold[m]
        owner = zone_owner[e, z] if any_hold else -1
        # Whether an AGV of a track other than the owner's asks: then the owner's track may not join.
        other_asks = False
        for m in range(count):
            a = zone_agvs[z, m]
            if not hold[m] and to_entry[a, z] <= request_distance_m and track_of[a] != owner:
                other_asks = True
        best = -1
        best_key = math.inf
        for m in range(count):
            a = zone_agvs[z, m]
            asking = not hold[m] and to_entry[a, z] <= request_distance_m
            allowed = owner == -1 or (track_of[a] == owner and not other_asks)
            if asking and room[a] and allowed and to_entry[a, z] < best_key:
                best_key = to_entry[a, z]
                best = a
        if best >= 0:
            holding[e, best] = z
            zone_owner[e, z] = track_of[best]
        else:
            zone_owner[e, z] = owner


@njit(cache=True)
def traffic_step(
    arc_m: np.ndarray,
    speed_mps: np.ndarray,
    odometer_m: np.ndarray,
    cruise_speed_mps: np.ndarray,
    holding: np.ndarray,
    zone_owner: np.ndarray,
    waiting: np.ndarray,
    xy: np.ndarray,
    yaw_rad: np.ndarray,
    previous_xy: np.ndarray,
    previous_yaw_rad: np.ndarray,
    velocity_xy: np.ndarray,
    leader: np.ndarray,
    self_leader: np.ndarray,
    track_length_m: np.ndarray,
    track_of: np.ndarray,
    involved: np.ndarray,
    entry_m: np.ndarray,
    span_m: np.ndarray,
    zone_agvs: np.ndarray,
    zone_agv_count: np.ndarray,
    inv_ds: np.ndarray,
    samples: np.ndarray,
    sample_offset: np.ndarray,
    path_xy: np.ndarray,
    path_tangent: np.ndarray,
    settings: np.ndarray,
) -> None:
    """Advance every environment's AGVs by dt, in place (see AGVSim.step for the rules).

    ``settings``: dt (s), spacing (m), stop margin (m), request distance (m), accel and decel (m/s^2).
    ``zone_agvs`` (Z, max count) lists each zone's AGVs, ``zone_agv_count`` how many.
    """
    dt, spacing, stop_margin, request_distance, accel, decel = settings
    num_envs, num_agvs = arc_m.shape
    num_zones = len(span_m)
    gap_ahead = np.empty(num_agvs)
    to_entry = np.empty((num_agvs, num_zones))
    next_zone = np.empty(num_agvs, dtype=np.intp)
    to_next = np.empty(num_agvs)
    room = np.empty(num_agvs, dtype=np.bool_)
    hold = np.empty(max(zone_agvs.shape[1], 1), dtype=np.bool_)
    b_dt = decel * dt
    for e in range(num_envs):
        s = arc_m[e]
        for k in range(num_agvs):
            length = track_length_m[k]
            # Arc distance to the AGV ahead (a track's only AGV follows itself a loop ahead).
            gap_ahead[k] = length if self_leader[k] else (s[leader[k]] - s[k]) % length
            if num_zones:
                best = 0
                best_to = math.inf
                for z in range(num_zones):
                    to_entry[k, z] = (entry_m[k, z] - s[k]) % length if involved[k, z] else math.inf
                    if to_entry[k, z] < best_to:
                        best_to = to_entry[k, z]
                        best = z
                next_zone[k] = best
                to_next[k] = to_entry[k, best]
                # Room to leave the next zone: the AGV ahead is a spacing beyond its exit.
                room[k] = gap_ahead[k] >= to_next[k] + span_m[best] + spacing
        if num_zones:
            _reserve(
                e,
                s,
                to_entry,
                room,
                holding,
                zone_owner,
                zone_agvs,
                zone_agv_count,
                entry_m,
                span_m,
                track_length_m,
                track_of,
                request_distance,
                hold,
            )
        for k in range(num_agvs):
            # Distance the AGV may still travel, and the speed from which it can stop within it.
            free = gap_ahead[k] - spacing
            if num_zones:
                blocked = holding[e, k] != next_zone[k]
                waiting[e, k] = blocked and to_next[k] <= request_distance
                if blocked:
                    free = min(free, to_next[k] - stop_margin)
            free = max(free, 0.0)
            v_stop = math.sqrt(b_dt * b_dt + 2.0 * decel * free) - b_dt
            v = max(min(min(speed_mps[e, k] + accel * dt, cruise_speed_mps[e, k]), v_stop), 0.0)
            speed_mps[e, k] = v
            odometer_m[e, k] += v * dt
            arc_m[e, k] = (s[k] + v * dt) % track_length_m[k]
            previous_xy[e, k, 0] = xy[e, k, 0]
            previous_xy[e, k, 1] = xy[e, k, 1]
            previous_yaw_rad[e, k] = yaw_rad[e, k]
    track_poses(arc_m, inv_ds, samples, sample_offset, path_xy, path_tangent, xy, yaw_rad)
    for e in range(num_envs):
        for k in range(num_agvs):
            velocity_xy[e, k, 0] = speed_mps[e, k] * math.cos(yaw_rad[e, k])
            velocity_xy[e, k, 1] = speed_mps[e, k] * math.sin(yaw_rad[e, k])
