"""A training run's settings: one plain dict (a preset YAML), validated, with rsl-rl's config derived from it.

A preset (``training/presets/<name>.yaml``, or a user's copy) holds everything a run depends on:

- ``env``: the environment (``EnvConfig`` options: layouts, density, near-miss and randomization presets,
  reward weights, ``near_miss_reward_weight`` for the reward-shaped variant);
- ``envs``: how many environments step together; ``rollout_steps``: steps per environment per iteration;
- ``iterations``: the default budget; ``torch_threads``: threads of the update;
- ``near_miss_advantage``: ``mode`` (off, step, gae) and the ``lambda_schedule``;
- ``ppo``: rsl-rl PPO's arguments; ``actor`` / ``critic``: the networks (rsl-rl model configs);
- ``obs_groups``: optional, the observation groups each network reads (rsl-rl's ``obs_groups``),
  by default ``scan`` and ``proprio`` for both; a critic that also reads ``privileged`` (the
  simulator's ground truth, ``warehouse_mj.privileged``) is an asymmetric actor-critic, and the
  environment then computes that group. The actor never reads it: a deployed policy has no such input;
- ``distill``: optional, a teacher-student stage before PPO (``warehouse_mj_train.distill``): the
  actor first imitates a planner that reads ground truth (DAgger), then PPO fine-tunes it;
- ``curriculum``: optional, a success-gated density curriculum (``warehouse_mj_train.curriculum``):
  PPO starts at a lower density and moves up to ``env.density`` as it succeeds;
- ``algorithm``: optional, ``ppo``. A preset with ``algorithm: ddpg`` is the DDPG baseline's, with
  settings of its own (``warehouse_mj_train.off_policy_settings``); both share ``check_env``,
  ``fill_range_max``, ``env_config`` and ``fingerprint`` from here.

Command-line options override a few of them (``--envs``, ``--randomization``, ``--iterations``,
``--seed``); the resolved dict is saved beside the checkpoints, and ``--resume`` refuses a folder
whose saved settings differ in anything but the budget and the checkpoint interval.
"""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Mapping
from typing import Any

from warehouse_mj.errors import UserError
from warehouse_mj.privileged import PRIVILEGED_GROUP
from warehouse_mj.validation import refuse_unknown_keys

TOP_LEVEL_KEYS = (
    "algorithm",
    "preset",
    "description",
    "env",
    "envs",
    "rollout_steps",
    "iterations",
    "torch_threads",
    "seed",
    "near_miss_advantage",
    "ppo",
    "actor",
    "critic",
    "obs_groups",
    "distill",
    "curriculum",
)
# The groups a deployed policy reads, and the ground truth a critic may read besides
POLICY_GROUPS = ("scan", "proprio")
DEFAULT_OBS_GROUPS = {"actor": list(POLICY_GROUPS), "critic": list(POLICY_GROUPS)}
# Settings that may change between a run and its resumption: how long it runs (PPO's iterations,
# the DDPG baseline's minutes) and how often the DDPG baseline saves; a key a run does not have
# changes nothing in its fingerprint.
RESUMABLE_CHANGES = ("iterations", "minutes", "env_steps", "checkpoint_minutes")
ALGORITHM_CLASS = "warehouse_mj_train.ppo:NearMissPPO"
# rsl-rl's learning-rate schedules: "adaptive" steers the step to ppo.desired_kl, "fixed" keeps learning_rate
LEARNING_RATE_SCHEDULES = ("adaptive", "fixed")
PPO_KEYS = (
    "num_learning_epochs",
    "num_mini_batches",
    "clip_param",
    "gamma",
    "lam",
    "value_loss_coef",
    "entropy_coef",
    "learning_rate",
    "max_grad_norm",
    "use_clipped_value_loss",
    "schedule",
    "desired_kl",
    "normalize_advantage_per_mini_batch",
    "penalty_learning_rate",
)


def _positive_int(settings: Mapping[str, Any], key: str, source: str) -> None:
    value = settings.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise UserError(f"{source}: {key} must be a positive integer, got {value!r}")


