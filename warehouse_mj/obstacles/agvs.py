"""AGVs: box-shaped vehicles on the layout's fixed loops that never collide among themselves.

AGVs do not yield to the robot (the paper's "uncommunicated intentions"), but they are a
fleet: they keep their distance on a track and take turns at crossings, so that every near
miss or collision in an episode is the robot's.

Geometry, once per layout. Each track's closed corner polyline gets its corners rounded with
``corner_radius_m`` and is sampled densely and uniformly in arc length (``TrackPath``), with
the unit tangent at each sample. Where two tracks' paths cross, a conflict zone covers the arc
interval [s_c - R, s_c + R] on both (``CrossingZone``), R = half the AGV diagonal + half its
width + ``crossing_margin_m`` (grown where needed). Construction then checks, on the sampled
paths and with an exact oriented-rectangle test, that no two AGVs can overlap unless they are
inside the same zone on both tracks, and that zones on one track are far enough apart for the
protocol below to be deadlock-free; a layout that fails either check raises UserError.

Motion, every step, vectorized over environments and AGVs:

* Car-following: an AGV never gets closer than ``min_gap_m`` bumper to bumper (along the track)
  to the one ahead on its track. Speed is ``min(v + accel dt, cruise, v_stop)``, where
  ``v_stop`` is the highest speed from which the AGV can still stop before its limit point at
  ``decel_mps2`` after one more step. The limit point is the leader's current position minus
  length + gap (the leader only moves forward, so this is conservative), or the entry of the
  next crossing zone unless the AGV holds it.
* Reservations: an AGV requests the next zone once within ``request_distance_m`` of its entry
  (its stopping distance at the top cruise speed, two steps and margins), so it asks before it
  would have to brake; as the stop before an unheld zone is always one of the limits, braking
  never needs more than ``decel_mps2``. A zone is held by the AGVs of at most one track. A request
  is granted only if there is room to leave the zone (the AGV ahead is at least length + gap
  beyond its exit: don't block the box), and, if the zone is held by the requester's track,
  only while no AGV of the other track asks for it. Among the eligible requests, the one
  closest to the zone's entry wins (ties: the lower AGV index); one grant per zone per step.
  A holder releases the zone when its centre has passed the exit.

Why no deadlock: a holder was granted with room beyond the exit and no other zone before the
exit (zones on a track are at least ``request_distance_m`` apart), so it reaches the exit and
releases the zone. Every waiting AGV therefore waits, through a chain of AGVs ahead on its
track, for a holder or a free zone; construction checks the chain cannot close on itself
(a track is longer than its AGVs times request distance + zone length + spacing).

AGVs start each episode at rest (accelerating at ``accel_mps2`` to cruise in about a second
and a half), at random arc positions outside every zone and the keepout.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import cKDTree

from warehouse_mj import validation
from warehouse_mj.errors import UserError
from warehouse_mj.geometry import line_parameters, pairwise_distances_m
from warehouse_mj.obstacles.traffic import track_poses, traffic_step
from warehouse_mj.rng import BatchRNG

if TYPE_CHECKING:  # the layout package imports MuJoCo (through the robot spec); obstacles do not
    from warehouse_mj.layout.types import Layout, Track

_PLACE_TRIES = 200  # random arc positions tried per AGV before a reset starts its track over
_PLACE_RESTARTS = 50
_CERTIFICATE_STRIDE_M = 0.1  # sample spacing of the no-overlap check
_CERTIFICATE_MARGIN_M = 0.05  # rectangles grown by this in the no-overlap check (covers the sampling)
_MAX_ZONE_GROWTH_M = 3.0  # a zone grown beyond R + this means the tracks run side by side: refuse


@dataclass(frozen=True)
class AGVConfig:
    """Size and driving of the AGVs. The environment builds their MuJoCo bodies from it."""

    length_m: float = 0.9
    width_m: float = 0.6
    height_m: float = 0.4
    speed_range_mps: tuple[float, float] = (0.8, 1.5)  # cruise speed, drawn per AGV per episode
    accel_mps2: float = 1.0
    decel_mps2: float = 1.5
    corner_radius_m: float = 0.4  # rounded corners: the path cuts a 90-degree corner by 0.17 m
    min_gap_m: float = 0.6  # bumper to bumper, along the track, to the AGV ahead
    crossing_margin_m: float = 0.3  # added to a crossing zone's half length
    request_margin_m: float = 0.3  # added to the stopping distance to get the request distance
    stop_margin_m: float = 0.05  # a refused AGV stops this far before the zone's entry
    sample_spacing_m: float = 0.02  # of the dense track paths

    def validate(self) -> None:
        """Raise UserError, with a one-line reason, unless every field is usable."""
        owner = "AGVConfig"
        for name in ("length_m", "width_m", "height_m", "accel_mps2", "decel_mps2", "sample_spacing_m"):
            validation.positive(getattr(self, name), name, owner)
        for name in ("corner_radius_m", "min_gap_m", "crossing_margin_m", "request_margin_m", "stop_margin_m"):
            validation.non_negative(getattr(self, name), name, owner)
        validation.number_pair(self.speed_range_mps, "speed_range_mps", owner, low=0.0, low_open=True)
        if self.width_m > self.length_m:
            raise UserError(f"AGVConfig.width_m ({self.width_m:g}) must not exceed length_m ({self.length_m:g})")

    @property
    def half_diagonal_m(self) -> float:
        """Radius of the circle around an AGV's footprint."""
        return 0.5 * math.hypot(self.length_m, self.width_m)

    @property
    def spacing_m(self) -> float:
        """Smallest centre-to-centre arc distance between two AGVs on one track."""
        return self.length_m + self.min_gap_m

    def request_distance_m(self, dt_s: float) -> float:
        """How far before a zone's entry an AGV asks for it, so that it asks before it must brake.

        At top cruise speed v an AGV starts braking for a refused zone stop_margin + v dt + v^2 / 2b
        before the entry; it moves up to v dt between two checks; request_margin_m is slack.
        """
        v = self.speed_range_mps[1]
        return v * v / (2.0 * self.decel_mps2) + 2.0 * v * dt_s + self.stop_margin_m + self.request_margin_m

    def zone_half_length_m(self) -> float:
        """Half length of a crossing zone before any growth (see the module docstring)."""
        return self.half_diagonal_m + 0.5 * self.width_m + self.crossing_margin_m


