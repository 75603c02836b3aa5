"""Episode plans: which start and goal, which route, how long they may take, and their seeds.

An episode is identified by (config seed, episode index) and its layout: every random choice in
it comes from child streams of ``SeedSequence([seed, episode_index])``, one per purpose, so that
two policies evaluated on episode k face the same start, goal, route, debris and obstacle motions,
and changing the randomization preset does not move the start or the people.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from warehouse_mj.errors import UserError
from warehouse_mj.layout.types import Layout, Pose
from warehouse_mj.planners import Route, RoutePlanner
from warehouse_mj.rng import episode_key

# Child streams of one episode's SeedSequence, by purpose (append only: the order is the seed).
STREAMS = ("route", "randomization", "debris", "people", "agvs")
# Keys of the per-step counter-based streams (BatchRNG), by purpose.
STEP_STREAMS = {"people": 1, "lidar_noise": 2, "lidar_dropout": 3, "agvs": 4}


@dataclass(frozen=True)
class EpisodePlan:
    """The fixed part of one episode, decided at reset."""

    index: int
    start: Pose
    goal: Pose
    route: Route
    timeout_s: float
    generators: dict[str, np.random.Generator]

    def step_key(self, seed: int, purpose: str) -> int:
        """Key of this episode's counter-based stream for a per-step purpose."""
        return episode_key(seed, self.index, STEP_STREAMS[purpose])


def episode_generators(seed: int, index: int) -> dict[str, np.random.Generator]:
    """One independent generator per purpose for episode ``index``."""
    children = np.random.SeedSequence([int(seed), int(index)]).spawn(len(STREAMS))
    return {name: np.random.default_rng(child) for name, child in zip(STREAMS, children, strict=True)}


class EpisodeSampler:
    """Draws start/goal pairs from a layout's candidates with a route of at least min_route_m."""

    def __init__(
        self,
        layout: Layout,
        planner: RoutePlanner,
        min_route_m: float,
        timeout_base_s: float,
        timeout_speed_fraction: float,
        max_speed_mps: float,
    ) -> None:
        self.layout = layout
        self.planner = planner
        self.min_route_m = min_route_m
        self.timeout_base_s = timeout_base_s
        self.timeout_speed_mps = timeout_speed_fraction * max_speed_mps
        self.candidates = layout.candidates
        self._routes: dict[tuple[int, int], Route] = {}  # routes between candidates never change
        xy = np.array([[c.x_m, c.y_m] for c in self.candidates])
        # Straight-line distance bounds the route from below: pairs closer than min_route_m never qualify.
        self._far_enough = np.linalg.norm(xy[:, None] - xy[None], axis=-1) >= 0.5 * min_route_m
        if not self._far_enough.any():
            raise UserError(f"layout {layout.name} has no candidate pair {min_route_m:g} m apart: lower min_route_m")

    def timeout_s(self, route_length_m: float) -> float:
        """Documented rule: base time plus the route driven at a fraction of the top speed."""
        return self.timeout_base_s + route_length_m / self.timeout_speed_mps

    def sample(self, index: int, generators: dict[str, np.random.Generator], tries: int = 64) -> EpisodePlan:
        """Goal first, then a start whose route to it is long enough (routes come from cached fields)."""
        rng = generators["route"]
        n = len(self.candidates)
        for _ in range(tries):
            goal_i = int(rng.integers(n))
            starts = np.flatnonzero(self._far_enough[goal_i])
            if len(starts) == 0:
                continue
            start_i = int(starts[rng.integers(len(starts))])
            start, goal = self.candidates[start_i], self.candidates[goal_i]
            route = self._routes.get((start_i, goal_i))
            if route is None:
                route = self.planner.route((start.x_m, start.y_m), (goal.x_m, goal.y_m))
                self._routes[(start_i, goal_i)] = route
            if route.length_m >= self.min_route_m:
                return EpisodePlan(index, start, goal, route, self.timeout_s(route.length_m), generators)
        raise UserError(
            f"layout {self.layout.name}: no start/goal pair with a route of {self.min_route_m:g} m "
            f"found in {tries} tries"
        )
