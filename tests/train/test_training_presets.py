"""The shipped training presets load through the one preset loader, and say what they are."""

from __future__ import annotations

import pytest
import yaml

from warehouse_mj.errors import UserError
from warehouse_mj_train.presets import PRESETS_DIR, TRAINING, load_training_preset
from warehouse_mj_train.settings import rsl_rl_config


def _raw(*names: str) -> list[dict]:
    """The presets' YAML as written, before the loader fills anything in."""
    return [yaml.safe_load((PRESETS_DIR / f"{name}.yaml").read_text()) for name in names]


def _assert_same_but(presets: list[dict], differing: set[str]) -> None:
    """The presets hold the same top-level keys and agree on all but ``differing``."""
    first, *others = presets
    for other in others:
        assert set(other) == set(first)
        for key in set(first) - differing:
            assert other[key] == first[key], key


@pytest.mark.parametrize(
    "name, mode, reward_weight",
    [
        ("near_miss", "step", 0.0),
        ("near_miss_gae", "gae", 0.0),
        ("binary", "off", 0.0),
        ("reward_shaped", "off", 0.5),
        ("near_miss_day_shift", "step", 0.0),
        ("near_miss_night_shift", "step", 0.0),
        ("near_miss_student", "step", 0.0),
        ("binary_student", "off", 0.0),
        ("near_miss_tracked_student", "step", 0.0),
        ("near_miss_student_rated", "step", 0.0),
        ("near_miss_student_rated_plain", "step", 0.0),
        ("near_miss_student_rated_anchored", "step", 0.0),
        ("binary_student_rated", "off", 0.0),
        ("binary_student_rated_anchored", "off", 0.0),
        ("near_miss_curriculum", "step", 0.0),
    ],
)
def test_every_shipped_preset_loads_as_documented(name, mode, reward_weight):
    assert name in TRAINING.names()
    settings = load_training_preset(name)
    assert settings["preset"] == name
    assert settings["near_miss_advantage"]["mode"] == mode
    assert settings["env"]["near_miss_reward_weight"] == reward_weight
    assert settings["actor"]["range_max_m"] == 12.0  # filled from the robot's MJCF
    cfg = rsl_rl_config(settings)
    assert cfg["algorithm"]["class_name"] == "warehouse_mj_train.ppo:NearMissPPO"
    if mode == "off":
        assert cfg["algorithm"]["lambda_schedule"]["lambda_max"] == 0.0


def test_the_presets_differ_only_in_the_near_miss_term():
    near_miss, binary, gae = _raw("near_miss", "binary", "near_miss_gae")
    for key in ("env", "envs", "rollout_steps", "iterations", "ppo", "actor", "critic"):
        assert near_miss[key] == binary[key] == gae[key], key
    assert {**gae["near_miss_advantage"], "mode": "step"} == near_miss["near_miss_advantage"]


@pytest.mark.parametrize(
    "pair",
    [
        ("near_miss_student", "binary_student"),
        ("near_miss_student_rated", "binary_student_rated"),
        ("near_miss_student_rated_anchored", "binary_student_rated_anchored"),
    ],
)
def test_the_student_ablation_differs_only_in_the_near_miss_term(pair):
    near_miss, binary = _raw(*pair)
    _assert_same_but([near_miss, binary], {"description", "near_miss_advantage"})
    assert binary["near_miss_advantage"]["lambda_schedule"]["lambda_max"] == 0.0


def test_the_tracked_student_differs_from_near_miss_student_only_in_its_teacher():
    student, tracked = _raw("near_miss_student", "near_miss_tracked_student")
    _assert_same_but([student, tracked], {"description", "distill"})
    assert {**tracked["distill"], "teacher": "privileged_dwa"} == student["distill"]