# ----- geometry -------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class TrackPath:
    """A track's closed loop with rounded corners, sampled every ds_m of arc length.

    ``xy[i]`` and ``tangent[i]`` are at arc length i * ds_m, for i = 0..n (the last sample
    repeats the first, so that interpolation between i and i + 1 never wraps).
    """

    name: str
    length_m: float
    ds_m: float
    xy: np.ndarray  # (n + 1, 2)
    tangent: np.ndarray  # (n + 1, 2), unit

    @property
    def samples(self) -> int:
        """n: samples on the loop, the repeated first one not counted."""
        return len(self.xy) - 1

    def at(self, arc_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (..., 2) and yaws (...) at arc lengths (any real: taken modulo the length)."""
        x = (np.asarray(arc_m, dtype=np.float64) % self.length_m) / self.ds_m
        i = np.minimum(np.floor(x).astype(np.intp), self.samples - 1)
        f = (x - i)[..., None]
        xy = self.xy[i] * (1.0 - f) + self.xy[i + 1] * f
        t = self.tangent[i] * (1.0 - f) + self.tangent[i + 1] * f
        return xy, np.arctan2(t[..., 1], t[..., 0])

    def distance_to(self, points_xy: np.ndarray) -> np.ndarray:
        """Distance from each point (..., 2) to this path (exact on its segments)."""
        pts = np.asarray(points_xy, dtype=np.float64)
        flat = pts.reshape(-1, 2)
        a, b = self.xy[:-1], self.xy[1:]
        ab = b - a
        out = np.empty(len(flat))
        for start in range(0, len(flat), 256):
            p = flat[start : start + 256, None, :]
            t = np.clip(np.sum((p - a) * ab, axis=-1) / np.sum(ab * ab, axis=-1), 0.0, 1.0)
            d = np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)
            out[start : start + 256] = d.min(axis=1)
        return out.reshape(pts.shape[:-1])


def rounded_track_path(track: Track, corner_radius_m: float, spacing_m: float = 0.02) -> TrackPath:
    """The loop of ``track`` with its corners rounded by ``corner_radius_m``, densely sampled.

    Each corner becomes a circular arc tangent to both legs; the radius shrinks where a leg is
    too short to hold the tangent points of both its corners.
    """
    corners = np.asarray(track.points_m, dtype=np.float64)
    if len(corners) < 3:
        raise UserError(f"track {track.name} has {len(corners)} corners; a loop needs at least 3")
    legs = np.roll(corners, -1, axis=0) - corners  # leg k runs from corner k to corner k + 1
    leg_len = np.linalg.norm(legs, axis=1)
    if np.any(leg_len < 1e-9):
        raise UserError(f"track {track.name} repeats a corner")
    dirs = legs / leg_len[:, None]
    incoming = np.roll(dirs, 1, axis=0)  # leg into corner k
    cross = incoming[:, 0] * dirs[:, 1] - incoming[:, 1] * dirs[:, 0]
    turn = np.arctan2(cross, np.sum(incoming * dirs, axis=1))  # signed, left positive
    tan_half = np.tan(0.5 * np.abs(turn))
    cut = corner_radius_m * tan_half  # distance from a corner to its tangent points
    # Each leg holds the cut of both its ends: scale the radius down where it does not.
    room = np.minimum(leg_len, np.roll(leg_len, 1)) * 0.5
    radius = np.where(cut > room, room / np.maximum(tan_half, 1e-12), corner_radius_m)
    cut = radius * tan_half
    # Pieces in driving order: arc at corner k, then the straight leg k.
    pieces: list[tuple] = []
    for k in range(len(corners)):
        if abs(turn[k]) > 1e-9 and radius[k] > 1e-9:
            start = corners[k] - incoming[k] * cut[k]
            normal = np.array([-incoming[k][1], incoming[k][0]]) * np.sign(turn[k])
            center = start + normal * radius[k]
            phi0 = math.atan2(start[1] - center[1], start[0] - center[0])
            pieces.append(("arc", center, radius[k], phi0, float(turn[k])))
        a = corners[k] + dirs[k] * cut[k]
        b = corners[(k + 1) % len(corners)] - dirs[k] * cut[(k + 1) % len(corners)]
        pieces.append(("line", a, b))
    lengths = np.array([abs(p[2] * p[4]) if p[0] == "arc" else float(np.linalg.norm(p[2] - p[1])) for p in pieces])
    total = float(lengths.sum())
    n = max(math.ceil(total / spacing_m), 16)
    ds = total / n
    s = np.arange(n + 1) * ds
    bounds = np.concatenate([[0.0], np.cumsum(lengths)])
    which = np.clip(np.searchsorted(bounds, s, side="right") - 1, 0, len(pieces) - 1)
    xy = np.empty((n + 1, 2))
    tangent = np.empty((n + 1, 2))
    for index, piece in enumerate(pieces):
        sel = which == index
        if not np.any(sel):
            continue
        u = np.clip(s[sel] - bounds[index], 0.0, lengths[index])
        if piece[0] == "line":
            a, b = piece[1], piece[2]
            d = (b - a) / max(lengths[index], 1e-12)
            xy[sel] = a + u[:, None] * d
            tangent[sel] = d
        else:
            _, center, r, phi0, sweep = piece
            sign = math.copysign(1.0, sweep)
            phi = phi0 + sign * u / r
            xy[sel] = center + r * np.stack([np.cos(phi), np.sin(phi)], axis=1)
            tangent[sel] = sign * np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    xy[-1], tangent[-1] = xy[0], tangent[0]
    return TrackPath(track.name, total, ds, xy, tangent)


@dataclass(frozen=True)
class CrossingZone:
    """Where two tracks cross: the arc interval [arc - R, arc + R] on each of them is one zone."""

    index: int
    tracks: tuple[int, int]  # indices into layout.tracks, first < second
    center_xy: tuple[float, float]
    arc_m: tuple[float, float]  # arc length of the crossing on each of the two tracks
    half_length_m: float  # R


def _segment_crossings(pa: TrackPath, pb: TrackPath) -> list[tuple[float, float, np.ndarray]]:
    """(arc on a, arc on b, point) of every crossing of two sampled paths, merged within 0.5 m."""
    reach = 1.5 * max(pa.ds_m, pb.ds_m)
    near = cKDTree(pa.xy[:-1]).query_ball_tree(cKDTree(pb.xy[:-1]), reach)
    found: list[tuple[float, float, np.ndarray]] = []
    for i, js in enumerate(near):
        for j0 in js:
            for i1 in (i - 1, i):
                for j1 in (j0 - 1, j0):
                    ia, jb = i1 % pa.samples, j1 % pb.samples
                    p, r = pa.xy[ia], pa.xy[ia + 1] - pa.xy[ia]
                    q, t = pb.xy[jb], pb.xy[jb + 1] - pb.xy[jb]
                    meet = line_parameters(p, r, q, t, parallel_tol=1e-12)
                    if meet is None:
                        continue
                    u, v, _ = meet
                    if -1e-9 <= u <= 1.0 + 1e-9 and -1e-9 <= v <= 1.0 + 1e-9:
                        sa = ((ia + u) * pa.ds_m) % pa.length_m
                        sb = ((jb + v) * pb.ds_m) % pb.length_m
                        point = p + u * r
                        if all(np.linalg.norm(point - f[2]) > 0.5 for f in found):
                            found.append((sa, sb, point))
    return found


def oriented_boxes_overlap(
    center_a: np.ndarray,
    yaw_a: np.ndarray,
    center_b: np.ndarray,
    yaw_b: np.ndarray,
    half_length_m: float,
    half_width_m: float,
) -> np.ndarray:
    """Whether two equal rectangles (..., 2 centres, ... yaws) overlap: separating-axis test."""
    d = np.asarray(center_b, dtype=np.float64) - np.asarray(center_a, dtype=np.float64)
    ca, sa, cb, sb = np.cos(yaw_a), np.sin(yaw_a), np.cos(yaw_b), np.sin(yaw_b)
    separated = np.zeros(d.shape[:-1], dtype=bool)
    for ax, ay in ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb)):
        # Projected half extents of both rectangles on the axis (ax, ay).
        ra = half_length_m * np.abs(ca * ax + sa * ay) + half_width_m * np.abs(-sa * ax + ca * ay)
        rb = half_length_m * np.abs(cb * ax + sb * ay) + half_width_m * np.abs(-sb * ax + cb * ay)
        separated |= np.abs(d[..., 0] * ax + d[..., 1] * ay) > ra + rb
    return ~separated


def _circular_offset(arc: np.ndarray, center: float, length: float) -> np.ndarray:
    """Signed arc distance from ``center`` to ``arc`` on a loop, in [-length/2, length/2)."""
    return (arc - center + 0.5 * length) % length - 0.5 * length


class AGVSim:
    """AGVs of ``num_envs`` environments on one layout, ``agvs_per_track[t]`` on track t.

    AGV k drives track ``track_of[k]``; within a track, AGV k + 1 is the one ahead of AGV k (the
    last one's leader is the track's first). State, all (num_envs, num_agvs, ...): ``xy``,
    ``previous_xy`` (m), ``yaw_rad``, ``previous_yaw_rad``, ``velocity_xy`` (m/s, along the
    path), ``speed_mps``, ``cruise_speed_mps`` (per episode), ``arc_m`` (position on the loop),
    ``odometer_m`` (since reset), ``holding`` (zone index or -1), ``waiting`` (asked for a zone
    and was refused this step); and (num_envs, num_zones) ``zone_owner`` (track or -1).
    """

    def __init__(
        self,
        layout: Layout,
        num_envs: int,
        agvs_per_track: tuple[int, ...],
        cfg: AGVConfig | None = None,
        dt_s: float = 0.1,
    ) -> None:
        cfg = cfg or AGVConfig()
        cfg.validate()
        validation.positive(dt_s, "dt_s", "AGVSim")
        validation.count(num_envs, "num_envs", minimum=1)
        counts = tuple(agvs_per_track)
        if len(counts) != len(layout.tracks):
            raise UserError(
                f"agvs_per_track has {len(counts)} entries, layout {layout.name} has {len(layout.tracks)} tracks"
            )
        if not all(validation.is_count(c) for c in counts):
            raise UserError(f"agvs_per_track must hold non-negative integers, got {counts!r}")
        self.layout = layout
        self.cfg = cfg
        self.dt_s = float(dt_s)
        self.num_envs = int(num_envs)
        self.agvs_per_track = tuple(int(c) for c in counts)
        self.num_agvs = sum(self.agvs_per_track)
        self.paths = tuple(rounded_track_path(t, cfg.corner_radius_m, cfg.sample_spacing_m) for t in layout.tracks)
        self.request_distance_m = cfg.request_distance_m(self.dt_s)
        active = [t for t, c in enumerate(self.agvs_per_track) if c > 0]
        self.zones = self._build_zones(active)
        self._outside_zones_cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._check_liveness()
        self._setup_tables()

        shape = (self.num_envs, self.num_agvs)
        self.arc_m = np.zeros(shape)
        self.odometer_m = np.zeros(shape)
        self.speed_mps = np.zeros(shape)
        self.cruise_speed_mps = np.zeros(shape)
        self.xy = np.zeros((*shape, 2))
        self.previous_xy = np.zeros((*shape, 2))
        self.velocity_xy = np.zeros((*shape, 2))
        self.yaw_rad = np.zeros(shape)
        self.previous_yaw_rad = np.zeros(shape)
        self.holding = np.full(shape, -1, dtype=np.intp)
        self.waiting = np.zeros(shape, dtype=bool)
        self.zone_owner = np.full((self.num_envs, len(self.zones)), -1, dtype=np.intp)

    # ----- construction ----------------------------------------------------------------------
    def _build_zones(self, active: list[int]) -> tuple[CrossingZone, ...]:
        """Crossing zones between active tracks, grown until the no-overlap check passes."""
        cfg = self.cfg
        base_r = cfg.zone_half_length_m()
        raw: list[list] = []  # [track_a, track_b, arc_a, arc_b, point, R]
        for n, ta in enumerate(active):
            for tb in active[n + 1 :]:
                for sa, sb, point in _segment_crossings(self.paths[ta], self.paths[tb]):
                    raw.append([ta, tb, sa, sb, point, base_r])
        # Pairs of track samples where two AGVs would overlap, unless both are inside one zone.
        for ta in active:
            for tb in active:
                if tb < ta:
                    continue
                for _ in range(2):  # grow once, then the second pass must find nothing
                    bad = self._uncovered_overlaps(ta, tb, raw)
                    if bad is None:
                        break
                    if ta == tb:
                        raise UserError(
                            f"track {self.paths[ta].name} comes back within an AGV's size of itself; "
                            f"AGVs {cfg.spacing_m:.2f} m apart on it could collide"
                        )
                    self._grow_zones(ta, tb, raw, *bad)
                else:
                    raise UserError(f"tracks {self.paths[ta].name} and {self.paths[tb].name} run too close")
        return tuple(
            CrossingZone(i, (ta, tb), (float(p[0]), float(p[1])), (float(sa), float(sb)), float(r))
            for i, (ta, tb, sa, sb, p, r) in enumerate(raw)
        )

    def _certificate_samples(self, track: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Arc positions, points and yaws every _CERTIFICATE_STRIDE_M along a track."""
        path = self.paths[track]
        arc = np.arange(0.0, path.length_m, _CERTIFICATE_STRIDE_M)
        xy, yaw = path.at(arc)
        return arc, xy, yaw

    def _uncovered_overlaps(self, ta: int, tb: int, raw: list[list]) -> tuple[np.ndarray, np.ndarray] | None:
        """Arc positions (on ta, on tb) of overlapping AGV pairs that no zone keeps apart, or None."""
        cfg = self.cfg
        arc_a, xy_a, yaw_a = self._certificate_samples(ta)
        arc_b, xy_b, yaw_b = self._certificate_samples(tb)
        pairs = cKDTree(xy_a).sparse_distance_matrix(
            cKDTree(xy_b), 2.0 * (cfg.half_diagonal_m + _CERTIFICATE_MARGIN_M), output_type="ndarray"
        )
        i, j = pairs["i"], pairs["j"]
        if ta == tb:
            length = self.paths[ta].length_m
            apart = np.abs(_circular_offset(arc_b[j], arc_a[i], length))
            keep = apart >= cfg.spacing_m - 1e-9  # closer pairs are ruled out by car-following
            i, j = i[keep], j[keep]
        else:
            covered = np.zeros(len(i), dtype=bool)
            for za, zb, sa, sb, _, r in raw:
                if (za, zb) != (ta, tb):
                    continue
                # Strictly inside: an AGV just past the exit has released the zone.
                in_a = np.abs(_circular_offset(arc_a[i], sa, self.paths[ta].length_m)) < r
                in_b = np.abs(_circular_offset(arc_b[j], sb, self.paths[tb].length_m)) < r
                covered |= in_a & in_b
            i, j = i[~covered], j[~covered]
        overlap = oriented_boxes_overlap(
            xy_a[i],
            yaw_a[i],
            xy_b[j],
            yaw_b[j],
            0.5 * cfg.length_m + _CERTIFICATE_MARGIN_M,
            0.5 * cfg.width_m + _CERTIFICATE_MARGIN_M,
        )
        if not np.any(overlap):
            return None
        return arc_a[i[overlap]], arc_b[j[overlap]]

    def _grow_zones(self, ta: int, tb: int, raw: list[list], arc_a: np.ndarray, arc_b: np.ndarray) -> None:
        """Grow each zone of (ta, tb) to cover the overlapping pairs nearest to it."""
        la, lb = self.paths[ta].length_m, self.paths[tb].length_m
        zones = [z for z in raw if (z[0], z[1]) == (ta, tb)]
        if not zones:
            raise UserError(
                f"tracks {self.paths[ta].name} and {self.paths[tb].name} come within an AGV's size "
                "of each other without crossing"
            )
        need = np.stack(
            [
                np.maximum(np.abs(_circular_offset(arc_a, z[2], la)), np.abs(_circular_offset(arc_b, z[3], lb)))
                for z in zones
            ]
        )
        nearest = np.argmin(need, axis=0)
        base_r = self.cfg.zone_half_length_m()
        for k, zone in enumerate(zones):
            mine = need[k, nearest == k]
            if mine.size:
                grown = float(mine.max()) + _CERTIFICATE_STRIDE_M
                if grown > base_r + _MAX_ZONE_GROWTH_M:
                    raise UserError(
                        f"tracks {self.paths[ta].name} and {self.paths[tb].name} run side by side near "
                        f"({zone[4][0]:.1f}, {zone[4][1]:.1f}): a crossing zone would have to be {2 * grown:.1f} m long"
                    )
                zone[5] = max(zone[5], grown)

    def _check_liveness(self) -> None:
        """Refuse zone layouts for which the reservation protocol could deadlock (module docstring)."""
        cfg = self.cfg
        for t, path in enumerate(self.paths):
            intervals = sorted(
                ((z.arc_m[z.tracks.index(t)] - z.half_length_m) % path.length_m, 2.0 * z.half_length_m, z.index)
                for z in self.zones
                if t in z.tracks
            )
            for n, (entry, span, index) in enumerate(intervals):
                next_entry = intervals[(n + 1) % len(intervals)][0]
                between = (next_entry - entry) % path.length_m if len(intervals) > 1 else path.length_m
                gap = between - span
                if gap < self.request_distance_m:
                    raise UserError(
                        f"crossing zones on track {path.name} are {gap:.2f} m apart after zone {index}; "
                        f"AGVs need {self.request_distance_m:.2f} m between zones to stop and ask for the next one"
                    )
            # A waiting AGV stands within request distance + zone + spacing of the AGV ahead; if
            # all of a track's AGVs could wait like that, the chain of waits could close on itself.
            if intervals:
                link = self.request_distance_m + max(span for _, span, _ in intervals) + cfg.spacing_m
                if self.agvs_per_track[t] * link >= path.length_m:
                    raise UserError(
                        f"track {path.name} ({path.length_m:.1f} m) is too short for {self.agvs_per_track[t]} "
                        f"AGVs to queue at its crossings ({link:.2f} m each)"
                    )

    def _setup_tables(self) -> None:
        """Flat per-AGV and per-zone lookup tables, so step() needs no loop over tracks."""
        counts = self.agvs_per_track
        self.track_of = np.repeat(np.arange(len(counts)), counts).astype(np.intp)
        first = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)
        k = np.arange(self.num_agvs)
        local = k - first[self.track_of]
        self.leader = first[self.track_of] + (local + 1) % np.asarray(counts)[self.track_of]
        self._self_leader = self.leader == k
        self._track_length = np.array([p.length_m for p in self.paths])[self.track_of]
        offsets = np.concatenate([[0], np.cumsum([p.samples + 1 for p in self.paths])[:-1]]).astype(np.intp)
        self._sample_offset = offsets[self.track_of]
        self._samples = np.array([p.samples for p in self.paths], dtype=np.intp)[self.track_of]
        self._inv_ds = 1.0 / np.array([p.ds_m for p in self.paths])[self.track_of]
        self._path_xy = np.concatenate([p.xy for p in self.paths]) if self.paths else np.zeros((0, 2))
        self._path_tangent = np.concatenate([p.tangent for p in self.paths]) if self.paths else np.zeros((0, 2))
        # Per (AGV, zone): whether the zone is on the AGV's track, and the arc of its entry there.
        num_zones = len(self.zones)
        self._involved = np.zeros((self.num_agvs, num_zones), dtype=bool)
        self._entry = np.zeros((self.num_agvs, num_zones))
        self._span = np.array([2.0 * z.half_length_m for z in self.zones])
        for z in self.zones:
            for side, t in enumerate(z.tracks):
                mine = self.track_of == t
                self._involved[mine, z.index] = True
                self._entry[mine, z.index] = (z.arc_m[side] - z.half_length_m) % self.paths[t].length_m
        zone_agvs = [np.flatnonzero(self._involved[:, z.index]) for z in self.zones]
        self._zone_agv_count = np.array([len(a) for a in zone_agvs], dtype=np.intp)
        self._zone_agvs = np.zeros((num_zones, max((len(a) for a in zone_agvs), default=0)), dtype=np.intp)
        for z, agvs in enumerate(zone_agvs):
            self._zone_agvs[z, : len(agvs)] = agvs
        cfg = self.cfg
        self._traffic_settings = np.array(
            [self.dt_s, cfg.spacing_m, cfg.stop_margin_m, self.request_distance_m, cfg.accel_mps2, cfg.decel_mps2]
        )

    # ----- reset -----------------------------------------------------------------------------
    def reset(
        self,
        ids: np.ndarray,
        generators: Sequence[np.random.Generator],
        keepout_xy: np.ndarray | None = None,
        keepout_radius_m: float = 0.0,
    ) -> None:
        """Re-place the AGVs of environments ``ids`` (one generator each), at rest.

        Each AGV gets a random arc position on its track, at least length + gap from the others
        on the track, outside every crossing zone, and with its whole body (its circumscribed
        circle) farther than ``keepout_radius_m`` from every point of ``keepout_xy``
        (len(ids), K, 2). Cruise speeds are uniform in speed_range_mps.
        """
        ids = np.asarray(ids, dtype=np.intp).reshape(-1)
        if len(generators) != len(ids):
            raise UserError(f"reset needs one generator per environment: {len(ids)} ids, {len(generators)} generators")
        if keepout_xy is None:
            keepout_xy = np.zeros((len(ids), 0, 2))
        keepout_xy = np.asarray(keepout_xy, dtype=np.float64).reshape(len(ids), -1, 2)
        keep_m = keepout_radius_m + self.cfg.half_diagonal_m
        for slot, (env, gen) in enumerate(zip(ids, generators, strict=True)):
            for t, count in enumerate(self.agvs_per_track):
                if count == 0:
                    continue
                arcs = self._place_on_track(t, count, gen, keepout_xy[slot], keep_m)
                self.arc_m[env, self.track_of == t] = arcs
            self.cruise_speed_mps[env] = gen.uniform(*self.cfg.speed_range_mps, self.num_agvs)
        self.speed_mps[ids] = 0.0
        self.odometer_m[ids] = 0.0
        self.holding[ids] = -1
        self.waiting[ids] = False
        self.zone_owner[ids] = -1
        xy, yaw = self._pose(self.arc_m[ids])
        self.xy[ids] = xy
        self.previous_xy[ids] = xy
        self.yaw_rad[ids] = yaw
        self.previous_yaw_rad[ids] = yaw
        self.velocity_xy[ids] = 0.0

    def _place_on_track(
        self, track: int, count: int, gen: np.random.Generator, keepout_xy: np.ndarray, keep_m: float
    ) -> np.ndarray:
        """Sorted arc positions of ``count`` AGVs on one track (see reset)."""
        path, cfg = self.paths[track], self.cfg
        arc, allowed = self._outside_zones(track)
        if len(keepout_xy):
            near = pairwise_distances_m(path.xy[:-1], keepout_xy) <= keep_m
            allowed = allowed & ~np.any(near, axis=1)
        choices = arc[allowed]
        if choices.size == 0:
            raise UserError(f"no room for AGVs on track {path.name}: every spot is in a crossing or the keepout")
        length_m, half_length_m = path.length_m, 0.5 * path.length_m
        for _ in range(_PLACE_RESTARTS):
            placed: list[float] = []
            for _ in range(_PLACE_TRIES):
                s = float(choices[gen.integers(choices.size)])
                # _circular_offset in Python floats (the same floored modulo as numpy's, bit for bit)
                far = [abs((s - p + half_length_m) % length_m - half_length_m) >= cfg.spacing_m for p in placed]
                if all(far):
                    placed.append(s)
                    if len(placed) == count:
                        return np.sort(np.array(placed))
        raise UserError(f"cannot place {count} AGVs {cfg.spacing_m:.2f} m apart on track {path.name}")

    def _outside_zones(self, track: int) -> tuple[np.ndarray, np.ndarray]:
        """(arc positions of the track's samples, whether each lies outside every crossing zone), cached.

        The same for every reset: the zones are fixed with the layout.
        """
        cached = self._outside_zones_cache.get(track)
        if cached is None:
            path = self.paths[track]
            arc = np.arange(path.samples) * path.ds_m
            allowed = np.ones(path.samples, dtype=bool)
            for z in self.zones:
                if track in z.tracks:
                    centre = z.arc_m[z.tracks.index(track)]
                    allowed &= np.abs(_circular_offset(arc, centre, path.length_m)) > z.half_length_m + 0.05
            cached = self._outside_zones_cache[track] = (arc, allowed)
        return cached

    # ----- step ------------------------------------------------------------------------------
    def _pose(self, arc_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (N, K, 2) and yaws (N, K) at arc positions (N, K) in [0, length)."""
        arc_m = np.ascontiguousarray(arc_m, dtype=np.float64)
        xy = np.empty((*arc_m.shape, 2))
        yaw = np.empty(arc_m.shape)
        track_poses(arc_m, self._inv_ds, self._samples, self._sample_offset, self._path_xy, self._path_tangent, xy, yaw)
        return xy, yaw

    def track_ahead_xy(self, times_s: np.ndarray) -> np.ndarray:
        """(N, K, T, 2) where each AGV would be after each of ``times_s`` (s), driving on along its track.

        A prediction, not the simulation: every AGV accelerates from its speed to its cruise speed at
        ``accel_mps2`` and keeps it, as it does with the way ahead clear. It ignores the AGV ahead
        and the crossing zones, so it over-predicts an AGV that will wait; a planner that reads it
        errs to the cautious side, and, unlike constant velocity, it follows the track around its
        corners.
        """
        times = np.asarray(times_s, dtype=np.float64).reshape(1, 1, -1)
        speed = self.speed_mps[..., None]
        cruise = np.maximum(self.cruise_speed_mps[..., None], speed)
        ramp_s = (cruise - speed) / self.cfg.accel_mps2
        ramp = np.minimum(times, ramp_s)
        travelled = speed * ramp + 0.5 * self.cfg.accel_mps2 * ramp**2 + cruise * (times - ramp)
        arc = np.mod(self.arc_m[..., None] + travelled, self._track_length[None, :, None])
        n, k, t = arc.shape
        xy, _ = self._pose(np.swapaxes(arc, 1, 2).reshape(n * t, k))
        return np.swapaxes(xy.reshape(n, t, k, 2), 1, 2)

    def step(self, rng: BatchRNG | None = None) -> None:
        """Advance every environment's AGVs by dt_s. AGV motion is deterministic: rng is unused.

        Per AGV: the arc gap to the AGV ahead on its track and the distance to the entry of its
        next crossing zone; zone reservations (release the zones left behind, then grant at most
        one request per zone, zones in index order, the nearest asking AGV first); the speed from
        which it can stop short of the AGV ahead (and of an unreserved zone), within its
        acceleration and cruise speed; the move along the track. Compiled:
        ``obstacles.traffic.traffic_step``.
        """
        del rng
        if self.num_agvs == 0:
            return
        traffic_step(
            self.arc_m,
            self.speed_mps,
            self.odometer_m,
            self.cruise_speed_mps,
            self.holding,
            self.zone_owner,
            self.waiting,
            self.xy,
            self.yaw_rad,
            self.previous_xy,
            self.previous_yaw_rad,
            self.velocity_xy,
            self.leader,
            self._self_leader,
            self._track_length,
            self.track_of,
            self._involved,
            self._entry,
            self._span,
            self._zone_agvs,
            self._zone_agv_count,
            self._inv_ds,
            self._samples,
            self._sample_offset,
            self._path_xy,
            self._path_tangent,
            self._traffic_settings,
        )


__all__ = ["AGVConfig", "AGVSim", "CrossingZone", "TrackPath", "oriented_boxes_overlap", "rounded_track_path"]
