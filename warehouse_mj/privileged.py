"""The privileged observation: ground truth for critics and teachers, never for a deployed policy.

An asymmetric actor-critic (Pinto et al. 2018) lets the critic read what the simulator knows and
the robot does not, so the value of a state no longer has to be inferred from three scans: where
each person and AGV is and how fast it moves, which way an AGV's track runs, how the robot
really moves (slip included), the episode's randomization draws and the true clearance. The
actor keeps reading the lidar and proprioception, so nothing here reaches an exported policy.

One vector of ``PRIVILEGED_DIM`` float32 per environment, in the robot's frame (x forward, y to
the left; metres, m/s, rad/s), made of named blocks (``PRIVILEGED_FIELDS``, in order):

- the ``PEOPLE_SLOTS`` nearest people, nearest first: position, velocity, attentive, noticed,
  present (an empty slot is all zeros);
- the ``AGV_SLOTS`` nearest AGVs: position, velocity, the unit vector of their heading (the track's
  direction of travel), where the track takes them ``AGV_AHEAD_S`` seconds ahead (driving on at
  their cruise speed, round the track's corners: ``AGVSim.track_ahead_xy``), present;
- the ``DEBRIS_SLOTS`` nearest placed debris: position, present;
- the robot's true chassis velocity: forward, lateral (m/s) and yaw rate (rad/s), from the
  physics, not the wheel encoders;
- the episode's draws of ``DRAW_TERMS`` (``warehouse_mj.randomization``), in their own units;
- the ground-truth clearance from the chassis to the nearest obstacle (m), capped at
  ``CLEARANCE_CAP_M`` (the clearance sensors' reach).

Pure functions on arrays, vectorised over environments: the batch calls ``privileged_features``
once per world and step, only when a training run asks for the group (``EnvConfig.privileged``).
"""

from __future__ import annotations

import numpy as np

PEOPLE_SLOTS = 4
AGV_SLOTS = 2
DEBRIS_SLOTS = 2
DRAW_TERMS = (
    "lidar_latency_ms",
    "actuation_latency_ms",
    "floor_friction_scale",
    "mass_scale",
    "payload_kg",
    "motor_strength_scale",
)
AGV_AHEAD_S = (1.0, 2.0, 3.0)  # prediction times of the AGVs' positions along their tracks (s)
CLEARANCE_CAP_M = 5.0
PRIVILEGED_GROUP = "privileged"  # the observation group's name, wherever it is produced or read
PERSON_FEATURES = ("x_m", "y_m", "vx_mps", "vy_mps", "attentive", "noticed", "present")
AGV_FEATURES = (
    "x_m",
    "y_m",
    "vx_mps",
    "vy_mps",
    "heading_cos",
    "heading_sin",
    *(f"ahead{t:g}s_{axis}_m" for t in AGV_AHEAD_S for axis in ("x", "y")),
    "present",
)
DEBRIS_FEATURES = ("x_m", "y_m", "present")
ROBOT_FEATURES = ("forward_mps", "lateral_mps", "yaw_rate_radps")


def _field_names() -> tuple[str, ...]:
    names: list[str] = []
    for kind, slots, features in (
        ("person", PEOPLE_SLOTS, PERSON_FEATURES),
        ("agv", AGV_SLOTS, AGV_FEATURES),
        ("debris", DEBRIS_SLOTS, DEBRIS_FEATURES),
    ):
        names += [f"{kind}{k}_{f}" for k in range(slots) for f in features]
    names += [f"robot_{f}" for f in ROBOT_FEATURES]
    names += [f"draw_{t}" for t in DRAW_TERMS]
    names.append("clearance_m")
    return tuple(names)


PRIVILEGED_FIELDS = _field_names()
PRIVILEGED_DIM = len(PRIVILEGED_FIELDS)


def to_robot_frame(vectors: np.ndarray, yaw_rad: np.ndarray) -> np.ndarray:
    """(n, K, 2) world-frame vectors rotated into each environment's robot frame (n yaws)."""
    c = np.cos(yaw_rad)[:, None]
    s = np.sin(yaw_rad)[:, None]
    x, y = vectors[..., 0], vectors[..., 1]
    return np.stack([c * x + s * y, -s * x + c * y], axis=-1)


