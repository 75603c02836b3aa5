"""The simulated scene: a layout's MJCF plus the task's obstacles and sensors, compiled per batch.

One model serves every environment of a batch that shares a layout and obstacle counts.

Kept apart as in dm_control's composer: the layout builds the arena, the robot comes from its
own MJCF, and this module adds the task's entities. People, AGVs and debris are mocap bodies
(kinematic: the obstacle simulations move them, physics never pushes them) whose geoms touch
only the robot's chassis (collision bit 1), so the broad phase never pairs them with racks,
the floor or each other. Ground-truth clearance comes from MuJoCo ``distance`` sensors between
the chassis and every obstacle body, computed once per control period like the lidar.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from warehouse_mj import assets
from warehouse_mj.layout.mjcf import STRUCTURE_BODY, build_spec
from warehouse_mj.layout.types import Layout
from warehouse_mj.robot import RobotSpec

# mjtConDataField bits of a contact sensor's data: the number of contacts found, and their normal
_CONTACT_FOUND = 1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND)
_CONTACT_NORMAL = 1 << int(mujoco.mjtConDataField.mjCONDATA_NORMAL)
PARK_Z_M = -20.0  # unused obstacle slots wait far under the floor, out of every ray and contact
PERSON_RGBA = (1.0, 0.82, 0.1, 1.0)  # hi-vis vest: an attentive person who has not noticed the robot yet
# Renderers repaint people by their state (render/people.py): these two are theirs.
NOTICED_PERSON_RGBA = (0.15, 0.8, 0.3, 1.0)  # green: has noticed the robot (and gives way when in its path)
DISTRACTED_PERSON_RGBA = (0.62, 0.3, 0.85, 1.0)  # purple: never reacts to the robot
AGV_RGBA = (0.85, 0.2, 0.15, 1.0)
DEBRIS_RGBA = (0.66, 0.5, 0.32, 1.0)  # cardboard


@dataclass(frozen=True)
class SceneOptions:
    """What the task adds to a layout. Sizes in metres; histories in samples."""

    people: int
    agvs: int
    debris: int
    person_radius_m: float
    person_height_m: float
    agv_size_m: tuple[float, float, float]  # length, width, height
    debris_max_half_size_m: tuple[float, float, float]
    control_period_s: float
    lidar_history: int = 1  # samples kept per beam: 1 + whole control periods of lidar latency
    actuator_history: int = 0  # samples kept per wheel command: physics steps of actuation latency
    clearance_cutoff_m: float = 5.0  # ground-truth clearance is reported up to this distance


@dataclass(frozen=True)
class SceneIndex:
    """Where things are in the compiled model: ids and sensordata addresses, all numpy int arrays."""

    base_body: int
    root_qpos: int  # qpos address of the robot's free joint (x, y, z, qw, qx, qy, qz)
    root_qvel: int
    floor_geom: int
    chassis_geom: int
    wheel_geoms: np.ndarray  # (2,) left, right
    wheel_actuators: np.ndarray  # (2,)
    lidar_sensors: np.ndarray  # (B,) sensor ids, beam order
    lidar_adr: np.ndarray  # (B,) sensordata addresses
    wheel_vel_adr: np.ndarray  # (2,)
    bumper_adr: int
    clearance_adr: np.ndarray  # (1 + people + agvs + debris,) distance sensors: structure first
    people_clearance_adr: np.ndarray  # (P,) the people's distance sensors, a part of clearance_adr
    touch_adr: np.ndarray  # (1 + people + agvs + debris,) contact sensors, same order: found, then normal (3)
    people_mocap: np.ndarray  # (P,) mocap ids
    agv_mocap: np.ndarray  # (A,)
    debris_mocap: np.ndarray  # (D,)
    debris_geoms: np.ndarray  # (D,)


def _add_obstacle(
    spec: mujoco.MjSpec, name: str, index: int, geom_type: mujoco.mjtGeom, size: list[float], z: float, rgba
) -> mujoco.MjsBody:
    body = spec.worldbody.add_body(name=name, mocap=True, pos=[-10.0 - 2.0 * index, -10.0, PARK_Z_M + z])
    body.add_geom(
        name=name,
        type=geom_type,
        size=size,
        pos=[0.0, 0.0, 0.0],
        rgba=list(rgba),
        contype=0,
        conaffinity=assets.ENVELOPE_BIT,
        group=0,
    )
    return body


def _chassis_sensor(spec: mujoco.MjSpec, name: str, kind: mujoco.mjtSensor, body_name: str) -> mujoco.MjsSensor:
    """A sensor between the robot's chassis geom and body ``body_name`` (clearance, contact)."""
    return spec.add_sensor(
        name=name,
        type=kind,
        objtype=mujoco.mjtObj.mjOBJ_GEOM,
        objname=assets.CHASSIS_GEOM,
        reftype=mujoco.mjtObj.mjOBJ_BODY,
        refname=body_name,
    )


