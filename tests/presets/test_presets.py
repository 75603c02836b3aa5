"""The one "preset name or YAML path" rule: resolution order and its one-line errors."""

from __future__ import annotations

import pytest

from warehouse_mj.errors import UserError
from warehouse_mj.presets import ENVIRONMENT, NEAR_MISS, RANDOMIZATION, SHIPPED_DIR, PresetKind, load_preset


def test_the_shipped_presets_by_kind():
    assert NEAR_MISS.names() == ("day_shift", "default", "night_shift")
    assert RANDOMIZATION.names() == ("nominal", "none", "rated", "reality_gap", "sim2real")
    assert ENVIRONMENT.names() == ()


def test_a_name_means_the_shipped_preset():
    preset = load_preset(NEAR_MISS, "day_shift")
    assert preset.name == "day_shift"
    assert preset.source == str(SHIPPED_DIR / "nearmiss" / "day_shift.yaml")
    assert preset.values["ttc_limit_s"] == 3.0


def test_a_name_wins_over_a_file_of_that_name_and_a_path_means_the_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "default").write_text("alpha: 9\n")
    assert load_preset(NEAR_MISS, "default").values["alpha"] == 1.0
    mine = load_preset(NEAR_MISS, "./default")
    assert mine == ("default", {"alpha": 9}, "default")
    (tmp_path / "site").write_text("alpha: 2\n")  # a bare word that is a file is a path too
    assert load_preset(NEAR_MISS, "site").values == {"alpha": 2}


def test_an_empty_file_is_an_empty_mapping(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_text("# nothing but a comment\n")
    assert load_preset(RANDOMIZATION, path) == ("empty", {}, str(path))


def test_a_kind_can_keep_its_presets_anywhere(tmp_path):
    training = PresetKind("training", tmp_path)
    (tmp_path / "ppo.yaml").write_text("learning_rate: 0.001\n")
    assert training.names() == ("ppo",)
    assert load_preset(training, "ppo").values == {"learning_rate": 0.001}
    with pytest.raises(UserError, match=r"^unknown training preset 'sac'; choose one of ppo or give a path"):
        load_preset(training, "sac")


@pytest.mark.parametrize(
    ("kind", "text", "message"),
    [
        (NEAR_MISS, "weekend", "unknown near-miss preset 'weekend'; choose one of day_shift, default, night_shift or"),
        (RANDOMIZATION, "chaos", "unknown randomization preset 'chaos'; choose one of nominal, none, rated,"),
        (ENVIRONMENT, "mine", "unknown environment preset 'mine'; give a path to a YAML file"),
        (NEAR_MISS, "absent.yaml", "cannot read near-miss file absent.yaml: No such file or directory"),
        (RANDOMIZATION, "folder/absent", "cannot read randomization file folder/absent: No such file"),
        (NEAR_MISS, "two\nlines", r"unknown near-miss preset 'two\nlines'"),
    ],
)
def test_names_and_paths_that_lead_nowhere(kind, text, message):
    with pytest.raises(UserError) as info:
        load_preset(kind, text)
    assert str(info.value).startswith(message)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("alpha: [1, 2\n", "near-miss file {path} is not valid YAML: expected ',' or ']', but got '<stream end>' at"),
        ("- 1\n- 2\n", "{path}: expected a mapping of near-miss settings at the top level, got list"),
        ("just words\n", "{path}: expected a mapping of near-miss settings at the top level, got str"),
        (b"\xff\xfe", "near-miss file {path} is not UTF-8 text"),
    ],
)
def test_files_that_are_not_a_yaml_mapping(tmp_path, content, message):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(UserError) as info:
        load_preset(NEAR_MISS, path)
    assert str(info.value).startswith(message.format(path=path))
    assert "\n" not in str(info.value)


def test_a_folder_is_not_a_file(tmp_path):
    with pytest.raises(UserError, match=r"cannot read near-miss file .*: Is a directory"):
        load_preset(NEAR_MISS, str(tmp_path) + "/")