def validate(settings: Mapping[str, Any], source: str) -> dict[str, Any]:
    """A checked deep copy of a run's settings; one-line UserError naming the first bad key."""
    if not isinstance(settings, Mapping):
        raise UserError(f"{source}: expected a mapping of training settings, got {type(settings).__name__}")
    refuse_unknown_keys(settings, TOP_LEVEL_KEYS, "training", source)
    optional = ("algorithm", "preset", "description", "seed", "obs_groups", "distill", "curriculum")
    missing = [k for k in TOP_LEVEL_KEYS if k not in settings and k not in optional]
    if settings.get("algorithm", "ppo") != "ppo":
        raise UserError(f"{source}: these are PPO settings; algorithm must be ppo, got {settings['algorithm']!r}")
    if missing:
        raise UserError(f"{source}: missing training setting {missing[0]!r}")
    out = copy.deepcopy(dict(settings))
    out.setdefault("seed", 0)
    out.setdefault("description", "")
    for key in ("envs", "rollout_steps", "iterations", "torch_threads"):
        _positive_int(out, key, source)
    seed = out["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UserError(f"{source}: seed must be a non-negative integer, got {seed!r}")
    for key in ("env", "near_miss_advantage", "ppo", "actor", "critic"):
        if not isinstance(out[key], dict):
            raise UserError(f"{source}: {key} must be a mapping, got {type(out[key]).__name__}")
    check_env(out["env"], seed, source)
    refuse_unknown_keys(out["ppo"], PPO_KEYS, "ppo", source)
    check_step_size(out["ppo"], source)
    advantage = out["near_miss_advantage"]
    refuse_unknown_keys(advantage, ("mode", "lambda_schedule"), "near_miss_advantage", source)
    from warehouse_mj_train.ppo import MODES
    from warehouse_mj_train.schedule import LambdaSchedule

    if advantage.get("mode") is False:
        raise UserError(f'{source}: near_miss_advantage.mode: write "off" in quotes (YAML reads a bare off as false)')
    if advantage.get("mode", "step") not in MODES:
        raise UserError(
            f"{source}: near_miss_advantage.mode must be one of {', '.join(MODES)}, got {advantage['mode']!r}"
        )
    schedule = advantage.get("lambda_schedule", {}) or {}
    if not isinstance(schedule, dict):
        raise UserError(f"{source}: near_miss_advantage.lambda_schedule must be a mapping")
    try:
        LambdaSchedule(**schedule)
    except (TypeError, ValueError) as exc:
        raise UserError(f"{source}: near_miss_advantage.lambda_schedule: {exc}") from None
    check_obs_groups(out.get("obs_groups", DEFAULT_OBS_GROUPS), source)
    if "distill" in out:
        from warehouse_mj_train.distill import DistillConfig

        DistillConfig.from_dict(out["distill"], source)
    if "curriculum" in out:
        from warehouse_mj_train.curriculum import DensityCurriculum

        DensityCurriculum.from_dict(out["curriculum"], out["env"], source)
    for key in ("actor", "critic"):
        if "class_name" not in out[key]:
            raise UserError(f"{source}: {key} needs a class_name (e.g. warehouse_mj_train.models:ScanModel)")
        fill_range_max(out[key], key, source)
    return out


def check_obs_groups(obs_groups: Any, source: str) -> None:
    """Refuse observation sets rsl-rl or deployment could not use, with one line.

    ``actor`` and ``critic`` each name groups of ``scan``, ``proprio`` and ``privileged``; both
    need the scan (the ScanModel's encoder input). The actor must read exactly the policy's
    groups: an exported policy has no ground truth to read.
    """
    known = (*POLICY_GROUPS, PRIVILEGED_GROUP)
    if not isinstance(obs_groups, Mapping) or set(obs_groups) != {"actor", "critic"}:
        raise UserError(f"{source}: obs_groups must map actor and critic to lists of groups ({', '.join(known)})")
    for name, groups in obs_groups.items():
        if not isinstance(groups, list) or not groups or any(g not in known for g in groups):
            raise UserError(f"{source}: obs_groups.{name} must list groups of {', '.join(known)}, got {groups!r}")
        if len(set(groups)) != len(groups) or "scan" not in groups:
            raise UserError(f"{source}: obs_groups.{name} must name the scan once and no group twice, got {groups!r}")
    if list(obs_groups["actor"]) != list(POLICY_GROUPS):
        raise UserError(
            f"{source}: obs_groups.actor must be {list(POLICY_GROUPS)}: a deployed policy reads the lidar and "
            f"proprioception only (ground truth is for the critic), got {obs_groups['actor']!r}"
        )


def reads_privileged(settings: Mapping[str, Any]) -> bool:
    """Whether a network or the distillation teacher of the run reads the privileged group (the env computes it)."""
    from warehouse_mj.policies import reads_privileged as planner_reads_privileged

    groups = settings.get("obs_groups", DEFAULT_OBS_GROUPS)
    if any(PRIVILEGED_GROUP in names for names in groups.values()):
        return True
    if "distill" not in settings:
        return False
    from warehouse_mj_train.distill import DistillConfig

    return planner_reads_privileged(DistillConfig.from_dict(settings["distill"], "distill").teacher)


def check_step_size(ppo: Mapping[str, Any], source: str) -> None:
    """Refuse a learning-rate schedule rsl-rl would silently read as fixed.

    rsl-rl's PPO adapts its learning rate only when ``schedule`` is exactly "adaptive" (and
    ``desired_kl`` is set); any other word, a typo included, trains at the fixed ``learning_rate``.
    """
    schedule = ppo.get("schedule", "adaptive")
    if schedule not in LEARNING_RATE_SCHEDULES:
        raise UserError(f"{source}: ppo.schedule must be one of {', '.join(LEARNING_RATE_SCHEDULES)}, got {schedule!r}")
    if schedule == "adaptive" and "desired_kl" in ppo and ppo["desired_kl"] is None:
        raise UserError(f"{source}: ppo.schedule adaptive needs ppo.desired_kl, the KL it steers the step to")
    for key in ("learning_rate", "desired_kl"):
        value = ppo.get(key)
        if value is None and key == "desired_kl":
            continue  # unused by the fixed schedule
        if key in ppo and (isinstance(value, bool) or not isinstance(value, int | float) or value <= 0):
            raise UserError(f"{source}: ppo.{key} must be a positive number, got {value!r}")


def check_env(env_values: Mapping[str, Any], seed: int, source: str) -> None:
    """Refuse a bad ``env`` block with one line, before any run folder exists (every algorithm's presets)."""
    from warehouse_mj.env.config import EnvConfig

    env = dict(env_values)
    if "seed" in env:
        raise UserError(f"{source}: env.seed is set by the run's seed (top-level 'seed' or --seed)")
    if isinstance(env.get("layout_seeds"), list):
        env["layout_seeds"] = tuple(env["layout_seeds"])
    config = EnvConfig.from_dict({**env, "seed": seed}, f"{source}: env")
    from warehouse_mj.nearmiss import NearMissConfig
    from warehouse_mj.randomization import RandomizationPreset

    RandomizationPreset.load(config.randomization)  # a bad name fails here, before the run folder exists
    NearMissConfig.load(config.near_miss)


def fill_range_max(model_cfg: dict[str, Any], key: str, source: str) -> None:
    """Set ``model_cfg["range_max_m"]`` to the lidar range of the robot's MJCF; refuse a preset that says otherwise.

    The scan's scale is a robot parameter: it comes from the MJCF, never typed into a preset.
    """
    from warehouse_mj.robot import load_robot_spec

    range_max_m = load_robot_spec().lidar_range_max_m
    given = model_cfg.setdefault("range_max_m", range_max_m)
    if given != range_max_m:
        raise UserError(
            f"{source}: {key}.range_max_m is the lidar range of the robot's MJCF ({range_max_m} m), got {given!r}"
        )


def env_config(settings: Mapping[str, Any]):
    """The run's ``EnvConfig`` (the run's seed seeds the episodes)."""
    from warehouse_mj.env.config import EnvConfig

    env = dict(settings["env"])
    if isinstance(env.get("layout_seeds"), list):
        env["layout_seeds"] = tuple(env["layout_seeds"])
    if reads_privileged(settings):
        env["privileged"] = True
    return EnvConfig.from_dict({**env, "seed": settings["seed"]}, "training env")


def rsl_rl_config(settings: Mapping[str, Any]) -> dict[str, Any]:
    """rsl-rl's train_cfg for the run (a fresh deep copy: rsl-rl mutates its config)."""
    advantage = settings["near_miss_advantage"]
    algorithm = {
        "class_name": ALGORITHM_CLASS,
        "near_miss_mode": advantage.get("mode", "step"),
        "lambda_schedule": dict(advantage.get("lambda_schedule", {}) or {}),
        **settings["ppo"],
    }
    return copy.deepcopy(
        {
            "num_steps_per_env": settings["rollout_steps"],
            "obs_groups": settings.get("obs_groups", DEFAULT_OBS_GROUPS),
            "algorithm": algorithm,
            "actor": settings["actor"],
            "critic": settings["critic"],
            "multi_gpu": None,
        }
    )


def fingerprint(settings: Mapping[str, Any]) -> str:
    """A hash of what a resumed run must share with the original (all but RESUMABLE_CHANGES)."""
    kept = {k: v for k, v in settings.items() if k not in RESUMABLE_CHANGES}
    return hashlib.sha256(json.dumps(kept, sort_keys=True, default=str).encode()).hexdigest()[:16]
