"""Training presets: YAML files in the top-level ``training/presets/`` folder, or a user's copy.

A preset is a whole run's settings; the shipped ones are ``near_miss`` (the method), ``binary``
(lambda = 0, the clean ablation) and ``reward_shaped`` (the penalty in the reward), PPO presets
(``warehouse_mj_train.settings``), and ``ddpg_binary``, the paper's binary DDPG baseline, with
``td3_binary`` and ``sac_binary`` beside it, whose ``algorithm`` key (``ddpg``, ``td3``, ``sac``)
sends them to their own settings (``warehouse_mj_train.off_policy_settings``). They
are read by the project's one preset loader (``warehouse_mj.presets.load_preset``), so a name or a
path resolve and fail as every other preset. The folder sits beside the package in a checkout
(``make venv`` installs the project editable).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from warehouse_mj.densities import DEFAULT_PEOPLE_BEHAVIOUR
from warehouse_mj.errors import UserError
from warehouse_mj.presets import PresetKind, load_preset
from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.off_policy_settings import ALGORITHMS as OFF_POLICY  # SB3's: warehouse_mj_train.off_policy

PRESETS_DIR = Path(__file__).resolve().parent.parent / "training" / "presets"
TRAINING = PresetKind("training", PRESETS_DIR)


ALGORITHMS = ("ppo", *OFF_POLICY)
# Each algorithm's budget: the one override of the two that applies to its presets.
_BUDGET = {"ppo": "iterations", **dict.fromkeys(OFF_POLICY, "minutes")}


def load_training_preset(name_or_path: str | Path, **overrides: Any) -> dict[str, Any]:
    """A preset's validated settings with command-line ``overrides`` applied (None means: keep the preset's).

    Overrides: ``envs``, ``seed`` and the budget (``iterations`` for a PPO preset, ``minutes``
    for a DDPG one: the other is refused with one line) at the top level; ``randomization`` and
    ``people`` (the env's ``randomization`` and ``people_behaviour``). The people's behaviour is
    always written into the settings (the preset's, else the default mix), so that it is in the
    run's fingerprint and a resumed run cannot change it by a change of default. The preset's
    ``algorithm`` (default ``ppo``) chooses the validation.
    """
    preset = load_preset(TRAINING, name_or_path)
    values = dict(preset.values)
    algorithm = values.get("algorithm", "ppo")
    if algorithm not in ALGORITHMS:
        raise UserError(f"{preset.source}: algorithm must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    for budget in set(_BUDGET.values()) - {_BUDGET[algorithm]}:
        if overrides.pop(budget, None) is not None:
            raise UserError(f"{preset.name} is a {algorithm} preset: its budget is {_BUDGET[algorithm]}, not {budget}")
    env = dict(values.get("env") or {}) if isinstance(values.get("env"), dict) else values.get("env")
    randomization = overrides.pop("randomization", None)
    people = overrides.pop("people", None)
    if isinstance(env, dict):
        if randomization is not None:
            env["randomization"] = randomization
        if people is not None:
            env["people_behaviour"] = people
        env.setdefault("people_behaviour", DEFAULT_PEOPLE_BEHAVIOUR)
        values["env"] = env
    for key, value in overrides.items():
        if value is not None:
            values[key] = value
    if algorithm in OFF_POLICY:
        from warehouse_mj_train import off_policy_settings

        settings = off_policy_settings.validate(values, preset.source)
    else:
        settings = run_settings.validate(values, preset.source)
    settings["preset"] = preset.name
    return settings
