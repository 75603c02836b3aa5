"""Training presets: YAML files in the top-level ``training/presets/`` folder, or a user's copy.

A preset is a whole run's settings (``warehouse_mj_train.settings``); the shipped ones are
``near_miss`` (the method), ``binary`` (lambda = 0, the clean ablation) and ``reward_shaped`` (the
penalty in the reward). They are read by the project's one preset loader
(``warehouse_mj.presets.load_preset``), so a name or a path resolve and fail as every other preset.
The folder sits beside the package in a checkout (``make venv`` installs the project editable).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from warehouse_mj.densities import DEFAULT_PEOPLE_BEHAVIOUR
from warehouse_mj.presets import PresetKind, load_preset
from warehouse_mj_train import settings as run_settings

PRESETS_DIR = Path(__file__).resolve().parent.parent / "training" / "presets"
TRAINING = PresetKind("training", PRESETS_DIR)


def load_training_preset(name_or_path: str | Path, **overrides: Any) -> dict[str, Any]:
    """A preset's validated settings with command-line ``overrides`` applied (None means: keep the preset's).

    Overrides: ``envs``, ``iterations``, ``seed`` (top level), ``randomization`` and ``people`` (the
    env's ``randomization`` and ``people_behaviour``). The people's behaviour is always written
    into the settings (the preset's, else the default mix), so that it is in the run's
    fingerprint and a resumed run cannot change it by a change of default.
    """
    preset = load_preset(TRAINING, name_or_path)
    values = dict(preset.values)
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
    settings = run_settings.validate(values, preset.source)
    settings["preset"] = preset.name
    return settings
