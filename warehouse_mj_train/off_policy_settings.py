"""The off-policy baselines' run settings: a preset with ``algorithm: ddpg``, ``td3`` or ``sac``, validated.

DDPG is the paper's binary baseline (``training/presets/ddpg_binary.yaml``); TD3 and SAC
(``td3_binary.yaml``, ``sac_binary.yaml``) are Stable-Baselines3's two successors to it, the check
that a result of DDPG's is not DDPG's alone. An off-policy preset shares with the PPO presets what
makes the comparison fair, and checks it with the same code (``warehouse_mj_train.settings``): the
``env`` block (layouts, density, randomization, people, reward weights), ``envs``, ``seed``,
``torch_threads`` and the scan encoder's keys. The rest is its own:

- ``algorithm``: ``ddpg``, ``td3`` or ``sac`` (what makes ``warehouse-mj train`` run
  ``warehouse_mj_train.off_policy``);
- ``minutes``: the wall-clock budget, counted across ``--resume`` stretches (``--minutes``
  overrides it; like PPO's ``iterations`` it may change on resume);
- ``env_steps`` (optional): an environment-step budget as well; the run ends at whichever of the
  two comes first. The presets give it the PPO presets' budget (iterations x envs x
  rollout_steps), so that the algorithms are compared on the same experience, and size their
  gradient steps so that the hour is enough for them; ``minutes`` then only caps a slow machine;
- ``checkpoint_minutes``: training minutes between checkpoints (``--checkpoint-minutes``);
- a block named after the algorithm (``ddpg:``, ``td3:`` or ``sac:``): Stable-Baselines3's
  arguments, all required (``ALGORITHM_KEYS``). ``action_noise_std`` (DDPG and TD3) is the std of
  SB3's ``NormalActionNoise`` in its [-1, 1] action units; SAC explores by its own stochastic
  policy, with ``ent_coef`` (``auto``: learned, towards ``target_entropy``, ``auto``: minus the
  action dimension) instead. SB3 counts ``train_freq`` in calls of the vectorised ``step``, each
  of which adds ``envs`` transitions, and ``gradient_steps: -1`` means one gradient step per
  transition collected;
- ``network``: the actor's and critic's MLP (``hidden_dims``, ``activation``) and the features
  extractor (``obs_normalization`` and ScanModel's ``encoder_*`` / ``near_field_m`` keys,
  ``range_max_m`` from the robot's MJCF), see ``warehouse_mj_train.sb3_models``.

``validate`` builds the encoder once so that a stride or pool size that does not divide the
scan is refused here, naming the key, rather than when the run starts.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from typing import Any

from warehouse_mj import validation
from warehouse_mj.errors import UserError
from warehouse_mj_train import settings as run_settings

ALGORITHMS = ("ddpg", "td3", "sac")
_SHARED_TOP_LEVEL_KEYS = (
    "algorithm",
    "preset",
    "description",
    "env",
    "envs",
    "minutes",
    "env_steps",
    "checkpoint_minutes",
    "torch_threads",
    "seed",
    "network",
)
_OPTIONAL = ("preset", "description", "seed", "env_steps")
_SHARED_KEYS = (
    "learning_rate",
    "buffer_size",
    "batch_size",
    "tau",
    "gamma",
    "learning_starts",
    "train_freq",
    "gradient_steps",
)
# Each algorithm's block: SB3's arguments of that name (see the module docstring).
ALGORITHM_KEYS: dict[str, tuple[str, ...]] = {
    "ddpg": (*_SHARED_KEYS, "action_noise_std"),
    "td3": (*_SHARED_KEYS, "action_noise_std", "policy_delay", "target_policy_noise", "target_noise_clip"),
    "sac": (*_SHARED_KEYS, "ent_coef", "target_entropy"),
}


def top_level_keys(algorithm: str) -> tuple[str, ...]:
    """The settings an ``algorithm`` preset may hold: the shared ones and its own block."""
    return (*_SHARED_TOP_LEVEL_KEYS, algorithm)


NETWORK_KEYS = ("hidden_dims", "activation", "obs_normalization")
ENCODER_KEYS = (
    "encoder_channels",
    "encoder_kernel",
    "encoder_stride",
    "encoder_pool_bins",
    "encoder_features",
    "near_field_m",
    "range_max_m",
)  # ScanModel's encoder arguments, handed to warehouse_mj_train.sb3_models.ScanFeaturesExtractor


def _positive_ints(value: object, field: str, source: str) -> list[int]:
    if not isinstance(value, list) or not value or not all(validation.is_count(v, 1) for v in value):
        raise UserError(f"{source}: {field} must be a non-empty list of positive integers, got {value!r}")
    return [int(v) for v in value]


def _auto_or(value: object, key: str, where: str, check: Callable[[object, str, str], object], rule: str) -> None:
    """``auto`` (SB3's own choice) or a number that ``check`` accepts; the error names both."""
    if value == "auto":
        return
    try:
        check(value, key, where)
    except UserError:
        raise UserError(f"{where}: {key} must be auto or {rule}, got {value!r}") from None


def _check_algorithm(algorithm: str, block: Mapping[str, Any], source: str) -> None:
    where = f"{source}: {algorithm}"
    keys = ALGORITHM_KEYS[algorithm]
    unknown = sorted(set(block) - set(keys))
    if unknown:
        raise UserError(f"{where}: unknown setting {unknown[0]!r}; known: {', '.join(keys)}")
    missing = [k for k in keys if k not in block]
    if missing:
        raise UserError(f"{where}: missing setting {missing[0]!r}")
    validation.positive(block["learning_rate"], "learning_rate", where)
    validation.bounded(block["tau"], "tau", where, low=0.0, high=1.0, low_open=True)
    validation.bounded(block["gamma"], "gamma", where, low=0.0, high=1.0)
    if "action_noise_std" in block:
        validation.non_negative(block["action_noise_std"], "action_noise_std", where)
    if algorithm == "td3":
        validation.count(block["policy_delay"], "policy_delay", where, minimum=1)
        validation.non_negative(block["target_policy_noise"], "target_policy_noise", where)
        validation.non_negative(block["target_noise_clip"], "target_noise_clip", where)
    if algorithm == "sac":
        _auto_or(block["ent_coef"], "ent_coef", where, validation.positive, "a positive number")
        _auto_or(block["target_entropy"], "target_entropy", where, validation.finite_number, "a finite number")
    for key in ("buffer_size", "batch_size", "train_freq"):
        validation.count(block[key], key, where, minimum=1)
    validation.count(block["learning_starts"], "learning_starts", where)
    steps = block["gradient_steps"]
    if not (validation.is_count(steps, 1) or (validation.is_count(steps, -1) and steps == -1)):
        raise UserError(
            f"{where}: gradient_steps must be -1 (one per transition collected) or a positive integer, got {steps!r}"
        )


def _check_network(network: dict[str, Any], source: str) -> None:
    where = f"{source}: network"
    known = (*NETWORK_KEYS, *ENCODER_KEYS)
    unknown = sorted(set(network) - set(known))
    if unknown:
        raise UserError(f"{where}: unknown setting {unknown[0]!r}; known: {', '.join(known)}")
    if "hidden_dims" not in network:
        raise UserError(f"{where}: missing setting 'hidden_dims'")
    _positive_ints(network["hidden_dims"], "network.hidden_dims", source)
    if "encoder_channels" in network:
        _positive_ints(network["encoder_channels"], "network.encoder_channels", source)
    for key in ("encoder_kernel", "encoder_stride", "encoder_pool_bins", "encoder_features"):
        if key in network:
            validation.count(network[key], key, where, minimum=1)
    if not isinstance(network.get("obs_normalization", True), bool):
        raise UserError(f"{where}: obs_normalization must be true or false, got {network['obs_normalization']!r}")
    near = network.get("near_field_m", 2.0)
    if near is not None:
        validation.non_negative(near, "near_field_m", where)
    run_settings.fill_range_max(network, "network", source)
    from rsl_rl.utils import resolve_nn_activation

    from warehouse_mj.observation import SCAN_STACK
    from warehouse_mj.robot import load_robot_spec
    from warehouse_mj_train.models import ScanEncoder

    try:
        resolve_nn_activation(str(network.get("activation", "elu")))
    except (ValueError, KeyError) as exc:
        raise UserError(f"{where}: activation: {exc}") from None
    encoder = {k.removeprefix("encoder_"): v for k, v in network.items() if k.startswith("encoder_")}
    encoder = {{"features": "feature_dim", "kernel": "kernel_size"}.get(k, k): v for k, v in encoder.items()}
    try:
        ScanEncoder(
            SCAN_STACK,
            load_robot_spec().lidar_beams,
            activation=str(network.get("activation", "elu")),
            near_field_m=near,
            range_max_m=network["range_max_m"],
            **encoder,
        )
    except (TypeError, ValueError) as exc:
        raise UserError(f"{where}: {exc}") from None


def validate(settings: Mapping[str, Any], source: str) -> dict[str, Any]:
    """A checked deep copy of an off-policy preset's settings; one-line UserError naming the first bad key."""
    if not isinstance(settings, Mapping):
        raise UserError(f"{source}: expected a mapping of training settings, got {type(settings).__name__}")
    algorithm = settings.get("algorithm")
    if algorithm not in ALGORITHMS:
        raise UserError(f"{source}: algorithm must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    known = top_level_keys(algorithm)
    unknown = sorted(set(settings) - set(known))
    if unknown:
        raise UserError(f"{source}: unknown setting {unknown[0]!r} for a {algorithm} preset; known: {', '.join(known)}")
    missing = [k for k in known if k not in settings and k not in _OPTIONAL]
    if missing:
        raise UserError(f"{source}: missing training setting {missing[0]!r}")
    out = copy.deepcopy(dict(settings))
    out.setdefault("seed", 0)
    out.setdefault("description", "")
    for key in ("envs", "torch_threads"):
        validation.count(out[key], key, source, minimum=1)
    validation.count(out["seed"], "seed", source)
    validation.positive(out["minutes"], "minutes", source)
    if out.get("env_steps") is not None:
        validation.count(out["env_steps"], "env_steps", source, minimum=1)
    validation.positive(out["checkpoint_minutes"], "checkpoint_minutes", source)
    for key in ("env", algorithm, "network"):
        if not isinstance(out[key], dict):
            raise UserError(f"{source}: {key} must be a mapping, got {type(out[key]).__name__}")
    run_settings.check_env(out["env"], out["seed"], source)
    _check_algorithm(algorithm, out[algorithm], source)
    _check_network(out["network"], source)
    block = out[algorithm]
    if block["batch_size"] > block["buffer_size"]:
        raise UserError(
            f"{source}: {algorithm}.batch_size ({block['batch_size']}) exceeds "
            f"{algorithm}.buffer_size ({block['buffer_size']})"
        )
    return out


__all__ = ["ALGORITHMS", "ALGORITHM_KEYS", "ENCODER_KEYS", "NETWORK_KEYS", "top_level_keys", "validate"]
