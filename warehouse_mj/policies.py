"""Policies as the evaluation, rendering and benchmark commands see them: sensor readings in, actions out.

``load_policy`` turns a command-line POLICY into one: ``dwa`` (the classical baseline),
``dwa_worst_case`` (the same planner configured for the robot's specified worst case,
``DWAConfig.worst_case``: its braking derated to the rated load and weakest motors, its reaction
and horizon covering the latency budget),
``privileged_dwa`` (DWA checked against the ground truth's people and AGVs: an upper bound, not a
robot's planner; it reads the ``privileged`` observation group, ``reads_privileged``), an
exported ONNX policy (``.onnx``, run by ``warehouse_mj.deploy`` as on the robot) or a training
checkpoint (``.pt``). This package never imports the training code: a ``.pt`` file is opened by
whatever loader an installed package registers under the entry-point group
``warehouse_mj.policy_loaders`` with the name ``pt`` (``warehouse_mj_train`` registers its
``TorchPolicy``). Any of them prefixed ``field:`` (``field:dwa``, ``field:runs/x/policy.onnx``)
runs inside a speed-dependent protective field sized for the robot's worst case
(``warehouse_mj.planners.protective_field``), the safety scanner's stop an integrator adds to
whatever navigates. A loader is called as ``loader(path: Path, num_envs: int)`` and returns a
``Policy``. Torch and onnxruntime are imported only for those files.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np

from warehouse_mj.errors import UserError, one_line
from warehouse_mj.robot import RobotSpec

if TYPE_CHECKING:
    from warehouse_mj.env.config import EnvConfig
    from warehouse_mj.interface import NavState

LOADER_GROUP = "warehouse_mj.policy_loaders"  # entry points: name = file suffix without the dot
GENERIC_POLICY_STEMS = ("policy", "best", "checkpoint")  # file stems that say nothing: tables use the folder


# Planners that read the simulator's ground truth (the "privileged" observation group): an upper
# bound in the tables, never a robot's policy; the environment must compute the group for them.
PRIVILEGED_PLANNERS = ("privileged_dwa",)
# Planners that read what the robot senses, by their POLICY names.
CLASSICAL_PLANNERS = ("dwa", "dwa_worst_case", "tracked_dwa")
# A POLICY argument with this prefix runs the rest inside a protective field (ProtectiveField).
FIELD_PREFIX = "field:"


def split_field(spec: str) -> tuple[bool, str]:
    """(whether ``spec`` asks for the protective field, the policy inside it)."""
    return (True, spec[len(FIELD_PREFIX) :]) if spec.startswith(FIELD_PREFIX) else (False, spec)


def reads_privileged(spec: str) -> bool:
    """Whether the POLICY argument names a planner that reads the privileged observation group."""
    return split_field(spec)[1] in PRIVILEGED_PLANNERS


def env_config_for(policy: Policy, base: EnvConfig) -> EnvConfig:
    """``base`` with the observation ``policy`` reads: a checkpoint records its own (``observation``).

    Planners read any observation, and an ONNX export rebuilds its own from the sensors
    (``warehouse_mj.deploy``), so only a ``.pt`` policy whose observation is not the paper's
    changes the config.
    """
    observation = getattr(policy, "observation", None)
    return base.replace(observation=dict(observation)) if observation else base


def policy_display_name(spec: str) -> str:
    """Short name for tables and video titles: dwa, or the file's stem; a generic stem names its folder.

    An exported run's ``policy.onnx``, a selected ``best.onnx`` and a shipped
    ``training/policies/<name>/policy.onnx`` would all read "policy" or "best", so those take
    their folder's name (``runs/near_miss/best.onnx`` is "near_miss").
    """
    fielded, spec = split_field(spec)
    if fielded:
        return f"{policy_display_name(spec)} + field"
    if spec in CLASSICAL_PLANNERS:
        return spec
    if reads_privileged(spec):
        return f"{spec} (ground truth)"
    path = Path(spec)
    return path.parent.name if path.stem in GENERIC_POLICY_STEMS and path.parent.name else path.stem


class Policy(Protocol):
    """What every policy provides.

    A policy acts for N environments at once from what the robot senses: the lidar ranges
    (``state.ranges_m``, or the observation's scan stack), wheel odometry (``state.speed_mps``,
    ``state.yaw_rate_radps``, or proprio[:, 0:2]) and the route's subgoal (distance and heading in
    the robot frame, ``obs["proprio"][:, 2:4]``). It must never read ground truth from the state
    (``clearance_m``, poses, the goal or route, near-miss events): a robot has none of it.
    """

    name: str

    def reset(self, done: np.ndarray) -> None:
        """Forget the state of environments whose mask in ``done`` (N,) is true: they start anew."""

    def act(self, obs: dict[str, np.ndarray], state: NavState) -> np.ndarray:
        """(N, 2) commands [v (m/s), w (rad/s)] for observations {"scan": (N, 3, B), "proprio": (N, 4)}."""


PolicyLoader = Callable[[Path, int], Policy]


def find_policy_loader(kind: str, candidates: Iterable[EntryPoint] | None = None) -> PolicyLoader:
    """The loader registered for ``.kind`` policy files; one-line UserError if none can be loaded.

    ``candidates`` defaults to the installed entry points of ``LOADER_GROUP``.
    """
    found = {ep.value: ep for ep in (entry_points(group=LOADER_GROUP) if candidates is None else candidates)}
    found = {value: ep for value, ep in found.items() if ep.name == kind}
    if not found:
        raise UserError(
            f"no loader for .{kind} policies is installed: install warehouse-mj with its training side "
            f"(torch, warehouse_mj_train: `pip install -e .` in the project), or export the checkpoint to .onnx"
        )
    if len(found) > 1:
        raise UserError(f"several loaders are registered for .{kind} policies: {', '.join(sorted(found))}")
    (entry,) = found.values()
    try:
        return entry.load()
    except ImportError as exc:
        raise UserError(
            f".{kind} policies load through {entry.value}, which cannot be imported here ({one_line(exc, 100)}): "
            "install torch and the training side, or export the checkpoint to .onnx"
        ) from None


def load_policy(spec: str, num_envs: int, robot: RobotSpec, control_period_s: float) -> Policy:
    """The policy a POLICY argument names; one-line UserError if it names nothing usable."""
    fielded, inner_spec = split_field(spec)
    if fielded:
        from warehouse_mj.planners.protective_field import ProtectiveField, ProtectiveFieldConfig

        if split_field(inner_spec)[0] or not inner_spec:
            raise UserError(f"policy {spec!r}: 'field:' takes one policy after it, e.g. field:dwa")
        inner = load_policy(inner_spec, num_envs, robot, control_period_s)
        return ProtectiveField(inner, robot, ProtectiveFieldConfig.worst_case(robot, control_period_s))
    if spec == "dwa":
        from warehouse_mj.planners.dwa import DWAPolicy

        return DWAPolicy(robot, num_envs, control_period_s)
    if spec == "dwa_worst_case":
        from warehouse_mj.planners.dwa import DWAConfig, DWAPolicy

        return DWAPolicy(robot, num_envs, control_period_s, DWAConfig.worst_case(robot, control_period_s))
    if spec == "privileged_dwa":
        from warehouse_mj.planners.privileged_dwa import PrivilegedDWAPolicy

        return PrivilegedDWAPolicy(robot, num_envs, control_period_s)
    if spec == "tracked_dwa":
        from warehouse_mj.planners.tracked_dwa import TrackedDWAPolicy

        return TrackedDWAPolicy(robot, num_envs, control_period_s)
    path = Path(spec)
    if path.suffix not in (".pt", ".onnx"):
        raise UserError(
            f"policy {spec!r} is none of 'dwa', 'dwa_worst_case', 'tracked_dwa', 'privileged_dwa', "
            "a .pt checkpoint or an .onnx file"
        )
    if not path.is_file():
        raise UserError(f"no policy file at {path}")
    if path.suffix == ".onnx":
        from warehouse_mj.deploy import OnnxPolicy

        return OnnxPolicy(path, num_envs)
    return find_policy_loader("pt")(path, num_envs)
