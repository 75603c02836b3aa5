"""A speed-dependent protective field around any policy: the safety scanner's stop, as a user deploys it.

A driverless truck does not trust its navigation to stop it: a safety laser scanner watches a
protective field ahead of the vehicle, sized from the speed by the stopping-distance formula
(``../shared/notes/safety-distance.md``: S_L = reaction distance + braking distance + supplements),
and cuts the drive when anything is inside it (ISO 3691-4; Nav2's Collision Monitor does the same
with its slowdown and stop polygons). ``ProtectiveField`` is that layer for any ``Policy``: each
step it reads the lidar scan the robot received (noise and dropout included, no ground truth),
finds the free distance ahead of the footprint in a band as wide as the footprint plus
``side_margin_m``, and caps the commanded forward speed at the speed from which the robot can
still stop ``buffer_m`` short of it:

    v_cap(d) = a (sqrt(t_r^2 + 2 (d - buffer) / a) - t_r),   i.e.   v t_r + v^2 / (2 a) = d - buffer

with ``a`` the deceleration it counts on and ``t_r`` the reaction time. Driving toward an obstacle
the cap falls with the distance, so the robot slows to a stand ``buffer_m`` from it; the turn rate
is left to the policy, which can turn away. A reverse command is capped the same way by the band
behind the footprint. The band is straight, as a field of a vehicle that switches fields by
speed, not by curvature: an arc's corner sweep is the policy's to keep clear.

``ProtectiveFieldConfig.worst_case`` sizes the field as an integrator would for the robot's
specified worst case (``RobotSpec.worst_case_decel_mps2``: the rated payload and weakest motors;
reaction: one control period plus the scan's and the drive's latency budgets), the sizing
``DWAConfig.worst_case`` uses too. Policies name it with the ``field:`` prefix of a POLICY
argument (``warehouse_mj.policies.load_policy``): ``--policy field:dwa``,
``--policy field:training/policies/near_miss/policy.onnx``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from warehouse_mj.interface import NavState
from warehouse_mj.robot import RobotSpec

# A reading this close to range_max is "no return or beyond range" (a dropout reads the same): free.
_NO_RETURN_FRACTION = 1.0 - 1e-6


@dataclass(frozen=True)
class ProtectiveFieldConfig:
    """How the field is sized: the braking it counts on, the reaction before it, and its supplements."""

    decel_mps2: float  # deceleration counted on when braking from the field's cut
    reaction_s: float  # before braking starts: control period and the scan's and drive's latencies
    buffer_m: float = 0.10  # where the robot should come to a stand short of an obstacle (the field's supplement)
    side_margin_m: float = 0.05  # the band's width beyond the footprint on either side

    def __post_init__(self) -> None:
        if not (self.decel_mps2 > 0 and self.reaction_s >= 0 and self.buffer_m >= 0 and self.side_margin_m >= 0):
            raise ValueError(
                "protective field: decel_mps2 must be positive, reaction_s, buffer_m and side_margin_m >= 0; "
                f"got {self}"
            )

    @classmethod
    def worst_case(cls, robot: RobotSpec, control_period_s: float, mass_scale: float = 1.1) -> ProtectiveFieldConfig:
        """Sized for the robot's specified worst case, from its MJCF (as ``DWAConfig.worst_case``)."""
        return cls(
            decel_mps2=robot.worst_case_decel_mps2(mass_scale),
            reaction_s=round(control_period_s + robot.latency_budget_s, 9),
        )

    def field_length_m(self, speed_mps: float) -> float:
        """The free distance ahead that lets ``speed_mps`` stand: reaction and braking distance plus the buffer."""
        v = max(float(speed_mps), 0.0)
        return v * self.reaction_s + v * v / (2.0 * self.decel_mps2) + self.buffer_m

    def speed_cap_mps(self, free_m: np.ndarray) -> np.ndarray:
        """(N,) the largest speed from which the robot stops ``buffer_m`` short of ``free_m`` (N,) metres."""
        a, t = self.decel_mps2, self.reaction_s
        room_m = np.maximum(free_m - self.buffer_m, 0.0)
        return a * (np.sqrt(t * t + 2.0 * room_m / a) - t)


class ProtectiveField:
    """A ``Policy`` whose forward (and reverse) speed commands are capped by the field (module docstring)."""

    def __init__(self, inner, robot: RobotSpec, config: ProtectiveFieldConfig) -> None:
        self.inner = inner
        self.config = config
        self.name = f"field:{inner.name}"
        half_x, half_y = robot.footprint_half_extents_m
        self._half_x_m = half_x
        self._half_width_m = half_y + config.side_margin_m
        angles = robot.beam_angles_rad()
        self._cos, self._sin = np.cos(angles), np.sin(angles)
        self._lidar_x_m = robot.lidar_x_m
        self._no_return_m = _NO_RETURN_FRACTION * robot.lidar_range_max_m
        # (N,) control steps of each environment's current episode in which the field lowered the
        # speed command (``cut_steps``), and of those, the steps in which it lowered it below the
        # speed the robot had (``brake_steps``): the field braked the robot rather than trimming a
        # command the drive could not reach anyway (a weak or loaded drive lags its commands). How
        # much of an episode the safety layer drove; the evaluation records both as shares
        # (``field_cut_share``, ``field_brake_share``). Sized by the first ``act``.
        self.cut_steps: np.ndarray | None = None
        self.brake_steps: np.ndarray | None = None

    def __getattr__(self, name: str):
        """What callers ask of the policy beyond ``act`` and ``reset`` (its observation, ...) is the inner's."""
        if name == "inner":  # not set yet (copy, unpickle): no recursion
            raise AttributeError(name)
        return getattr(self.inner, name)

    def reset(self, done: np.ndarray) -> None:
        """The finished environments' cut counts start again; the inner policy forgets them too."""
        if self.cut_steps is not None:
            self.cut_steps[done] = 0
            self.brake_steps[done] = 0
        self.inner.reset(done)

    def free_distances_m(self, ranges_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ahead, behind): (N,) free distance from the footprint's front and back edges along the band.

        A return inside the band and past an edge counts; returns alongside the footprint (within
        its length) are beside the robot, not in its way. No return: no limit (inf).
        """
        ranges_m = np.asarray(ranges_m, dtype=float)
        seen = ranges_m < self._no_return_m
        x = self._lidar_x_m + ranges_m * self._cos
        in_band = seen & (np.abs(ranges_m * self._sin) <= self._half_width_m)
        ahead = np.where(in_band & (x > self._half_x_m), x - self._half_x_m, np.inf).min(axis=1)
        behind = np.where(in_band & (x < -self._half_x_m), -self._half_x_m - x, np.inf).min(axis=1)
        return ahead, behind

    def act(self, obs: dict[str, np.ndarray], state: NavState) -> np.ndarray:
        """The inner policy's (N, 2) commands with v clipped to [-cap behind, cap ahead]."""
        commands = np.array(self.inner.act(obs, state), dtype=float, copy=True)
        ahead, behind = self.free_distances_m(state.ranges_m)
        v = commands[:, 0]
        capped = np.clip(v, -self.config.speed_cap_mps(behind), self.config.speed_cap_mps(ahead))
        if self.cut_steps is None or len(self.cut_steps) != len(v):
            self.cut_steps = np.zeros(len(v), dtype=np.int64)
            self.brake_steps = np.zeros(len(v), dtype=np.int64)
        cut = capped != v
        self.cut_steps += cut
        self.brake_steps += cut & (np.abs(capped) < np.abs(state.speed_mps))
        commands[:, 0] = capped
        return commands
