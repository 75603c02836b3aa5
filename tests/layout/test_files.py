from __future__ import annotations

import json

import mujoco
import pytest

from warehouse_mj import assets
from warehouse_mj.errors import UserError
from warehouse_mj.layout import PRESETS, generate_layout, load_layout
from warehouse_mj.layout.files import write_layout


@pytest.fixture(scope="module")
def written(tmp_path_factory, robot):
    layout = generate_layout(PRESETS["medium"], 7, robot, preset="medium")
    out = tmp_path_factory.mktemp("layout")
    return layout, write_layout(layout, robot, out)


def test_xml_opens_alone_with_the_robot_inside(written):
    _, files = written
    model = mujoco.MjModel.from_xml_path(str(files.xml))
    rangefinders = [i for i in range(model.nsensor) if model.sensor_type[i] == mujoco.mjtSensor.mjSENS_RANGEFINDER]
    assert len(rangefinders) == 360
    assert {model.sensor(i).name for i in rangefinders} == {assets.lidar_name(k) for k in range(360)}
    assert [model.actuator(i).name for i in range(model.nu)] == ["left_wheel", "right_wheel"]
    assert "<include" not in files.xml.read_text()


def test_robot_starts_at_the_first_candidate(written, robot):
    layout, files = written
    model = mujoco.MjModel.from_xml_path(str(files.xml))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(assets.HOME_KEYFRAME).id)
    first = layout.candidates[0]
    assert data.qpos[0] == pytest.approx(first.x_m) and data.qpos[1] == pytest.approx(first.y_m)


def test_json_has_everything_and_loads_back(written):
    layout, files = written
    doc = json.loads(files.json.read_text())
    for key in ("bounds_m", "boxes", "aisles", "intersections", "agv_tracks", "candidates", "occupancy"):
        assert doc[key], key
    assert doc["occupancy"]["resolution_m"] == pytest.approx(0.05)
    assert load_layout(files.json.parent).to_json() == layout.to_json()


def test_map_is_a_png(written):
    _, files = written
    assert files.map.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_load_layout_errors_are_clear(tmp_path):
    with pytest.raises(UserError, match="no layout file"):
        load_layout(tmp_path)
    (tmp_path / "layout.json").write_text("{not json")
    with pytest.raises(UserError, match=r"not a valid layout\.json"):
        load_layout(tmp_path)
    (tmp_path / "layout.json").write_text('{"format": "other"}')
    with pytest.raises(UserError, match=r"not a valid layout\.json"):
        load_layout(tmp_path)


def test_out_must_be_a_folder(tmp_path, robot):
    target = tmp_path / "file"
    target.write_text("x")
    with pytest.raises(UserError, match="not a folder"):
        write_layout(generate_layout(PRESETS["small"], 1, robot), robot, target)
