"""The DDPG baseline's run settings: a preset with ``algorithm: ddpg``, validated with one-line errors.

A DDPG preset (``training/presets/ddpg_binary.yaml``) shares with the PPO presets what makes the
comparison fair, and checks it with the same code (``warehouse_mj_train.settings``): the ``env``
block (layouts, density, randomization, people, reward weights), ``envs``, ``seed``,
``torch_threads`` and the scan encoder's keys. The rest is its own:

- ``algorithm: ddpg`` (what makes ``warehouse-mj train`` run ``warehouse_mj_train.ddpg``);
- ``minutes``: the wall-clock budget, counted across ``--resume`` stretches (``--minutes``
  overrides it; like PPO's ``iterations`` it may change on resume);
- ``env_steps`` (optional): an environment-step budget as well; the run ends at whichever of the
  two comes first. The preset gives it the PPO presets' budget (iterations x envs x
  rollout_steps), so that the two algorithms are compared on the same experience, and sizes its
  gradient steps so that the hour is enough for them; ``minutes`` then only caps a slow machine;
- ``checkpoint_minutes``: training minutes between checkpoints (``--checkpoint-minutes``);
- ``ddpg``: Stable-Baselines3 DDPG's arguments, all required (``DDPG_KEYS``; ``action_noise_std``
  is the std of SB3's ``NormalActionNoise`` in its [-1, 1] action units). SB3 counts
  ``train_freq`` in calls of the vectorised ``step``, each of which adds ``envs`` transitions, and
  ``gradient_steps: -1`` means one gradient step per transition collected;
- ``network``: the actor's and critic's MLP (``hidden_dims``, ``activation``) and the features
  extractor (``obs_normalization`` and ScanModel's ``encoder_*`` / ``near_field_m`` keys,
  ``range_max_m`` from the robot's MJCF), see ``warehouse_mj_train.sb3_models``.

``validate`` builds the encoder once so that a stride or pool size that does not divide the
scan is refused here, naming the key, rather than when the run starts.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

from warehouse_mj import validation
from warehouse_mj.errors import UserError
from warehouse_mj_train import settings as run_settings

ALGORITHM = "ddpg"
TOP_LEVEL_KEYS = (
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
    "ddpg",
    "network",
)
_OPTIONAL = ("preset", "description", "seed", "env_steps")
DDPG_KEYS = (
    "learning_rate",
    "buffer_size",
    "batch_size",
    "tau",
    "gamma",
    "learning_starts",
    "train_freq",
    "gradient_steps",
    "action_noise_std",
)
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


def _check_ddpg(block: Mapping[str, Any], source: str) -> None:
    where = f"{source}: ddpg"
    unknown = sorted(set(block) - set(DDPG_KEYS))
    if unknown:
        raise UserError(f"{where}: unknown setting {unknown[0]!r}; known: {', '.join(DDPG_KEYS)}")
    missing = [k for k in DDPG_KEYS if k not in block]
    if missing:
        raise UserError(f"{where}: missing setting {missing[0]!r}")
    validation.positive(block["learning_rate"], "learning_rate", where)
    validation.bounded(block["tau"], "tau", where, low=0.0, high=1.0, low_open=True)
    validation.bounded(block["gamma"], "gamma", where, low=0.0, high=1.0)
    validation.non_negative(block["action_noise_std"], "action_noise_std", where)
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
    """A checked deep copy of a DDPG preset's settings; one-line UserError naming the first bad key."""
    if not isinstance(settings, Mapping):
        raise UserError(f"{source}: expected a mapping of training settings, got {type(settings).__name__}")
    unknown = sorted(set(settings) - set(TOP_LEVEL_KEYS))
    if unknown:
        raise UserError(
            f"{source}: unknown setting {unknown[0]!r} for a ddpg preset; known: {', '.join(TOP_LEVEL_KEYS)}"
        )
    missing = [k for k in TOP_LEVEL_KEYS if k not in settings and k not in _OPTIONAL]
    if missing:
        raise UserError(f"{source}: missing training setting {missing[0]!r}")
    if settings["algorithm"] != ALGORITHM:
        raise UserError(f"{source}: algorithm must be {ALGORITHM}, got {settings['algorithm']!r}")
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
    for key in ("env", "ddpg", "network"):
        if not isinstance(out[key], dict):
            raise UserError(f"{source}: {key} must be a mapping, got {type(out[key]).__name__}")
    run_settings.check_env(out["env"], out["seed"], source)
    _check_ddpg(out["ddpg"], source)
    _check_network(out["network"], source)
    batch = out["ddpg"]["batch_size"]
    if batch > out["ddpg"]["buffer_size"]:
        raise UserError(f"{source}: ddpg.batch_size ({batch}) exceeds ddpg.buffer_size ({out['ddpg']['buffer_size']})")
    return out


__all__ = ["ALGORITHM", "DDPG_KEYS", "ENCODER_KEYS", "NETWORK_KEYS", "TOP_LEVEL_KEYS", "validate"]