def build_scene_spec(layout: Layout, robot: RobotSpec, options: SceneOptions) -> mujoco.MjSpec:
    """The layout's spec with obstacle slots, latency buffers and clearance sensors added."""
    spec = build_spec(layout, robot)
    period = options.control_period_s
    timestep = spec.option.timestep
    # Periodic sensors are scheduled half a step before the start of a control period's last
    # physics step, the latest state a control step can read (see env.world.SENSOR_PIPELINE_STEPS).
    phase = -1.5 * timestep
    for sensor in spec.sensors:
        if sensor.type == mujoco.mjtSensor.mjSENS_RANGEFINDER:
            sensor.nsample = max(1, options.lidar_history)
            sensor.interval = [period, phase]
    for actuator in spec.actuators:
        actuator.nsample = options.actuator_history
    obstacle_bodies = []
    radius, height = options.person_radius_m, options.person_height_m
    for k in range(options.people):
        # capsule standing on the floor: a person's legs and body at the lidar plane
        body = _add_obstacle(
            spec,
            f"person_{k}",
            k,
            mujoco.mjtGeom.mjGEOM_CAPSULE,
            [radius, 0.5 * height - radius, 0.0],
            0.5 * height,
            PERSON_RGBA,
        )
        obstacle_bodies.append(body.name)
    length, width, agv_height = options.agv_size_m
    for k in range(options.agvs):
        body = _add_obstacle(
            spec,
            f"agv_{k}",
            options.people + k,
            mujoco.mjtGeom.mjGEOM_BOX,
            [0.5 * length, 0.5 * width, 0.5 * agv_height],
            0.5 * agv_height,
            AGV_RGBA,
        )
        obstacle_bodies.append(body.name)
    for k in range(options.debris):
        half = list(options.debris_max_half_size_m)
        body = _add_obstacle(
            spec,
            f"debris_{k}",
            options.people + options.agvs + k,
            mujoco.mjtGeom.mjGEOM_BOX,
            half,
            half[2],
            DEBRIS_RGBA,
        )
        obstacle_bodies.append(body.name)
    bodies = [STRUCTURE_BODY, *obstacle_bodies]
    for body_name in bodies:
        sensor = _chassis_sensor(spec, f"clearance_{body_name}", mujoco.mjtSensor.mjSENS_GEOMDIST, body_name)
        sensor.cutoff = options.clearance_cutoff_m
        sensor.nsample = 1
        sensor.interval = [period, phase]
    for body_name in bodies:
        # What the bumper touched: one contact sensor per body it can touch, evaluated every
        # physics step like the bumper; the normal (chassis towards the body) gives the closing speed.
        sensor = _chassis_sensor(spec, f"touch_{body_name}", mujoco.mjtSensor.mjSENS_CONTACT, body_name)
        sensor.intprm = [_CONTACT_FOUND | _CONTACT_NORMAL, 0, 1]  # data "found normal", one contact
    return spec


def body_names(people: int, agvs: int, debris: int) -> list[str]:
    """The bodies the robot's clearance and contact sensors measure to, in the sensors' order."""
    return (
        [STRUCTURE_BODY]
        + [f"person_{k}" for k in range(people)]
        + [f"agv_{k}" for k in range(agvs)]
        + [f"debris_{k}" for k in range(debris)]
    )


def index_scene(model: mujoco.MjModel, robot: RobotSpec, options: SceneOptions) -> SceneIndex:
    """Look up every id and address the environment's per-step loop uses."""

    def adr(name: str) -> int:
        return int(model.sensor_adr[model.sensor(name).id])

    lidar_names = [assets.lidar_name(k) for k in range(robot.lidar_beams)]
    bodies = body_names(options.people, options.agvs, options.debris)
    root = model.joint(assets.ROBOT_ROOT_JOINT)

    def mocap(prefix: str, count: int) -> np.ndarray:
        return np.array([model.body_mocapid[model.body(f"{prefix}_{k}").id] for k in range(count)], dtype=np.int64)

    return SceneIndex(
        base_body=model.body(assets.ROBOT_BASE_BODY).id,
        root_qpos=int(root.qposadr[0]),
        root_qvel=int(root.dofadr[0]),
        floor_geom=model.geom(assets.FLOOR_GEOM).id,
        chassis_geom=model.geom(assets.CHASSIS_GEOM).id,
        wheel_geoms=np.array([model.geom(n).id for n in assets.WHEEL_GEOMS]),
        wheel_actuators=np.array([model.actuator(n).id for n in assets.WHEEL_ACTUATORS]),
        lidar_sensors=np.array([model.sensor(n).id for n in lidar_names]),
        lidar_adr=np.array([adr(n) for n in lidar_names]),
        wheel_vel_adr=np.array([adr(assets.LEFT_WHEEL_VEL_SENSOR), adr(assets.RIGHT_WHEEL_VEL_SENSOR)]),
        bumper_adr=adr(assets.BUMPER_SENSOR),
        clearance_adr=np.array([adr(f"clearance_{b}") for b in bodies]),
        people_clearance_adr=np.array([adr(f"clearance_person_{k}") for k in range(options.people)], dtype=np.int64),
        touch_adr=np.array([adr(f"touch_{b}") for b in bodies]),
        people_mocap=mocap("person", options.people),
        agv_mocap=mocap("agv", options.agvs),
        debris_mocap=mocap("debris", options.debris),
        debris_geoms=np.array([model.geom(f"debris_{k}").id for k in range(options.debris)], dtype=np.int64),
    )


def build_scene(layout: Layout, robot: RobotSpec, options: SceneOptions) -> tuple[mujoco.MjModel, SceneIndex]:
    """Compile the scene and index it."""
    model = build_scene_spec(layout, robot, options).compile()
    return model, index_scene(model, robot, options)
