"""An ``EpisodeLog`` as a ROS 2 bag (MCAP storage) that Foxglove, rviz and ``ros2 bag`` read.

Topics (``TOPICS``), stamped in simulation time (the episode starts at t = 0, so tools show
1970-01-01 00:00:00 plus the episode time), at the control rate:

- ``/scan`` (sensor_msgs/LaserScan, frame ``laser``): the lidar as the policy received it (noise,
  dropout and latency included), valid readings clipped to [range_min, range_max] as the policy's
  normalisation clips them, no return as +inf (REP 117);
- ``/odom`` (nav_msgs/Odometry, ``odom`` -> ``base_link``): the ground-truth pose, and as twist
  the wheel odometry the policy read (forward speed, yaw rate);
- ``/cmd_vel`` (geometry_msgs/Twist): the command the policy gave on that step's observation;
- ``/tf`` (odom -> base_link) and ``/tf_static`` (base_link -> laser, the MJCF's lidar mount);
- ``/subgoal`` (geometry_msgs/PointStamped, frame ``base_link``): the route's subgoal the policy read;
- ``/obstacles`` (visualization_msgs/MarkerArray, frame ``odom``): people (orange cylinders), AGVs
  (blue boxes), debris (brown boxes), posed where their simulations had them;
- ``/route`` (nav_msgs/Path) and ``/goal`` (geometry_msgs/PoseStamped), once at t = 0;
- ``/warehouse_mj/events`` (std_msgs/String, one JSON object each, ``EVENTS_TOPIC``): ``near_miss``
  when the episode's near-miss count rises (time_s, clearance_m, count), ``collision`` (the
  episode summary's collision record), and ``end`` (outcome, time_s, near_misses, min_clearance_m).

The world frame is ``odom``: in simulation odometry does not drift, so map = odom. The bag is a
rosbag2 folder (``metadata.yaml`` and one ``.mcap``), written in a temporary folder beside the
target and renamed into place, so an interrupted write leaves no half bag.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from warehouse_mj.bags import messages as msg
from warehouse_mj.bags.episode_log import EpisodeLog
from warehouse_mj.errors import UserError
from warehouse_mj.fileio import staged_folder
from warehouse_mj.robot import RobotSpec

ODOM_FRAME, BASE_FRAME, LASER_FRAME = "odom", "base_link", "laser"
EVENTS_TOPIC = "/warehouse_mj/events"
TOPICS = {
    "/scan": msg.LASER_SCAN,
    "/odom": msg.ODOMETRY,
    "/cmd_vel": msg.TWIST,
    "/tf": msg.TF_MESSAGE,
    "/tf_static": msg.TF_MESSAGE,
    "/subgoal": msg.POINT_STAMPED,
    "/obstacles": msg.MARKER_ARRAY,
    "/route": msg.PATH,
    "/goal": msg.POSE_STAMPED,
    EVENTS_TOPIC: msg.STRING,
}
COLOURS = {"person": (1.0, 0.55, 0.1, 0.9), "agv": (0.15, 0.45, 0.95, 0.9), "debris": (0.55, 0.35, 0.2, 0.9)}
BAG_VERSION = 8  # rosbag2 metadata version: read by rosbags, Foxglove (the .mcap) and ros2 bag of Iron on


def bag_ranges(ranges_m: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """The policy's ranges as a LaserScan carries them: clipped like the policy's scan, no return +inf."""
    ranges = np.clip(np.asarray(ranges_m, dtype=np.float32), robot.lidar_range_min_m, robot.lidar_range_max_m)
    ranges[np.asarray(ranges_m) <= 0.0] = np.inf
    return ranges


def _obstacle_markers(log: EpisodeLog, k: int, time_s: float) -> list:
    truth = log.obstacles[k]
    markers = [msg.marker(time_s, ODOM_FRAME, "", 0, msg.CUBE, 0, 0, 0, (1, 1, 1), (0, 0, 0, 0), msg.DELETE_ALL)]
    for index, obstacle_id in enumerate(truth.ids):
        shape = log.shapes[obstacle_id]
        x, y = truth.xy_m[index]
        kind = msg.CYLINDER if shape.shape == "cylinder" else msg.CUBE
        markers.append(
            msg.marker(
                time_s,
                ODOM_FRAME,
                shape.kind,
                index,
                kind,
                x,
                y,
                truth.yaw_rad[index],
                shape.size_m,
                COLOURS[shape.kind],
            )
        )
    return markers


def _events(log: EpisodeLog, k: int, time_s: float) -> list[dict]:
    events = []
    if k > 0 and log.near_misses[k] > log.near_misses[k - 1]:
        events.append(
            {"event": "near_miss", "time_s": time_s, "clearance_m": log.clearance_m[k], "count": log.near_misses[k]}
        )
    if log.summary is not None and k == len(log.xy_m) - 1:
        summary = log.summary
        if summary.get("collision"):
            events.append({"event": "collision", "time_s": time_s, **summary["collision"]})
        events.append(
            {
                "event": "end",
                "time_s": time_s,
                "outcome": summary["outcome"],
                "near_misses": summary["near_misses"],
                "min_clearance_m": summary["min_clearance_m"],
            }
        )
    return events


def write_episode_bag(log: EpisodeLog, out: Path, robot: RobotSpec) -> Path:
    """Write ``log`` as the rosbag2 folder ``out`` (MCAP storage); return the path of its ``.mcap`` file."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    out = Path(out)
    if out.exists():
        raise UserError(f"{out} already exists: a bag is a new folder")
    try:
        with (
            staged_folder(out) as target,
            Writer(target, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as writer,
        ):
            conns = {
                topic: writer.add_connection(topic, kind, typestore=msg.TYPESTORE) for topic, kind in TOPICS.items()
            }

            def write(topic: str, time_s: float, value) -> None:
                data = msg.TYPESTORE.serialize_cdr(value, TOPICS[topic])
                writer.write(conns[topic], round(time_s * 1e9), data)

            mount = msg.transform(0.0, BASE_FRAME, LASER_FRAME, robot.lidar_x_m, 0.0, 0.0, robot.lidar_height_m)
            write("/tf_static", 0.0, msg.tf_message([mount]))
            write("/route", 0.0, msg.path(0.0, ODOM_FRAME, log.route_m))
            write("/goal", 0.0, msg.pose_stamped(0.0, ODOM_FRAME, *log.goal_xy_m))
            for k in range(len(log.xy_m)):
                t = log.time_s(k)
                x, y = log.xy_m[k]
                yaw = log.yaw_rad[k]
                write("/tf", t, msg.tf_message([msg.transform(t, ODOM_FRAME, BASE_FRAME, x, y, yaw)]))
                write("/odom", t, msg.odometry(t, x, y, yaw, log.speed_mps[k], log.yaw_rate_radps[k]))
                scan = msg.laser_scan(
                    t,
                    LASER_FRAME,
                    bag_ranges(log.ranges_m[k], robot),
                    robot.lidar_angle_min_rad,
                    robot.lidar_angle_increment_rad,
                    robot.lidar_range_min_m,
                    robot.lidar_range_max_m,
                    log.control_period_s,
                )
                write("/scan", t, scan)
                distance, heading = log.subgoal_distance_m[k], log.subgoal_heading_rad[k]
                subgoal = msg.point_stamped(t, BASE_FRAME, distance * math.cos(heading), distance * math.sin(heading))
                write("/subgoal", t, subgoal)
                write("/obstacles", t, msg.marker_array(_obstacle_markers(log, k, t)))
                if k < log.steps:
                    write("/cmd_vel", t, msg.twist(*log.commands[k]))
                for event in _events(log, k, t):
                    write(EVENTS_TOPIC, t, msg.string(json.dumps(event, sort_keys=True)))
    except OSError as exc:
        raise UserError(f"cannot write the bag {out}: {exc.strerror or exc}") from None
    return next(out.glob("*.mcap"))