def nearest_slots(rel_xy: np.ndarray, present: np.ndarray, slots: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices (n, slots) of the nearest present items by distance, and whether each slot is filled.

    ``rel_xy`` (n, K, 2) relative positions, ``present`` (n, K) bool. With fewer than ``slots``
    items (K < slots, or absent ones) the extra slots are unfilled; ties keep the lower index.
    """
    n, count = present.shape
    if count == 0:
        return np.zeros((n, slots), dtype=np.int64), np.zeros((n, slots), dtype=bool)
    distance = np.where(present, np.hypot(rel_xy[..., 0], rel_xy[..., 1]), np.inf)
    order = np.argsort(distance, axis=1, kind="stable")[:, :slots]
    filled = np.isfinite(np.take_along_axis(distance, order, axis=1))
    if order.shape[1] < slots:
        pad = slots - order.shape[1]
        order = np.pad(order, ((0, 0), (0, pad)))
        filled = np.pad(filled, ((0, 0), (0, pad)))
    return order, filled


def _slot_block(features: list[np.ndarray], order: np.ndarray, filled: np.ndarray) -> np.ndarray:
    """(n, slots * F): each (n, K[, d]) feature gathered at ``order``, zeroed where unfilled, slot-major."""
    columns = []
    for feature in features:
        values = feature if feature.ndim == 3 else feature[..., None]
        gathered = (
            np.take_along_axis(values, order[..., None], axis=1)
            if values.shape[1]
            else np.zeros((*order.shape, values.shape[2]))
        )
        columns.append(gathered)
    columns.append(np.ones((*order.shape, 1)))
    block = np.concatenate(columns, axis=2) * filled[..., None]
    return block.reshape(len(order), -1)


def privileged_features(
    robot_xy: np.ndarray,
    robot_yaw_rad: np.ndarray,
    robot_velocity_xy: np.ndarray,
    robot_yaw_rate_radps: np.ndarray,
    people_xy: np.ndarray,
    people_velocity_xy: np.ndarray,
    people_attentive: np.ndarray,
    people_noticed: np.ndarray,
    agv_xy: np.ndarray,
    agv_velocity_xy: np.ndarray,
    agv_yaw_rad: np.ndarray,
    agv_ahead_xy: np.ndarray,
    debris_xy: np.ndarray,
    debris_present: np.ndarray,
    draws: np.ndarray,
    clearance_m: np.ndarray,
) -> np.ndarray:
    """(n, PRIVILEGED_DIM) float32 for n environments (see the module docstring for the layout).

    People arrays are (n, P[, 2]), AGV arrays (n, A[, 2]) and ``agv_ahead_xy`` (n, A,
    len(AGV_AHEAD_S), 2) in the world frame, debris (n, D, 2) with ``debris_present``
    (n, D); the robot's pose and true velocity (world frame, m/s) and yaw rate are (n[, 2]);
    ``draws`` is (n, len(DRAW_TERMS)); ``clearance_m`` (n,).
    """
    n = len(robot_xy)
    yaw = robot_yaw_rad

    def relative(xy: np.ndarray) -> np.ndarray:
        return to_robot_frame(xy - robot_xy[:, None, :], yaw)

    people_rel, agv_rel, debris_rel = relative(people_xy), relative(agv_xy), relative(debris_xy)
    agv_heading = agv_yaw_rad - yaw[:, None]
    agvs = agv_xy.shape[1]
    agv_ahead = relative(agv_ahead_xy.reshape(n, agvs * len(AGV_AHEAD_S), 2)).reshape(n, agvs, 2 * len(AGV_AHEAD_S))
    kinds = (  # (relative positions, present, slots, the features after the position)
        (people_rel, np.ones(people_xy.shape[:2], dtype=bool), PEOPLE_SLOTS,
         [to_robot_frame(people_velocity_xy, yaw), people_attentive.astype(float), people_noticed.astype(float)]),
        (agv_rel, np.ones(agv_xy.shape[:2], dtype=bool), AGV_SLOTS,
         [to_robot_frame(agv_velocity_xy, yaw), np.cos(agv_heading), np.sin(agv_heading), agv_ahead]),
        (debris_rel, debris_present, DEBRIS_SLOTS, []),
    )  # fmt: skip
    blocks = []
    for rel, present, slots, extra in kinds:
        order, filled = nearest_slots(rel, present, slots)
        blocks.append(_slot_block([rel, *extra], order, filled))
    body_velocity = to_robot_frame(robot_velocity_xy[:, None, :], yaw)[:, 0]
    blocks += [body_velocity, robot_yaw_rate_radps[:, None], draws, np.minimum(clearance_m, CLEARANCE_CAP_M)[:, None]]
    out = np.concatenate(blocks, axis=1).astype(np.float32)
    assert out.shape == (n, PRIVILEGED_DIM)
    return out


__all__ = [
    "AGV_AHEAD_S",
    "AGV_SLOTS",
    "CLEARANCE_CAP_M",
    "DEBRIS_SLOTS",
    "DRAW_TERMS",
    "PEOPLE_SLOTS",
    "PRIVILEGED_DIM",
    "PRIVILEGED_FIELDS",
    "PRIVILEGED_GROUP",
    "nearest_slots",
    "privileged_features",
    "to_robot_frame",
]
