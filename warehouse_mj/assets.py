"""Where the MJCF assets live and what their elements are called.

One module holds these names so that no file scatters string literals of the models' parts.
"""

from __future__ import annotations

from pathlib import Path

ASSETS_DIR = Path(__file__).resolve().parent.parent / "assets"
DIFFBOT_DIR = ASSETS_DIR / "robots" / "diffbot"
DIFFBOT_XML = DIFFBOT_DIR / "diffbot.xml"
DIFFBOT_SCENE_XML = DIFFBOT_DIR / "scene.xml"

ROBOT_BASE_BODY = "base"
ROBOT_ROOT_JOINT = "root"
CHASSIS_GEOM = "chassis"
LEFT_WHEEL_ACTUATOR = "left_wheel"
RIGHT_WHEEL_ACTUATOR = "right_wheel"
LEFT_WHEEL_JOINT = "left_wheel"
RIGHT_WHEEL_JOINT = "right_wheel"
LEFT_WHEEL_VEL_SENSOR = "left_wheel_vel"
RIGHT_WHEEL_VEL_SENSOR = "right_wheel_vel"
BUMPER_SENSOR = "bumper"
WHEEL_GEOMS = ("left_wheel", "right_wheel")
WHEEL_ACTUATORS = (LEFT_WHEEL_ACTUATOR, RIGHT_WHEEL_ACTUATOR)
FLOOR_GEOM = "floor"
HOME_KEYFRAME = "home"


def lidar_name(beam: int) -> str:
    """Name of beam ``beam``'s site and rangefinder sensor: lidar_000 ... lidar_359."""
    return f"lidar_{beam:03d}"


# Collision bits, as documented in diffbot.xml: wheels and casters touch the floor (bit 0),
# the chassis touches obstacles (bit 1), obstacles touch nothing but the chassis.
GROUND_BIT = 1
ENVELOPE_BIT = 2
