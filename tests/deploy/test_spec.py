"""The deploy block an export records: what it holds and how a malformed one is refused."""

from __future__ import annotations

import pytest

from warehouse_mj.deploy import DeploySpec, ScanDefinition
from warehouse_mj.errors import UserError
from warehouse_mj.observation import PROPRIO_FIELDS, SCAN_STACK


def test_the_block_is_the_robots_mjcf(robot):
    spec = DeploySpec.from_robot(robot)
    assert spec.scan == ScanDefinition(
        robot.lidar_beams,
        robot.lidar_angle_min_rad,
        robot.lidar_angle_increment_rad,
        robot.lidar_range_min_m,
        robot.lidar_range_max_m,
        robot.lidar_no_return_m,
        SCAN_STACK,
    )
    assert (spec.scan.beam_angles_rad() == robot.beam_angles_rad()).all()
    assert spec.max_linear_speed_mps == robot.max_linear_speed_mps
    assert spec.max_angular_speed_radps == robot.max_angular_speed_radps
    assert spec.action_low == (0.0, -robot.max_angular_speed_radps)
    assert spec.action_high == (robot.max_linear_speed_mps, robot.max_angular_speed_radps)
    data = spec.to_dict()
    assert data["proprio_fields"] == list(PROPRIO_FIELDS)
    assert DeploySpec.from_dict(data, "x.onnx") == spec


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda d: d.pop("scan"), "lacks 'scan'"),
        (lambda d: d["scan"].pop("range_max_m"), "lacks 'range_max_m'"),
        (lambda d: d["scan"].update(beams=360.5), "expected an integer"),
        (lambda d: d["scan"].update(beams=float("inf")), "expected an integer"),
        (lambda d: d["scan"].update(range_min_m=20.0), "range_min_m < range_max_m"),
        (lambda d: d["scan"].update(no_return_m=5.0), "no_return_m must be <= 0"),
        (lambda d: d["scan"].update(angle_increment_rad=0.0), "angle_increment_rad is 0"),
        (lambda d: d.update(max_linear_speed_mps=0.0), "speed limits"),
        (lambda d: d.update(action_low=[0.0]), "two finite"),
        (lambda d: d.update(action_low=[2.0, 0.0]), "low < high"),
        (lambda d: d.update(proprio_fields=["a"]), "proprioception"),
        (lambda d: d.update(scan="x"), "x"),
    ],
)
def test_malformed_blocks_are_one_line_errors(robot, edit, match):
    data = DeploySpec.from_robot(robot).to_dict()
    edit(data)
    with pytest.raises(UserError, match=match) as info:
        DeploySpec.from_dict(data, "policy.onnx")
    assert str(info.value).startswith("policy.onnx: bad deploy metadata") and "\n" not in str(info.value)
