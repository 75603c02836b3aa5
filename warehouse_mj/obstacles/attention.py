"""Whether each person has noticed the robot, and how one who has gives way: one control step, compiled.

Runs before the walk (``obstacles.walk.walk_step``) every control step. Only attentive people
take part; a distracted person never notices the robot and walks as ever.

Noticing. An attentive person sees the robot when its centre is within ``perception_range_m``,
inside the person's field of view (``field_of_view_deg`` about the walking heading) and in line
of sight: the segment from the person to the robot does not cross a fixed obstacle of the layout
grid (racks, walls, stations occlude; people, AGVs and low debris do not), so a blind intersection
stays blind. The robot must stay seen for the person's reaction time (drawn per person and episode)
before the person has noticed it; losing sight restarts that count. A person who has noticed the
robot keeps it in mind for ``memory_s`` after last seeing it (they turn away to step aside, yet
remember the robot is there).

Giving way. A person who has noticed the robot predicts the robot's motion relative to their own
walk over ``give_way_horizon_s``: when the robot's disc (circumscribed radius) would pass closer
than ``comfort_distance_m`` to theirs, they give way:

* the robot moving (faster than ``moving_robot_speed_mps``): step aside, perpendicular to the
  robot's velocity, away from its path, at walking speed (a pausing person moves too);
* the robot standing: walk round it on the tangent of a circle ``comfort_distance_m`` beyond both
  discs, on the side nearer the person's heading, slowing as the gap closes (to
  ``min_speed_fraction`` of their pace at contact).

The walk then refuses any move of a person who has noticed the robot that would bring the discs
closer than ``keep_off_m`` and closer than now, so such a person stops rather than walk into the
robot; when the predicted pass is clear they resume their random walk from where they stand.
The direction rules are those of a social force (repulsion along the line between the two, a
lateral escape from the other's path; Helbing and Molnar 1995) written as geometry so that no
gains need tuning. No random numbers are drawn here: with every person distracted the people move
exactly as before attention existed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from warehouse_mj.obstacles.walk import cell_index, wrap_rad

# the settings vector of attend_step, in order
ATTENTION_SETTINGS = (
    "dt_s",
    "cos_half_fov",
    "perception_range_m",
    "memory_s",
    "contact_distance_m",  # person radius + robot circumscribed radius: centre distance at contact
    "comfort_distance_m",
    "give_way_horizon_s",
    "moving_robot_speed_mps",
    "min_speed_fraction",
    "grid_resolution_m",
)


@njit(cache=True)
def line_of_sight(
    x0: float,
    y0: float,
    x1: float,
    y1: float,
    sdf_m: np.ndarray,
    origin_m: np.ndarray,
    inv_res: float,
    rows: int,
    cols: int,
    resolution_m: float,
) -> bool:
    """Whether the segment (x0, y0)-(x1, y1) stays clear of the fixed obstacles of the layout grid.

    Sphere tracing on the signed distance field: from each point the segment is free for at
    least the distance to the nearest obstacle there, less one cell for the field's
    rasterisation, so the march never steps over a rack; a point inside an obstacle (negative
    distance) blocks the view.
    """
    dx = x1 - x0
    dy = y1 - y0
    length = math.sqrt(dx * dx + dy * dy)
    if length <= 0.0:
        return True
    ux = dx / length
    uy = dy / length
    t = 0.0
    min_step = 0.5 * resolution_m
    while t < length:
        clearance = sdf_m[cell_index(x0 + t * ux, y0 + t * uy, origin_m, inv_res, rows, cols)]
        if clearance <= 0.0:
            return False
        t += max(clearance - resolution_m, min_step)
    return True


@njit(cache=True)
def attend_step(
    xy: np.ndarray,
    heading_rad: np.ndarray,
    walk_speed_mps: np.ndarray,
    pause_left_s: np.ndarray,
    attentive: np.ndarray,
    reaction_s: np.ndarray,
    seen_s: np.ndarray,
    unseen_s: np.ndarray,
    noticed: np.ndarray,
    giving_way: np.ndarray,
    give_way_heading_rad: np.ndarray,
    give_way_speed_mps: np.ndarray,
    robot_xy: np.ndarray,
    robot_velocity_xy: np.ndarray,
    sdf_m: np.ndarray,
    origin_m: np.ndarray,
    inv_res: float,
    rows: int,
    cols: int,
    settings: np.ndarray,
) -> None:
    """Update who has noticed the robot and who gives way, in place (see the module docstring).

    Arrays are (envs, people) but for ``robot_xy`` and ``robot_velocity_xy`` (envs, 2), the
    robot's centre (m) and ground-truth velocity (m/s) at the start of the control period.
    ``settings`` follows ATTENTION_SETTINGS.
    """
    (
        dt,
        cos_half_fov,
        perception_range,
        memory,
        contact_distance,
        comfort,
        horizon,
        moving_speed,
        min_speed_fraction,
        resolution,
    ) = settings
    num_envs, num_people = heading_rad.shape
    range2 = perception_range * perception_range
    for e in range(num_envs):
        rx = robot_xy[e, 0]
        ry = robot_xy[e, 1]
        rvx = robot_velocity_xy[e, 0]
        rvy = robot_velocity_xy[e, 1]
        robot_speed = math.sqrt(rvx * rvx + rvy * rvy)
        for p in range(num_people):
            giving_way[e, p] = False
            if not attentive[e, p]:
                continue
            x = xy[e, p, 0]
            y = xy[e, p, 1]
            qx = rx - x  # the robot relative to the person
            qy = ry - y
            d2 = qx * qx + qy * qy
            h = heading_rad[e, p]
            # Seen: in range, in the field of view, in line of sight.
            seen = d2 <= range2
            if seen and d2 > 0.0:
                d = math.sqrt(d2)
                seen = (qx * math.cos(h) + qy * math.sin(h)) >= cos_half_fov * d
            if seen:
                seen = line_of_sight(x, y, rx, ry, sdf_m, origin_m, inv_res, rows, cols, resolution)
            if seen:
                seen_s[e, p] += dt
                unseen_s[e, p] = 0.0
                if seen_s[e, p] >= reaction_s[e, p] - 1e-9:
                    noticed[e, p] = True
            else:
                seen_s[e, p] = 0.0
                unseen_s[e, p] += dt
                if unseen_s[e, p] > memory + 1e-9:
                    noticed[e, p] = False
            if not noticed[e, p]:
                continue

            # Predicted pass: the robot's motion relative to the person's intended walk.
            walking = pause_left_s[e, p] <= 0.0
            pace = walk_speed_mps[e, p]
            own = pace if walking else 0.0
            vx = rvx - own * math.cos(h)
            vy = rvy - own * math.sin(h)
            vv = vx * vx + vy * vy
            t_closest = 0.0
            if vv > 1e-12:
                t_closest = min(max(-(qx * vx + qy * vy) / vv, 0.0), horizon)
            if qx * vx + qy * vy >= 0.0:
                continue  # the gap is not closing: nothing to give way to
            mx = qx + vx * t_closest
            my = qy + vy * t_closest
            pass_gap = math.sqrt(mx * mx + my * my) - contact_distance
            if pass_gap >= comfort:
                continue
            giving_way[e, p] = True
            d = math.sqrt(d2)
            gap = d - contact_distance
            if robot_speed > moving_speed:
                # Step aside: perpendicular to the robot's velocity, on the person's side of its path.
                nx = -rvy / robot_speed
                ny = rvx / robot_speed
                if nx * (-qx) + ny * (-qy) < 0.0:
                    nx = -nx
                    ny = -ny
                give_way_heading_rad[e, p] = math.atan2(ny, nx)
                give_way_speed_mps[e, p] = pace
            else:
                # Walk round a standing robot on the tangent of the comfort circle nearer the heading.
                bearing = math.atan2(qy, qx)
                half_angle = math.asin(min(1.0, (contact_distance + comfort) / max(d, 1e-9)))
                left = bearing + half_angle
                right = bearing - half_angle
                if abs(wrap_rad(left - h)) <= abs(wrap_rad(right - h)):
                    give_way_heading_rad[e, p] = wrap_rad(left)
                else:
                    give_way_heading_rad[e, p] = wrap_rad(right)
                fraction = min(max(gap / (2.0 * comfort), min_speed_fraction), 1.0)
                give_way_speed_mps[e, p] = pace * fraction
