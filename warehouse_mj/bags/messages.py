"""ROS 2 message values built from plain numbers, with ``rosbags``' ROS 2 Humble definitions.

Small constructors for the handful of types the episode bags carry, so that the bag writer reads
as a list of topics rather than a page of nested constructor calls. Imported only by the bag
writer and the replay (``rosbags`` is loaded with it).
"""

from __future__ import annotations

import math

import numpy as np
from rosbags.typesys import Stores, get_typestore

TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)
_T = TYPESTORE.types

LASER_SCAN = "sensor_msgs/msg/LaserScan"
ODOMETRY = "nav_msgs/msg/Odometry"
TWIST = "geometry_msgs/msg/Twist"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
MARKER_ARRAY = "visualization_msgs/msg/MarkerArray"
PATH = "nav_msgs/msg/Path"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
POINT_STAMPED = "geometry_msgs/msg/PointStamped"
STRING = "std_msgs/msg/String"

CYLINDER = 3  # visualization_msgs/Marker types and actions
CUBE = 1
ADD = 0
DELETE_ALL = 3


def stamp(time_s: float):
    """builtin_interfaces/Time of a simulation time in seconds."""
    nanoseconds = round(time_s * 1e9)
    return _T["builtin_interfaces/msg/Time"](sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def header(time_s: float, frame_id: str):
    """std_msgs/Header."""
    return _T["std_msgs/msg/Header"](stamp=stamp(time_s), frame_id=frame_id)


def vector3(x: float = 0.0, y: float = 0.0, z: float = 0.0):
    """geometry_msgs/Vector3."""
    return _T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))


def yaw_quaternion(yaw_rad: float):
    """geometry_msgs/Quaternion of a rotation about +z."""
    return _T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(0.5 * yaw_rad), w=math.cos(0.5 * yaw_rad))


def pose(x: float, y: float, yaw_rad: float, z: float = 0.0):
    """geometry_msgs/Pose on the floor plane."""
    point = _T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z))
    return _T["geometry_msgs/msg/Pose"](position=point, orientation=yaw_quaternion(yaw_rad))


def twist(v_mps: float, w_radps: float):
    """geometry_msgs/Twist of a planar command or velocity."""
    return _T[TWIST](linear=vector3(v_mps), angular=vector3(0.0, 0.0, w_radps))


def laser_scan(time_s, frame_id, ranges_m, angle_min_rad, angle_increment_rad, range_min_m, range_max_m, period_s):
    """sensor_msgs/LaserScan with float32 ranges; no intensities."""
    ranges = np.asarray(ranges_m, dtype=np.float32)
    return _T[LASER_SCAN](
        header=header(time_s, frame_id),
        angle_min=float(angle_min_rad),
        angle_max=float(angle_min_rad + (len(ranges) - 1) * angle_increment_rad),
        angle_increment=float(angle_increment_rad),
        time_increment=0.0,
        scan_time=float(period_s),
        range_min=float(range_min_m),
        range_max=float(range_max_m),
        ranges=ranges,
        intensities=np.zeros(0, dtype=np.float32),
    )


def odometry(time_s, x, y, yaw_rad, v_mps, w_radps, frame_id="odom", child_frame_id="base_link"):
    """nav_msgs/Odometry: the pose in ``frame_id``, the twist in ``child_frame_id``; no covariance."""
    with_cov = _T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(x, y, yaw_rad), covariance=np.zeros(36))
    twist_cov = _T["geometry_msgs/msg/TwistWithCovariance"](twist=twist(v_mps, w_radps), covariance=np.zeros(36))
    return _T[ODOMETRY](header=header(time_s, frame_id), child_frame_id=child_frame_id, pose=with_cov, twist=twist_cov)


def transform(time_s, parent, child, x, y, yaw_rad, z=0.0):
    """geometry_msgs/TransformStamped."""
    value = _T["geometry_msgs/msg/Transform"](translation=vector3(x, y, z), rotation=yaw_quaternion(yaw_rad))
    return _T["geometry_msgs/msg/TransformStamped"](
        header=header(time_s, parent), child_frame_id=child, transform=value
    )


def tf_message(transforms: list):
    """tf2_msgs/TFMessage."""
    return _T[TF_MESSAGE](transforms=transforms)


def marker(time_s, frame_id, namespace, marker_id, shape, x, y, yaw_rad, size_m, rgba, action=ADD):
    """visualization_msgs/Marker: a cylinder or cube standing on the floor."""
    color = _T["std_msgs/msg/ColorRGBA"](r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
    return _T["visualization_msgs/msg/Marker"](
        header=header(time_s, frame_id),
        ns=namespace,
        id=int(marker_id),
        type=shape,
        action=action,
        pose=pose(x, y, yaw_rad, z=0.5 * size_m[2]),
        scale=vector3(*size_m),
        color=color,
        lifetime=_T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
        frame_locked=False,
        points=[],
        colors=[],
        texture_resource="",
        texture=_T["sensor_msgs/msg/CompressedImage"](
            header=header(time_s, frame_id), format="", data=np.zeros(0, dtype=np.uint8)
        ),
        uv_coordinates=[],
        text="",
        mesh_resource="",
        mesh_file=_T["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, dtype=np.uint8)),
        mesh_use_embedded_materials=False,
    )


def marker_array(markers: list):
    """visualization_msgs/MarkerArray."""
    return _T[MARKER_ARRAY](markers=markers)


def path(time_s, frame_id, xy_m):
    """nav_msgs/Path through the (K, 2) points, each heading towards the next."""
    points = np.asarray(xy_m, dtype=np.float64)
    poses = []
    for k, (x, y) in enumerate(points):
        nxt = points[min(k + 1, len(points) - 1)]
        yaw = math.atan2(nxt[1] - y, nxt[0] - x) if k + 1 < len(points) else 0.0
        poses.append(_T[POSE_STAMPED](header=header(time_s, frame_id), pose=pose(x, y, yaw)))
    return _T[PATH](header=header(time_s, frame_id), poses=poses)


def pose_stamped(time_s, frame_id, x, y, yaw_rad=0.0):
    """geometry_msgs/PoseStamped."""
    return _T[POSE_STAMPED](header=header(time_s, frame_id), pose=pose(x, y, yaw_rad))


def point_stamped(time_s, frame_id, x, y):
    """geometry_msgs/PointStamped."""
    return _T[POINT_STAMPED](header=header(time_s, frame_id), point=_T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0))


def string(text: str):
    """std_msgs/String."""
    return _T[STRING](data=text)