def test_the_rated_students_differ_from_near_miss_student_in_the_drive_alone():
    student, rated, plain = _raw("near_miss_student", "near_miss_student_rated", "near_miss_student_rated_plain")
    _assert_same_but([student, rated, plain], {"description", "env", "distill", "iterations"})
    assert rated["env"]["randomization"] == plain["env"]["randomization"] == "rated"
    assert rated["env"]["observation"] == {**student["env"]["observation"], "drive_history_steps": 5}
    assert plain["env"]["observation"] == student["env"]["observation"]  # the control: no drive history
    assert rated["distill"] == plain["distill"]
    assert rated["distill"]["teacher_settings"] == {**student["distill"]["teacher_settings"], "drive_from_draws": True}
    assert {k: v for k, v in rated["env"].items() if k not in ("randomization", "observation")} == {
        k: v for k, v in student["env"].items() if k not in ("randomization", "observation")
    }


def test_the_anchored_student_differs_from_near_miss_student_rated_in_the_anchor_alone():
    rated, anchored = _raw("near_miss_student_rated", "near_miss_student_rated_anchored")
    _assert_same_but([rated, anchored], {"description", "distill"})
    assert "anchor_learning_rate" not in rated["distill"] and anchored["distill"]["anchor_learning_rate"] > 0
    assert {k: v for k, v in anchored["distill"].items() if k != "anchor_learning_rate"} == rated["distill"]


def test_the_operator_presets_differ_from_near_miss_only_in_the_near_miss_preset():
    (near_miss,) = _raw("near_miss")
    for shift in ("day_shift", "night_shift"):
        (preset,) = _raw(f"near_miss_{shift}")
        assert preset["env"] == {**near_miss["env"], "near_miss": shift}
        _assert_same_but([near_miss, preset], {"env", "description"})
        assert load_training_preset(f"near_miss_{shift}")["env"]["near_miss"] == shift


def test_overrides_and_yaml_s_bare_off(tmp_path):
    settings = load_training_preset("near_miss", envs=8, iterations=3, seed=4, randomization="nominal")
    assert (settings["envs"], settings["iterations"], settings["seed"]) == (8, 3, 4)
    assert settings["env"]["randomization"] == "nominal"
    text = (PRESETS_DIR / "binary.yaml").read_text().replace('mode: "off"', "mode: off")
    (tmp_path / "bare.yaml").write_text(text)
    with pytest.raises(UserError, match='write "off" in quotes'):
        load_training_preset(str(tmp_path / "bare.yaml"))
    (contradicting,) = _raw("near_miss")
    contradicting["actor"]["range_max_m"] = 10.0
    (tmp_path / "range.yaml").write_text(yaml.safe_dump(contradicting))
    with pytest.raises(UserError, match="range_max_m"):
        load_training_preset(str(tmp_path / "range.yaml"))


def test_the_people_behaviour_is_always_in_the_settings_and_the_fingerprint():
    from warehouse_mj_train.settings import fingerprint

    default = load_training_preset("near_miss")
    oblivious = load_training_preset("near_miss", people="oblivious")
    assert default["env"]["people_behaviour"] == "mixed"
    assert oblivious["env"]["people_behaviour"] == "oblivious"
    assert fingerprint(default) != fingerprint(oblivious)
    with pytest.raises(UserError, match="unknown people behaviour 'sleepy'"):
        load_training_preset("near_miss", people="sleepy")


@pytest.mark.parametrize(
    "change, message",
    [
        ({"schedule": "adaptiv"}, "ppo.schedule must be one of adaptive, fixed, got 'adaptiv'"),
        ({"learning_rate": 0}, "ppo.learning_rate must be a positive number, got 0"),
        ({"desired_kl": "small"}, "ppo.desired_kl must be a positive number, got 'small'"),
        ({"schedule": "adaptive", "desired_kl": None}, "ppo.schedule adaptive needs ppo.desired_kl"),
    ],
)
def test_a_step_size_rsl_rl_would_misread_is_refused(tmp_path, change, message):
    """rsl-rl adapts the step only for schedule == "adaptive": a typo would silently train at a fixed rate."""
    (preset,) = _raw("near_miss")
    preset["ppo"].update(change)
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(preset))
    with pytest.raises(UserError, match=message):
        load_training_preset(str(tmp_path / "bad.yaml"))
    preset["ppo"].update({"schedule": "fixed", "desired_kl": None, "learning_rate": 1e-3})
    (tmp_path / "fixed.yaml").write_text(yaml.safe_dump(preset))
    assert load_training_preset(str(tmp_path / "fixed.yaml"))["ppo"]["schedule"] == "fixed"
