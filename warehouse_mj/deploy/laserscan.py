"""A robot's own laser scan, read onto the beams a policy was trained on.

A real lidar seldom has the simulated one's layout: another beam count, the first beam at -pi
instead of 0, a clockwise sweep, a field of view short of a full turn. ``LaserScan`` holds a scan
as a ROS ``sensor_msgs/LaserScan`` gives it, and ``ScanResampler`` maps it onto a policy's beams:

1. Invalid readings mean "no return" (REP 117): NaN, +-inf, values <= 0 and values outside the
   message's own [range_min_m, range_max_m] become the policy's no-return value.
2. Each policy beam takes the reading of the input beam nearest to it in angle (ties, within
   ``TIE_SLACK_BEAMS``, go to the later input beam), as the simulator casts one ray per beam. No
   return stays no return.
3. A policy beam with no input beam within half an input increment (plus a slack of
   ``COVERAGE_SLACK_BEAMS`` for float32 angles) is outside the scan's field of view: the scan is
   refused with a one-line UserError rather than guessed.

The mapping depends only on the scan's geometry (beam count, angle_min, angle_increment); it is
computed once and reused while the geometry stays the same. Vectorized over N robots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from warehouse_mj.deploy.spec import ScanDefinition
from warehouse_mj.errors import UserError

COVERAGE_SLACK_BEAMS = 1e-3  # in input beams: float32 angles of a LaserScan message are off by far less
TIE_SLACK_BEAMS = 1e-6  # a target this close to halfway between two beams is a tie (float rounding decides nothing)


@dataclass(frozen=True)
class LaserScan:
    """Ranges in metres at ``angle_min_rad + k * angle_increment_rad`` (counter-clockwise about +z, 0 along +x).

    ``ranges_m`` is (B,) for one robot or (N, B) for N robots sharing the layout. ``range_min_m`` and
    ``range_max_m`` are the sensor's limits from the message: readings outside them are no return.
    The scan must be in the lidar frame the robot's MJCF mounts (its x, y axes along the robot's).
    """

    ranges_m: np.ndarray
    angle_min_rad: float
    angle_increment_rad: float
    range_min_m: float = 0.0
    range_max_m: float = math.inf


def mark_no_return(ranges_m: np.ndarray, range_min_m: float, range_max_m: float, no_return_m: float) -> np.ndarray:
    """A float32 copy of ``ranges_m`` with every invalid reading (see the module's rule 1) set to ``no_return_m``."""
    ranges = np.asarray(ranges_m)
    out = np.array(ranges, dtype=np.float32)
    with np.errstate(invalid="ignore"):  # NaN readings are invalid beams, not a numerical fault
        invalid = ~np.isfinite(ranges) | (ranges <= 0.0) | (ranges < range_min_m) | (ranges > range_max_m)
    out[invalid] = no_return_m
    return out


def nearest_beams(
    target_angles_rad: np.ndarray, angle_min_rad: float, angle_increment_rad: float, beams: int
) -> np.ndarray:
    """(T,) index of the input beam nearest each target angle; UserError if a target lies outside the scan."""
    if not (beams > 0 and math.isfinite(angle_min_rad) and math.isfinite(angle_increment_rad)):
        raise UserError(
            f"bad laser scan geometry: {beams} beams, angle_min {angle_min_rad}, increment {angle_increment_rad}"
        )
    if angle_increment_rad == 0.0:
        raise UserError("bad laser scan geometry: angle_increment is 0")
    per_turn = 2.0 * math.pi / abs(angle_increment_rad)  # input beams in one turn (need not be whole)
    # The target in input-beam units, wrapped into [-0.5, per_turn - 0.5): beam k sits at k.
    position = (np.asarray(target_angles_rad, dtype=np.float64) - angle_min_rad) / angle_increment_rad
    position = np.mod(position + 0.5, per_turn) - 0.5
    index = np.floor(position + (0.5 + TIE_SLACK_BEAMS)).astype(np.int64)  # nearest; ties to the later beam
    past_last = index >= beams
    if np.any(past_last):
        reach = 0.5 + COVERAGE_SLACK_BEAMS
        to_last = position - (beams - 1)  # beyond the last beam ...
        to_first = per_turn - position  # ... or short of the first one, the way round
        index = np.where(past_last & (to_last <= reach), beams - 1, index)
        index = np.where(past_last & (to_last > reach) & (to_first <= reach), 0, index)
        uncovered = past_last & (to_last > reach) & (to_first > reach)
        if np.any(uncovered):
            first = float(np.asarray(target_angles_rad)[np.argmax(uncovered)])
            span = math.degrees(beams * abs(angle_increment_rad))
            raise UserError(
                f"the laser scan ({beams} beams from {math.degrees(angle_min_rad):.1f} deg, "
                f"{span:.1f} deg of view) does not cover the policy's beam at {math.degrees(first):.1f} deg "
                f"({int(uncovered.sum())} beams uncovered): the policy needs its full field of view"
            )
    return index


class ScanResampler:
    """Reads LaserScans onto ``target``'s beams (float32, metres, no return as ``target.no_return_m``)."""

    def __init__(self, target: ScanDefinition) -> None:
        self.target = target
        self._angles_rad = target.beam_angles_rad()
        self._geometry: tuple[int, float, float] | None = None
        self._index = np.zeros(0, dtype=np.int64)

    def index_for(self, beams: int, angle_min_rad: float, angle_increment_rad: float) -> np.ndarray:
        """(target beams,) input beam read by each target beam; cached for the last geometry."""
        geometry = (int(beams), float(angle_min_rad), float(angle_increment_rad))
        if geometry != self._geometry:
            self._index = nearest_beams(self._angles_rad, *geometry[1:], beams=geometry[0])
            self._geometry = geometry
        return self._index

    def __call__(self, scan: LaserScan) -> np.ndarray:
        """(N, target beams) ranges for a scan of (B,) or (N, B) readings."""
        ranges = np.asarray(scan.ranges_m)
        if ranges.ndim not in (1, 2) or ranges.shape[-1] == 0:
            raise UserError(f"laser scan ranges must be (beams,) or (robots, beams), got shape {ranges.shape}")
        index = self.index_for(ranges.shape[-1], scan.angle_min_rad, scan.angle_increment_rad)
        marked = mark_no_return(
            ranges.reshape(-1, ranges.shape[-1]), scan.range_min_m, scan.range_max_m, self.target.no_return_m
        )
        return np.take(marked, index, axis=1)
