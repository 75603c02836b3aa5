"""Turn a Layout into MJCF: the robot's spec plus floor, walls, racks, stations and docks.

The model is built on the robot's own MjSpec, so it is one self-contained file with the robot
inlined and nothing attached under a prefix: the robot's names (lidar_000, left_wheel, ...)
stay as they are. The floor copies the contact settings of the robot's scene.xml floor, the
one place where tyre-floor friction is declared. Every fixed obstacle is one box geom of a
static body ``structure``; rack segments are merged into as few boxes as the layout allows,
because every geom costs each of the 360 lidar rays a test.
"""

from __future__ import annotations

import math

import mujoco

from warehouse_mj import assets
from warehouse_mj.layout.types import Layout, Pose, yaw_to_quat
from warehouse_mj.robot import RobotSpec

STRUCTURE_BODY = "structure"
TOP_CAMERA = "top"
FOLLOW_CAMERA = "follow"

_MATERIALS = {
    "rack": (0.18, 0.34, 0.62, 1.0),
    "wall": (0.72, 0.72, 0.70, 1.0),
    "sorting_table": (0.55, 0.42, 0.28, 1.0),
    "conveyor": (0.25, 0.25, 0.28, 1.0),
    "dock": (0.20, 0.65, 0.30, 1.0),
}


def _reference_floor() -> mujoco.MjsGeom:
    """The floor geom of the robot's scene.xml, whose contact settings every floor copies."""
    return mujoco.MjSpec.from_file(str(assets.DIFFBOT_SCENE_XML)).geom(assets.FLOOR_GEOM)


def _add_materials(spec: mujoco.MjSpec) -> None:
    spec.add_texture(
        name="skybox",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.45, 0.55, 0.65],
        rgb2=[0.1, 0.1, 0.12],
        width=256,
        height=1536,
    )
    spec.add_texture(
        name="concrete",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.56, 0.56, 0.54],
        rgb2=[0.52, 0.52, 0.50],
        mark=mujoco.mjtMark.mjMARK_EDGE,
        markrgb=[0.62, 0.62, 0.6],
        width=256,
        height=256,
    )
    floor = spec.add_material(name="floor", texrepeat=[1.0, 1.0], texuniform=True)
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "concrete"
    for kind, rgba in _MATERIALS.items():
        spec.add_material(name=kind, rgba=list(rgba))


def _place_robot(spec: mujoco.MjSpec, pose: Pose, robot: RobotSpec) -> None:
    base = spec.body(assets.ROBOT_BASE_BODY)
    base.pos = [pose.x_m, pose.y_m, robot.wheel_radius_m]
    base.quat = yaw_to_quat(pose.yaw_rad)
    home = spec.key(assets.HOME_KEYFRAME)
    qpos = list(home.qpos)
    qpos[0:7] = [pose.x_m, pose.y_m, robot.wheel_radius_m, *yaw_to_quat(pose.yaw_rad)]
    home.qpos = qpos


def _add_cameras(spec: mujoco.MjSpec, layout: Layout) -> None:
    xmin, ymin, xmax, ymax = layout.bounds_m
    fovy_deg = 45.0
    aspect = 4.0 / 3.0
    half_view = max(0.5 * (ymax - ymin), 0.5 * (xmax - xmin) / aspect) * 1.04
    height = half_view / math.tan(math.radians(0.5 * fovy_deg))
    spec.worldbody.add_camera(
        name=TOP_CAMERA,
        pos=[0.5 * (xmin + xmax), 0.5 * (ymin + ymax), height],
        fovy=fovy_deg,
        quat=[1.0, 0.0, 0.0, 0.0],
    )
    # Behind and above the robot, looking along its heading: rotates with the robot.
    spec.body(assets.ROBOT_BASE_BODY).add_camera(
        name=FOLLOW_CAMERA, pos=[-3.2, 0.0, 2.6], xyaxes=[0.0, -1.0, 0.0, 0.6, 0.0, 0.8], fovy=60.0
    )


def build_spec(layout: Layout, robot: RobotSpec, start: Pose | None = None) -> mujoco.MjSpec:
    """The warehouse as an MjSpec, robot at ``start`` (default: the first candidate pose)."""
    spec = mujoco.MjSpec.from_file(str(assets.DIFFBOT_XML))
    spec.modelname = layout.name
    _add_materials(spec)
    xmin, ymin, xmax, ymax = layout.bounds_m
    cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)

    ref = _reference_floor()
    spec.worldbody.add_geom(
        name=assets.FLOOR_GEOM,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.5 * (xmax - xmin), 0.5 * (ymax - ymin), 1.0],  # z: render grid spacing (m)
        pos=[cx, cy, 0.0],
        material="floor",
        contype=ref.contype,
        conaffinity=ref.conaffinity,
        priority=ref.priority,
        friction=list(ref.friction),
        condim=ref.condim,
    )
    spec.worldbody.add_light(
        name="sun",
        pos=[cx, cy, 12.0],
        dir=[0.2, 0.3, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.55, 0.55, 0.55],
        castshadow=False,
    )
    structure = spec.worldbody.add_body(name=STRUCTURE_BODY)
    for box in layout.boxes:
        structure.add_geom(
            name=box.name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(box.half_size_m),
            pos=list(box.center_m),
            quat=yaw_to_quat(box.yaw_rad),
            material=box.kind,
            contype=0,
            conaffinity=assets.ENVELOPE_BIT,
        )
    _place_robot(spec, start or layout.candidates[0], robot)
    _add_cameras(spec, layout)
    spec.stat.center = [cx, cy, 0.0]
    spec.stat.extent = max(xmax - xmin, ymax - ymin)
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.45, 0.45, 0.45]
    spec.visual.global_.offwidth = 1920
    spec.visual.global_.offheight = 1080
    spec.visual.map.zfar = 200.0
    return spec


def warehouse_xml(layout: Layout, robot: RobotSpec) -> str:
    """The self-contained warehouse.xml text."""
    return build_spec(layout, robot).to_xml()
