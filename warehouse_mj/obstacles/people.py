"""People: walkers on random walks through the free floor, attentive or distracted, vectorized over envs.

A person is a disc of ``radius_m`` moving kinematically: at a speed drawn once per episode,
along a heading that diffuses (the random walk), now and then pausing. Each person is drawn
attentive (with probability ``attentive_fraction``) or distracted once per episode. A distracted
person never reacts to the robot (the paper's non-cooperative humans, and everybody under the
``oblivious`` behaviour); an attentive one notices it when it is in view and in line of sight,
after a reaction time, and then gives way (``obstacles.attention``). Everybody avoids fixed
obstacles and each other:

* Look ahead ``lookahead_m`` along the heading on the static clearance field. Where that point
  is closer than ``radius_m + clearance_margin_m`` to an obstacle, turn (at most
  ``max_turn_rate_radps``) toward the gradient of the signed distance field there, i.e. away
  from the obstacle ahead. The field and its gradient's direction are computed once per layout on
  the layout grid (5 cm cells); inside obstacles the distance is negative, so the gradient
  points out of a rack even when the lookahead point is inside it.
* Never accept a move to a cell with clearance < ``radius_m + clearance_margin_m`` (the margin
  covers the grid's rasterisation), out of the floor, or one that brings two people closer than
  ``2 radius_m + separation_m`` while already that close: such a person stays put this step and
  turns, away from the nearest obstacle plus a random angle.

Debris placed at reset (``reset(..., debris=...)``) counts as an obstacle too, checked exactly
against its rotated footprints (it changes every episode, so it is not in the precomputed field).
People and AGVs ignore each other: neither simulation sees the other (left to the environment
if it is ever wanted).

Every per-step random draw comes from a BatchRNG (two calls per step), every per-episode draw
from the environment's own generator, so an environment's people move identically whatever
the batch it runs in.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import cv2
import numpy as np

from warehouse_mj import validation
from warehouse_mj.errors import UserError
from warehouse_mj.obstacles.attention import ATTENTION_SETTINGS, attend_step
from warehouse_mj.obstacles.walk import nearest_box, walk_step
from warehouse_mj.rng import BatchRNG

if TYPE_CHECKING:  # the layout package imports MuJoCo (through the robot spec); obstacles do not
    from warehouse_mj.layout.grid import OccupancyGrid
    from warehouse_mj.layout.types import Layout
    from warehouse_mj.obstacles.debris import Debris

_SPAWN_TRIES = 400  # random draws per person before a reset gives up


def _hypot(dx: float, dy: float) -> float:
    """sqrt(dx * dx + dy * dy): the same float as ``np.linalg.norm`` of (dx, dy) (``math.hypot`` may differ)."""
    return math.sqrt(dx * dx + dy * dy)


_NO_BOX_XY = 1.0e6  # where unused debris slots sit: far from every floor


@dataclass(frozen=True)
class PeopleConfig:
    """Size and gait of the simulated people. The environment builds their MuJoCo bodies from it."""

    radius_m: float = 0.22  # shoulder half-width: the disc the person occupies
    height_m: float = 1.7
    speed_range_mps: tuple[float, float] = (0.5, 1.4)  # walking speed, drawn per person per episode
    pause_rate_per_s: float = 0.05  # chance per second that a walking person stops (every 20 s on average)
    pause_duration_s: tuple[float, float] = (1.0, 4.0)  # how long a pause lasts (uniform)
    # Heading diffusion: the heading's random change over t seconds has standard deviation
    # turn_noise_radps * sqrt(t) (so that the walk does not depend on the control period).
    turn_noise_radps: float = 0.6
    max_turn_rate_radps: float = 2.5  # steering away from an obstacle ahead
    lookahead_m: float = 1.0
    clearance_margin_m: float = 0.1  # kept beyond radius_m from racks and walls
    separation_m: float = 0.1  # kept between two people's discs
    # Attention: how an attentive person notices the robot and gives way (obstacles/attention.py).
    # Human horizontal vision spans about 200 degrees (120 of them binocular); motion in the far
    # periphery is often missed by someone at work, so 180 degrees counts as seen.
    field_of_view_deg: float = 180.0
    # A robot is noticed from this far: about 7 s of travel at the robot's 1.5 m/s top speed, and
    # the length of a typical aisle segment between intersections.
    perception_range_m: float = 10.0
    # Time from seeing the robot to acting on it, drawn per person and episode: simple visual
    # reaction is about 0.2-0.3 s, and deciding to give way adds to it (issue 11 suggests 0.3-0.8 s).
    reaction_time_range_s: tuple[float, float] = (0.3, 0.8)
    memory_s: float = 2.0  # a noticed robot stays in mind this long after it was last seen
    # Surface gap a person wants between their disc and the robot's as it passes: the near end of
    # Hall's personal distance (0.45-1.2 m), tight as in a busy warehouse.
    comfort_distance_m: float = 0.5
    give_way_horizon_s: float = 3.0  # how far ahead a person predicts the robot's pass
    moving_robot_speed_mps: float = 0.1  # a robot slower than this is treated as standing: walk round it
    min_speed_fraction: float = 0.3  # of the walking pace, reached next to a standing robot
    # Surface gap a person who has noticed the robot never closes by their own move (they stop).
    keep_off_m: float = 0.15

    def validate(self, owner: str = "PeopleConfig") -> None:
        """Raise UserError, with a one-line reason, unless every field is usable."""
        for name in ("radius_m", "height_m", "max_turn_rate_radps", "lookahead_m", "perception_range_m"):
            validation.positive(getattr(self, name), name, owner)
        for name in (
            "pause_rate_per_s",
            "turn_noise_radps",
            "clearance_margin_m",
            "separation_m",
            "memory_s",
            "comfort_distance_m",
            "give_way_horizon_s",
            "moving_robot_speed_mps",
            "keep_off_m",
        ):
            validation.non_negative(getattr(self, name), name, owner)
        validation.number_pair(self.speed_range_mps, "speed_range_mps", owner, low=0.0, low_open=True)
        validation.number_pair(self.pause_duration_s, "pause_duration_s", owner, low=0.0, low_open=True)
        validation.number_pair(self.reaction_time_range_s, "reaction_time_range_s", owner, low=0.0)
        validation.bounded(self.field_of_view_deg, "field_of_view_deg", owner, low=0.0, high=360.0, low_open=True)
        validation.bounded(self.min_speed_fraction, "min_speed_fraction", owner, low=0.0, high=1.0)

    @classmethod
    def from_dict(cls, values: dict, source: str = "people_settings") -> PeopleConfig:
        """Defaults with some fields changed (EnvConfig.people_settings); one-line UserError on bad ones."""
        if not isinstance(values, dict):
            raise UserError(f"{source}: expected a mapping of PeopleConfig fields, got {type(values).__name__}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise UserError(f"{source}: unknown people setting {unknown[0]!r}; settings: {', '.join(sorted(names))}")
        values = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
        try:
            config = cls(**values)
        except TypeError as error:  # pragma: no cover - dataclass init with known names cannot fail this way
            raise UserError(f"{source}: {error}") from None
        config.validate(source)
        return config


def _signed_distance(grid: OccupancyGrid) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (m, negative inside obstacles) and its gradient's direction (rad) per cell, flattened."""
    occupied = grid.occupied
    inside = cv2.distanceTransform(occupied.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    sdf = grid.clearance_m - inside.astype(np.float64) * grid.resolution_m
    # Rows are y, columns x (grid.py): np.gradient returns d/drow then d/dcol.
    grad_y, grad_x = np.gradient(sdf)
    # Where the field is flat (deep in the open, or on a ridge) the angle is 0: arbitrary but harmless,
    # since people only steer by it next to an obstacle.
    return sdf.ravel(), np.arctan2(grad_y, grad_x).ravel()


class PeopleSim:
    """People of ``num_envs`` environments on one layout, ``num_people`` per environment.

    State, all (num_envs, num_people, ...): ``xy`` and ``previous_xy`` (m), ``heading_rad``,
    ``velocity_xy`` (m/s, the last step's displacement over dt), ``speed_mps`` (the last step's,
    0 when paused or blocked), ``walk_speed_mps`` (per episode), ``paused``; attention:
    ``attentive`` and ``reaction_s`` (per episode), ``noticed`` (has noticed the robot) and
    ``giving_way`` (gave way this step). ``robot_radius_m`` is the robot's circumscribed radius,
    the disc attentive people keep off.
    """

    def __init__(
        self,
        layout: Layout,
        num_envs: int,
        num_people: int,
        cfg: PeopleConfig | None = None,
        dt_s: float = 0.1,
        attentive_fraction: float = 0.0,
        robot_radius_m: float = 0.0,
    ) -> None:
        cfg = cfg or PeopleConfig()
        cfg.validate()
        validation.positive(dt_s, "dt_s", "PeopleSim")
        validation.count(num_envs, "num_envs", minimum=1)
        validation.count(num_people, "num_people")
        self.attentive_fraction = validation.bounded(
            attentive_fraction, "attentive_fraction", "PeopleSim", low=0.0, high=1.0
        )
        self.robot_radius_m = validation.non_negative(robot_radius_m, "robot_radius_m", "PeopleSim")
        self.layout = layout
        self.cfg = cfg
        self.dt_s = float(dt_s)
        self.num_envs = int(num_envs)
        self.num_people = int(num_people)

        grid = layout.grid
        self._origin = np.asarray(grid.origin_m, dtype=np.float64)
        self._inv_res = 1.0 / grid.resolution_m
        self._rows, self._cols = grid.shape
        self._sdf, self._away_rad = _signed_distance(grid)
        self.min_clearance_m = cfg.radius_m + cfg.clearance_margin_m
        self.min_separation_m = 2.0 * cfg.radius_m + cfg.separation_m
        xmin, ymin, xmax, ymax = layout.bounds_m
        self._lo = np.array([xmin, ymin]) + cfg.radius_m
        self._hi = np.array([xmax, ymax]) - cfg.radius_m
        # Cells where a person may stand, for uniform spawning over the free floor.
        self._spawn_cells = np.flatnonzero(self._sdf > self.min_clearance_m)
        if num_people and self._spawn_cells.size == 0:
            raise UserError(f"layout {layout.name} has no floor with {self.min_clearance_m:.2f} m clearance")

        shape = (self.num_envs, self.num_people)
        self.xy = np.zeros((*shape, 2))
        self.previous_xy = np.zeros((*shape, 2))
        self.velocity_xy = np.zeros((*shape, 2))
        self.heading_rad = np.zeros(shape)
        self.walk_speed_mps = np.zeros(shape)
        self.speed_mps = np.zeros(shape)
        self.pause_left_s = np.zeros(shape)
        # attention (obstacles/attention.py): drawn per episode, then updated every step
        self.attentive = np.zeros(shape, dtype=bool)
        self.reaction_s = np.zeros(shape)
        self.seen_s = np.zeros(shape)
        self.unseen_s = np.zeros(shape)
        self.noticed = np.zeros(shape, dtype=bool)
        self.giving_way = np.zeros(shape, dtype=bool)
        self._give_way_heading = np.zeros(shape)
        self._give_way_speed = np.zeros(shape)
        contact_m = cfg.radius_m + self.robot_radius_m
        self._attention_settings = np.array(
            [
                self.dt_s,
                math.cos(math.radians(0.5 * cfg.field_of_view_deg)),
                cfg.perception_range_m,
                cfg.memory_s,
                contact_m,
                cfg.comfort_distance_m,
                cfg.give_way_horizon_s,
                cfg.moving_robot_speed_mps,
                cfg.min_speed_fraction,
                grid.resolution_m,
            ]
        )
        assert len(self._attention_settings) == len(ATTENTION_SETTINGS)
        lo, hi = cfg.pause_duration_s
        # the compiled step's constants, in walk_step's order
        self._walk_settings = np.array(
            [
                self.dt_s,
                cfg.pause_rate_per_s,
                lo,
                hi,
                cfg.turn_noise_radps * math.sqrt(self.dt_s),
                cfg.lookahead_m,
                cfg.max_turn_rate_radps * self.dt_s,
                self.min_clearance_m,
                self.min_separation_m,
                # pairs farther apart than this cannot clash in one step
                self.min_separation_m + 2.0 * cfg.speed_range_mps[1] * self.dt_s,
                contact_m + cfg.keep_off_m,
            ]
        )
        # Debris of each environment, padded to the largest count (unused slots far away).
        self._debris_xy = np.full((self.num_envs, 0, 2), _NO_BOX_XY)
        self._debris_cos = np.ones((self.num_envs, 0))
        self._debris_sin = np.zeros((self.num_envs, 0))
        self._debris_half = np.zeros((self.num_envs, 0, 2))
        self._debris_reach2 = np.zeros((self.num_envs, 0))

    # ----- field lookups ---------------------------------------------------------------------
    def _cells(self, xy: np.ndarray) -> np.ndarray:
        """Flat indices of the grid cells holding world points (..., 2), clipped to the grid."""
        cr = np.floor((xy - self._origin) * self._inv_res).astype(np.intp)
        # np.minimum/np.maximum: np.clip's overhead is a fifth of a step at these sizes.
        col = np.minimum(np.maximum(cr[..., 0], 0), self._cols - 1)
        row = np.minimum(np.maximum(cr[..., 1], 0), self._rows - 1)
        return row * self._cols + col

    def clearance_at(self, xy: np.ndarray) -> np.ndarray:
        """Signed distance (m) to the nearest fixed obstacle at world points (nearest cell)."""
        return self._sdf[self._cells(np.asarray(xy, dtype=np.float64))]

    @property
    def paused(self) -> np.ndarray:
        """(num_envs, num_people) whether each person is pausing."""
        return self.pause_left_s > 0.0

    # ----- reset -----------------------------------------------------------------------------
    def reset(
        self,
        ids: np.ndarray,
        generators: Sequence[np.random.Generator],
        keepout_xy: np.ndarray | None = None,
        keepout_radius_m: float = 0.0,
        debris: Sequence[Debris] | None = None,
    ) -> None:
        """Re-spawn the people of environments ``ids``, one generator each.

        People spawn uniformly over floor with more than radius + margin clearance, with their
        whole disc farther than ``keepout_radius_m`` from every point of ``keepout_xy``
        (len(ids), K, 2) (the robot's start and goal), and apart from each other. ``debris``
        (one Debris per id, or None for none) is avoided from now on, like racks. A person that
        finds no spot in a few hundred draws raises UserError (the floor is too full).
        """
        ids = np.asarray(ids, dtype=np.intp).reshape(-1)
        if len(generators) != len(ids):
            raise UserError(f"reset needs one generator per environment: {len(ids)} ids, {len(generators)} generators")
        if keepout_xy is None:
            keepout_xy = np.zeros((len(ids), 0, 2))
        keepout_xy = np.asarray(keepout_xy, dtype=np.float64).reshape(len(ids), -1, 2)
        self._set_debris(ids, debris)
        cfg, res = self.cfg, 1.0 / self._inv_res
        keep_m = keepout_radius_m + cfg.radius_m
        origin_x, origin_y = (float(v) for v in self._origin)
        spawn_cells, cols, draws = self._spawn_cells, self._cols, len(self._spawn_cells)
        for slot, (env, gen) in enumerate(zip(ids, generators, strict=True)):
            boxes = (self._debris_xy[env], self._debris_cos[env], self._debris_sin[env], self._debris_half[env])
            keepout = keepout_xy[slot].tolist()
            placed: list[tuple[float, float]] = []
            for person in range(self.num_people):
                for _ in range(_SPAWN_TRIES):
                    row, col = divmod(int(spawn_cells[gen.integers(draws)]), cols)
                    # Uniform inside the cell: the point still looks up the same (free) cell.
                    frac_x, frac_y = gen.random(2).tolist()
                    x = origin_x + (col + frac_x * 0.999) * res
                    y = origin_y + (row + frac_y * 0.999) * res
                    # Scalar distances, as np.linalg.norm computes them (sqrt of dx*dx + dy*dy), bit
                    # for bit: a reset loop of tiny arrays spent most of its time in numpy's overhead.
                    if any(_hypot(kx - x, ky - y) <= keep_m for kx, ky in keepout):
                        continue
                    if any(_hypot(px - x, py - y) < self.min_separation_m for px, py in placed):
                        continue
                    if nearest_box(x, y, *boxes)[1] <= self.min_clearance_m:
                        continue
                    placed.append((x, y))
                    break
                else:
                    raise UserError(
                        f"cannot place {self.num_people} people on layout {self.layout.name}: "
                        f"no free spot left for person {person}"
                    )
            self.xy[env] = np.array(placed, dtype=np.float64).reshape(-1, 2)
            self.heading_rad[env] = gen.uniform(-math.pi, math.pi, self.num_people)
            self.walk_speed_mps[env] = gen.uniform(*cfg.speed_range_mps, self.num_people)
            # Drawn last, so that the draws above (and so every oblivious episode) are as before attention.
            self.attentive[env] = gen.random(self.num_people) < self.attentive_fraction
            self.reaction_s[env] = gen.uniform(*cfg.reaction_time_range_s, self.num_people)
        self.previous_xy[ids] = self.xy[ids]
        for name in ("seen_s", "unseen_s", "_give_way_heading", "_give_way_speed"):
            getattr(self, name)[ids] = 0.0
        self.noticed[ids] = False
        self.giving_way[ids] = False
        self.velocity_xy[ids] = 0.0
        self.speed_mps[ids] = 0.0
        self.pause_left_s[ids] = 0.0

    # ----- step ------------------------------------------------------------------------------
    def step(
        self, rng: BatchRNG, robot_xy: np.ndarray | None = None, robot_velocity_xy: np.ndarray | None = None
    ) -> None:
        """Advance every environment's people by dt_s (two BatchRNG calls per environment).

        ``robot_xy`` and ``robot_velocity_xy`` (num_envs, 2) are the robot's centre (m) and
        velocity (m/s) now; without them nobody sees a robot. First attention
        (``obstacles.attention.attend_step``): who has noticed the robot and who gives way. Then
        the walk, by the rules of the module docstring, in this order: pauses; the heading's
        random walk and the turn away from an obstacle (rack or debris) at the lookahead point (a
        person giving way takes the give-way heading and pace instead); the move, refused into
        low clearance, off the floor, into debris, too close to another person (keep-apart, see
        ``obstacles.walk``) or, for one who has noticed it, towards the robot inside the keep-off
        distance; a refused walker turns away from the nearest obstacle, give or take 90 degrees
        (one giving way just stands). Both loops are compiled.
        """
        if self.num_people == 0:
            return
        uniforms = rng.uniform((self.num_people, 3))  # pause start, pause length, turn when blocked
        noise = rng.normal((self.num_people,))
        if robot_xy is None or robot_velocity_xy is None:
            robot_xy = np.full((self.num_envs, 2), _NO_BOX_XY)
            robot_velocity_xy = np.zeros((self.num_envs, 2))
        if self.attentive_fraction > 0.0:
            attend_step(
                self.xy,
                self.heading_rad,
                self.walk_speed_mps,
                self.pause_left_s,
                self.attentive,
                self.reaction_s,
                self.seen_s,
                self.unseen_s,
                self.noticed,
                self.giving_way,
                self._give_way_heading,
                self._give_way_speed,
                robot_xy,
                robot_velocity_xy,
                self._sdf,
                self._origin,
                self._inv_res,
                self._rows,
                self._cols,
                self._attention_settings,
            )
        walk_step(
            self.xy,
            self.previous_xy,
            self.velocity_xy,
            self.heading_rad,
            self.walk_speed_mps,
            self.speed_mps,
            self.pause_left_s,
            uniforms,
            noise,
            self._sdf,
            self._away_rad,
            self._origin,
            self._inv_res,
            self._rows,
            self._cols,
            self._lo,
            self._hi,
            self._debris_xy,
            self._debris_cos,
            self._debris_sin,
            self._debris_half,
            self._debris_reach2,
            self.noticed,
            self.giving_way,
            self._give_way_heading,
            self._give_way_speed,
            robot_xy,
            self._walk_settings,
        )

    def _set_debris(self, ids: np.ndarray, debris: Sequence[Debris] | None) -> None:
        """Store the debris footprints of environments ids (None: no debris there)."""
        if debris is None:
            debris = [None] * len(ids)
        if len(debris) != len(ids):
            raise UserError(f"reset needs one Debris per environment: {len(ids)} ids, {len(debris)} given")
        need = max((d.count for d in debris if d is not None), default=0)
        if need > self._debris_xy.shape[1]:
            grow = need - self._debris_xy.shape[1]
            n = self.num_envs
            self._debris_xy = np.concatenate([self._debris_xy, np.full((n, grow, 2), _NO_BOX_XY)], axis=1)
            self._debris_cos = np.concatenate([self._debris_cos, np.ones((n, grow))], axis=1)
            self._debris_sin = np.concatenate([self._debris_sin, np.zeros((n, grow))], axis=1)
            self._debris_half = np.concatenate([self._debris_half, np.zeros((n, grow, 2))], axis=1)
        self._debris_xy[ids] = _NO_BOX_XY
        self._debris_cos[ids] = 1.0
        self._debris_sin[ids] = 0.0
        self._debris_half[ids] = 0.0
        for env, pieces in zip(ids, debris, strict=True):
            if pieces is None or pieces.count == 0:
                continue
            k = pieces.count
            self._debris_xy[env, :k] = pieces.center_xy
            self._debris_cos[env, :k] = np.cos(pieces.yaw_rad)
            self._debris_sin[env, :k] = np.sin(pieces.yaw_rad)
            self._debris_half[env, :k] = pieces.half_size_m[:, :2]
        # Beyond this centre distance a person can neither look at nor step into a piece this step.
        reach = np.hypot(self._debris_half[..., 0], self._debris_half[..., 1])
        reach += self.cfg.lookahead_m + self.min_clearance_m + self.cfg.speed_range_mps[1] * self.dt_s + 0.1
        self._debris_reach2 = reach * reach


__all__ = ["PeopleConfig", "PeopleSim"]
