"""A robot's LaserScan read onto the policy's beams: no return, nearest beam, coverage."""

from __future__ import annotations

import math

import numpy as np
import pytest

from warehouse_mj.deploy import LaserScan, ScanDefinition, ScanResampler
from warehouse_mj.deploy.laserscan import mark_no_return, nearest_beams
from warehouse_mj.errors import UserError


@pytest.fixture(scope="module")
def target(robot) -> ScanDefinition:
    return ScanDefinition.from_robot(robot)


def scan_of(angles_rad: np.ndarray, ranges_by_angle, **limits) -> LaserScan:
    """A LaserScan whose beam k reads ranges_by_angle(angle of beam k)."""
    return LaserScan(ranges_by_angle(angles_rad), float(angles_rad[0]), float(angles_rad[1] - angles_rad[0]), **limits)


def bearing_ranges(angles_rad: np.ndarray) -> np.ndarray:
    """A test pattern: the range encodes the beam's bearing in whole degrees (0.5 m ... 10.5 m)."""
    return 0.5 + np.round(np.degrees(np.mod(angles_rad, 2 * math.pi))) % 360 / 36.0


def test_the_policys_own_layout_is_read_as_is(target):
    angles = target.beam_angles_rad()
    ranges = bearing_ranges(angles)
    out = ScanResampler(target)(LaserScan(ranges, target.angle_min_rad, target.angle_increment_rad))
    assert out.shape == (1, target.beams) and out.dtype == np.float32
    np.testing.assert_array_equal(out[0], ranges.astype(np.float32))


@pytest.mark.parametrize(
    ("first_deg", "step_deg", "count"),
    [
        (-180.0, 1.0, 360),  # a ROS driver's -pi .. pi
        (0.0, -1.0, 360),  # clockwise
        (-180.0, 0.5, 720),  # denser
        (0.25, 0.5, 720),  # denser, offset
        (10.0, 1.0, 360),  # the same beams, numbered from another start
    ],
)
def test_other_layouts_read_the_nearest_beam(target, first_deg, step_deg, count):
    angles = np.radians(first_deg + step_deg * np.arange(count))
    out = ScanResampler(target)(scan_of(angles, bearing_ranges))
    np.testing.assert_allclose(out[0], bearing_ranges(target.beam_angles_rad()), atol=1e-6)


def test_a_coarser_scan_covers_two_policy_beams_per_reading(target):
    readings = np.arange(180) + 0.5
    out = ScanResampler(target)(LaserScan(readings, 0.0, math.radians(2.0)))[0]
    np.testing.assert_array_equal(out[0::2], readings)
    # policy beam 2k+1 sits halfway between readings k and k+1: the tie goes to the later one
    np.testing.assert_array_equal(out[1::2], np.roll(readings, -1))


def test_float32_message_angles_are_accepted(target):
    angle_min = np.float32(-math.pi)
    increment = np.float32(2 * math.pi / 360)
    angles = float(angle_min) + float(increment) * np.arange(360)
    out = ScanResampler(target)(LaserScan(bearing_ranges(angles), float(angle_min), float(increment)))
    np.testing.assert_allclose(out[0], bearing_ranges(target.beam_angles_rad()), atol=1e-6)


def test_a_field_of_view_short_of_the_policys_is_refused(target):
    angles = np.radians(-135.0 + 0.25 * np.arange(1081))  # a 270 degree scanner
    with pytest.raises(UserError, match="does not cover the policy's beam at") as info:
        ScanResampler(target)(scan_of(angles, bearing_ranges))
    assert "\n" not in str(info.value) and "89 beams uncovered" in str(info.value)
    one_missing = np.radians(np.arange(359.0))  # no reading at 359 deg: the nearest ones are a whole beam away
    with pytest.raises(UserError, match=r"at 359.0 deg \(1 beams uncovered\)"):
        ScanResampler(target)(scan_of(one_missing, bearing_ranges))
    # 0.6 deg steps over 359.4 deg: the last policy beam (359 deg) is within half a step of the last reading
    fine = np.radians(0.6 * np.arange(600))
    assert nearest_beams(target.beam_angles_rad(), 0.0, math.radians(0.6), 599)[-1] == 598
    ScanResampler(target)(scan_of(fine[:599], bearing_ranges))


def test_invalid_readings_are_no_return_and_stay_so(target):
    ranges = np.array([np.nan, np.inf, -np.inf, 0.0, -1.0, 0.05, 0.2, 30.0, 3.0], dtype=np.float64)
    marked = mark_no_return(ranges, 0.1, 25.0, target.no_return_m)
    expected = [target.no_return_m] * 6 + [0.2, target.no_return_m, 3.0]
    np.testing.assert_array_equal(marked, np.array(expected, dtype=np.float32))
    angles = np.radians(-180.0 + 0.5 * np.arange(720))
    raw = np.full(720, 4.0)
    raw[::7] = np.nan
    raw[1::11] = np.inf
    out = ScanResampler(target)(LaserScan(raw, float(angles[0]), math.radians(0.5)))[0]
    index = nearest_beams(target.beam_angles_rad(), float(angles[0]), math.radians(0.5), 720)
    picked_invalid = ~np.isfinite(raw[index])
    assert picked_invalid.any() and (~picked_invalid).any()
    assert np.all(out[picked_invalid] == target.no_return_m) and np.all(out[~picked_invalid] == 4.0)


def test_a_batch_of_robots_shares_one_mapping(target):
    angles = np.radians(-180.0 + 0.5 * np.arange(720))
    rng = np.random.default_rng(0)
    ranges = rng.uniform(0.2, 11.0, size=(5, 720))
    resampler = ScanResampler(target)
    together = resampler(LaserScan(ranges, float(angles[0]), math.radians(0.5)))
    assert together.shape == (5, target.beams)
    for k in range(5):
        alone = resampler(LaserScan(ranges[k], float(angles[0]), math.radians(0.5)))
        np.testing.assert_array_equal(alone[0], together[k])


def test_bad_geometry_is_one_line(target):
    resampler = ScanResampler(target)
    for scan, match in [
        (LaserScan(np.ones(360), 0.0, 0.0), "angle_increment is 0"),
        (LaserScan(np.ones(360), math.nan, 0.01), "bad laser scan geometry"),
        (LaserScan(np.ones((2, 3, 4)), 0.0, 0.01), "must be"),
        (LaserScan(np.ones(0), 0.0, 0.01), "must be"),
    ]:
        with pytest.raises(UserError, match=match) as info:
            resampler(scan)
        assert "\n" not in str(info.value)
