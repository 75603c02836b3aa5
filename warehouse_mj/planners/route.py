"""The global route planner and a vectorized route follower.

Every episode drives from a start pose to a goal pose. ``RoutePlanner`` plans the route over the
static occupancy grid inflated by the robot's radius, and ``RouteFollower`` turns it into a
lookahead subgoal for the local planner (the RL policy or DWA), so both get the same global
guidance and comparisons are about local navigation only.

Episodes of 64 parallel environments reset often, so the planner caches one Dijkstra field per
goal cell: a route to a known goal costs a predecessor walk and a smoothing pass, not a search.

Cost model (Nav2-costmap-style inflation): a coarse cell is traversable if its clearance (the
smallest clearance of the fine cells under it) exceeds the robot radius; crossing it costs, per
metre, ``1 + clearance_weight * max(0, (preferred - clearance) / preferred)^2``, so routes keep
to the middle of aisles rather than brushing racks. Moves are 8-connected (no corner cutting)
and an edge costs its length times the mean of its two cells' costs.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from warehouse_mj.errors import UserError
from warehouse_mj.layout.grid import OccupancyGrid

ROUTE_SPACING_M = 0.1
# Shortcuts may not cost more than the grid path they replace, up to this relative slack
# (floating-point noise on straight runs, where both are the same length).
_SHORTCUT_COST_SLACK = 1e-6


class RouteError(UserError):
    """No route: the start or goal is in an obstacle, or the goal cannot be reached."""


@dataclass(frozen=True)
class Route:
    """A planned route: a polyline from the start to the goal."""

    points_m: np.ndarray  # (K, 2), K >= 2, first = start, last = goal, at most spacing_m apart
    length_m: float  # length along the polyline
    spacing_m: float  # the largest gap between consecutive points (corners are kept as points)

    def cumulative_m(self) -> np.ndarray:
        """(K,) distance along the route of each point, 0 at the start and length_m at the goal."""
        steps = np.linalg.norm(np.diff(self.points_m, axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(steps)])


def _fmt(xy: np.ndarray) -> str:
    return f"({xy[0]:.2f}, {xy[1]:.2f})"


class RoutePlanner:
    """Dijkstra distance fields over a coarse copy of the inflated grid, one cached field per goal cell.

    The coarse grid (``resolution_m``, a whole multiple of the grid's) keeps fields small enough
    to compute in milliseconds; the fine grid is still used to check that smoothed routes keep
    clearance, so coarsening never lets a route graze an obstacle.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        robot_radius_m: float,
        resolution_m: float = 0.1,
        preferred_clearance_m: float = 0.6,
        clearance_weight: float = 3.0,
        cache_size: int = 64,
    ) -> None:
        factor = round(resolution_m / grid.resolution_m)
        if factor < 1 or abs(factor * grid.resolution_m - resolution_m) > 1e-6 * resolution_m:
            raise UserError(
                f"planner resolution_m={resolution_m:g} must be a whole multiple of the grid's {grid.resolution_m:g} m"
            )
        if robot_radius_m < 0 or preferred_clearance_m <= 0 or clearance_weight < 0 or cache_size < 1:
            raise UserError("robot_radius_m, clearance_weight must be >= 0, preferred_clearance_m and cache_size > 0")
        self.grid = grid
        self.robot_radius_m = float(robot_radius_m)
        self.resolution_m = factor * grid.resolution_m
        self.preferred_clearance_m = float(preferred_clearance_m)
        self.clearance_weight = float(clearance_weight)
        self.cache_size = int(cache_size)
        self.fields_computed = 0  # how many Dijkstra searches ran (the cache's misses)
        self._cache: OrderedDict[int, tuple[np.ndarray, np.ndarray]] = OrderedDict()

        # Fine clearance, flat, for the line-of-sight checks of smoothing.
        self._fine_clearance_m = grid.clearance_m.ravel()
        # A sample every coarse cell along a segment is within one fine cell of every point of
        # the segment, whose clearance can then be lower by at most one fine diagonal.
        self._los_step_m = 2.0 * grid.resolution_m
        self._los_limit_m = self.robot_radius_m + math.sqrt(2.0) * grid.resolution_m
        self._factor = factor
        self._origin_x, self._origin_y = grid.origin_m
        self._inv_fine_res = 1.0 / grid.resolution_m
        self._fine_rows, self._fine_cols = grid.shape

        # Coarse clearance: the minimum over the fine cells under each coarse cell (cells that
        # stick out of the map count as obstacles), so a traversable coarse cell is safe everywhere.
        rows, cols = grid.shape
        crows, ccols = -(-rows // factor), -(-cols // factor)
        padded = np.zeros((crows * factor, ccols * factor))
        padded[:rows, :cols] = grid.clearance_m
        clearance = padded.reshape(crows, factor, ccols, factor).min(axis=(1, 3))
        self.shape = (crows, ccols)
        self.clearance_m = clearance
        self.traversable = clearance > self.robot_radius_m
        shortfall = np.clip((self.preferred_clearance_m - clearance) / self.preferred_clearance_m, 0.0, None)
        self.cost_per_m = np.where(self.traversable, 1.0 + self.clearance_weight * shortfall**2, np.inf)
        self._cost_flat = self.cost_per_m.ravel()
        self._build_graph()

    # ----- graph -----------------------------------------------------------------------------
    def _build_graph(self) -> None:
        """CSR graph of the traversable coarse cells, both directions of every 8-connected move."""
        crows, ccols = self.shape
        free = self.traversable
        node_of = np.full(free.shape, -1, dtype=np.int64)
        node_of[free] = np.arange(int(free.sum()))
        self._node_of = node_of
        self._cell_of = np.argwhere(free)  # (nodes, 2) row, col
        cost = self.cost_per_m
        res = self.resolution_m
        src, dst, weight = [], [], []
        # Right, up, up-right, up-left; the reverse directions are added by symmetry.
        for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
            r0, r1 = 0, crows - dr
            c0, c1 = max(0, -dc), ccols - max(0, dc)
            a = (slice(r0, r1), slice(c0, c1))
            b = (slice(r0 + dr, r1 + dr), slice(c0 + dc, c1 + dc))
            ok = free[a] & free[b]
            if dr and dc:  # no corner cutting: both orthogonal neighbours must be free too
                ok &= free[r0:r1, c0 + dc : c1 + dc] & free[r0 + dr : r1 + dr, c0:c1]
            step = res * math.hypot(dr, dc)
            na, nb = node_of[a][ok], node_of[b][ok]
            w = step * 0.5 * (cost[a][ok] + cost[b][ok])
            src += [na, nb]
            dst += [nb, na]
            weight += [w, w]
        n = len(self._cell_of)
        self._graph = csr_matrix(
            (np.concatenate(weight), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)
        ).tocsr()

    def _coarse_cell(self, xy: np.ndarray) -> np.ndarray:
        """(..., 2) world points to (..., 2) coarse (row, col), clipped to the grid."""
        ox, oy = self.grid.origin_m
        col = np.floor((xy[..., 0] - ox) / self.resolution_m).astype(np.int64)
        row = np.floor((xy[..., 1] - oy) / self.resolution_m).astype(np.int64)
        return np.stack([np.clip(row, 0, self.shape[0] - 1), np.clip(col, 0, self.shape[1] - 1)], axis=-1)

    def _coarse_center(self, cells: np.ndarray) -> np.ndarray:
        ox, oy = self.grid.origin_m
        return np.stack(
            [ox + (cells[..., 1] + 0.5) * self.resolution_m, oy + (cells[..., 0] + 0.5) * self.resolution_m], axis=-1
        )

    def _node(self, xy: np.ndarray, what: str) -> int:
        """Graph node of a start or goal point; RouteError if it is not in free space.

        A point that is free on the fine grid but whose coarse cell is not (the coarse grid is
        conservative) snaps to the nearest traversable coarse cell around it.
        """
        rows, cols = self.grid.shape
        res = self.grid.resolution_m
        ox, oy = self.grid.origin_m
        if not (ox <= xy[0] < ox + cols * res and oy <= xy[1] < oy + rows * res) or not np.all(np.isfinite(xy)):
            raise RouteError(f"{what} {_fmt(xy)} is outside the map")
        if float(self.grid.clearance_at(xy)) <= self.robot_radius_m:
            raise RouteError(f"{what} {_fmt(xy)} is in an obstacle or within the robot radius of one")
        r, c = self._coarse_cell(xy)
        if self.traversable[r, c]:
            return int(self._node_of[r, c])
        r0, c0 = max(0, r - 1), max(0, c - 1)
        near = np.argwhere(self.traversable[r0 : r + 2, c0 : c + 2]) + np.array([r0, c0])
        if len(near) == 0:
            raise RouteError(f"{what} {_fmt(xy)} is too close to obstacles for the planner's grid")
        best = near[np.argmin(np.linalg.norm(self._coarse_center(near) - xy, axis=1))]
        return int(self._node_of[best[0], best[1]])

    def _search(self, goal_node: int) -> tuple[np.ndarray, np.ndarray]:
        """(cost-to-go per node, predecessor towards the goal per node), LRU-cached by goal node."""
        hit = self._cache.get(goal_node)
        if hit is not None:
            self._cache.move_to_end(goal_node)
            return hit
        dist, pred = dijkstra(self._graph, directed=True, indices=goal_node, return_predecessors=True)
        self.fields_computed += 1
        self._cache[goal_node] = (dist, pred)
        if len(self._cache) > self.cache_size:
            self._cache.popitem(last=False)
        return dist, pred

    # ----- public queries --------------------------------------------------------------------
    def warm(self, goals_xy) -> None:
        """Compute and cache the fields of these goals now (at most ``cache_size`` stay cached)."""
        for goal in np.asarray(goals_xy, dtype=float).reshape(-1, 2):
            self._search(self._node(goal, "goal"))

    def distance_field(self, goal_xy) -> np.ndarray:
        """(rows, cols) coarse cost-to-go to the goal in metres-equivalent, inf where unreachable.

        A new array each call (the cache keeps its own copy per goal).
        """
        dist, _ = self._search(self._node(np.asarray(goal_xy, dtype=float), "goal"))
        field = np.full(self.shape, np.inf)
        field[self._cell_of[:, 0], self._cell_of[:, 1]] = dist
        return field

    def cost_to_go(self, goal_xy, xy: np.ndarray) -> np.ndarray:
        """(N,) cost-to-go to the goal at N world points, in metres-equivalent.

        Bilinear between coarse cell centres (a smooth potential for reward shaping), the nearest
        cell where a neighbour is unreachable, inf where the nearest cell is unreachable.
        """
        dist, _ = self._search(self._node(np.asarray(goal_xy, dtype=float), "goal"))
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        node = self._node_of
        flat = np.append(dist, np.inf)  # node -1 (not traversable) reads inf
        ox, oy = self.grid.origin_m
        u = (xy[:, 0] - ox) / self.resolution_m - 0.5
        v = (xy[:, 1] - oy) / self.resolution_m - 0.5
        crows, ccols = self.shape
        c0 = np.clip(np.floor(u).astype(np.int64), 0, ccols - 1)
        r0 = np.clip(np.floor(v).astype(np.int64), 0, crows - 1)
        c1, r1 = np.minimum(c0 + 1, ccols - 1), np.minimum(r0 + 1, crows - 1)
        fu, fv = np.clip(u - c0, 0.0, 1.0), np.clip(v - r0, 0.0, 1.0)
        corners = np.stack([flat[node[r0, c0]], flat[node[r0, c1]], flat[node[r1, c0]], flat[node[r1, c1]]], axis=1)
        weights = np.stack([(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv], axis=1)
        with np.errstate(invalid="ignore"):
            bilinear = np.sum(np.where(weights > 0, corners * weights, 0.0), axis=1)
        nearest = self._coarse_cell(xy)
        fallback = flat[node[nearest[:, 0], nearest[:, 1]]]
        return np.where(np.isfinite(bilinear), bilinear, fallback)

    def route(self, start_xy, goal_xy) -> Route:
        """The smoothed route from start to goal; RouteError if there is none."""
        start = np.asarray(start_xy, dtype=float).reshape(2)
        goal = np.asarray(goal_xy, dtype=float).reshape(2)
        goal_node = self._node(goal, "goal")
        start_node = self._node(start, "start")
        dist, pred = self._search(goal_node)
        if not np.isfinite(dist[start_node]):
            raise RouteError(f"no route from {_fmt(start)} to {_fmt(goal)}: the goal cannot be reached from the start")
        nodes = [start_node]
        while nodes[-1] != goal_node:
            nodes.append(int(pred[nodes[-1]]))
        nodes_arr = np.asarray(nodes)
        cells = self._cell_of[nodes_arr]
        points = np.concatenate([start[None], self._coarse_center(cells), goal[None]])
        # Cost accumulated along the grid path: the field drops by exactly each edge's cost.
        cell_cost = self.cost_per_m[cells[:, 0], cells[:, 1]]
        head = np.linalg.norm(points[1] - start) * cell_cost[0]
        tail = np.linalg.norm(goal - points[-2]) * cell_cost[-1]
        along = head + dist[start_node] - dist[nodes_arr]
        cum_cost = np.concatenate([[0.0], along, [along[-1] + tail]])
        corners = points[self._string_pull(points, cum_cost)]
        return self._resample(corners)

    def route_length_m(self, start_xy, goal_xy) -> float:
        """Length of route(start, goal) in metres."""
        return self.route(start_xy, goal_xy).length_m

    # ----- smoothing -------------------------------------------------------------------------
    def _shortcut_ok(self, a_xy: np.ndarray, b_xy: np.ndarray, path_cost: float) -> bool:
        """Whether the straight segment keeps clearance and costs no more than the path it replaces.

        The cost test is what keeps smoothed routes near aisle centrelines: a bare line-of-sight
        test would pull every route against the racks on the inside of each bend.
        """
        line_cost = _segment_cost(
            float(a_xy[0]),
            float(a_xy[1]),
            float(b_xy[0]),
            float(b_xy[1]),
            self._los_step_m,
            self._origin_x,
            self._origin_y,
            self._inv_fine_res,
            self._fine_rows,
            self._fine_cols,
            self._fine_clearance_m,
            self._los_limit_m,
            self._cost_flat,
            self._factor,
            self.shape[1],
        )
        return line_cost <= path_cost * (1.0 + _SHORTCUT_COST_SLACK) + 1e-9

    def _string_pull(self, points: np.ndarray, cum_cost: np.ndarray) -> list[int]:
        """Indices of the corners kept: from each corner, the farthest point a valid shortcut reaches.

        Exponential then binary search, so a route costs O(corners log K) segment checks rather
        than O(K); validity is not strictly monotone along the path, but every accepted shortcut
        is checked, so a miss only leaves an extra corner.
        """
        n = len(points)
        keep = [0]
        i = 0
        while i < n - 1:
            ok, bad, step = i + 1, n, 2
            while ok < n - 1:
                cand = min(i + step, n - 1)
                if self._shortcut_ok(points[i], points[cand], cum_cost[cand] - cum_cost[i]):
                    ok = cand
                    step *= 2
                else:
                    bad = cand
                    break
            while bad - ok > 1:
                mid = (ok + bad) // 2
                if self._shortcut_ok(points[i], points[mid], cum_cost[mid] - cum_cost[i]):
                    ok = mid
                else:
                    bad = mid
            keep.append(ok)
            i = ok
        return keep

    @staticmethod
    def _resample(corners: np.ndarray, spacing_m: float = ROUTE_SPACING_M) -> Route:
        """Points at most spacing_m apart along the polyline, keeping its corners.

        Corners are kept (rather than resampling uniformly in arc length) because a chord across
        a corner could cut into the clearance the smoothing checked.
        """
        seg = np.diff(corners, axis=0)
        seg_len = np.linalg.norm(seg, axis=1)
        keep = seg_len > 1e-9
        if not np.any(keep):  # start and goal coincide
            return Route(np.stack([corners[0], corners[-1]]), 0.0, spacing_m)
        corners = np.concatenate([corners[:1], corners[1:][keep]])
        seg, seg_len = seg[keep], seg_len[keep]
        pieces = np.maximum(1, np.ceil(seg_len / spacing_m - 1e-9).astype(np.int64))
        seg_index = np.repeat(np.arange(len(seg)), pieces)
        frac = (np.arange(int(pieces.sum())) - np.repeat(np.cumsum(pieces) - pieces, pieces)) / pieces[seg_index]
        points = np.concatenate([corners[seg_index] + frac[:, None] * seg[seg_index], corners[-1:]])
        return Route(points, float(seg_len.sum()), spacing_m)


@njit(cache=True)
def _segment_cost(
    ax: float,
    ay: float,
    bx: float,
    by: float,
    step_m: float,
    origin_x: float,
    origin_y: float,
    inv_fine_res: float,
    fine_rows: int,
    fine_cols: int,
    fine_clearance_m: np.ndarray,
    clearance_limit_m: float,
    coarse_cost: np.ndarray,
    factor: int,
    coarse_cols: int,
) -> float:
    """Cost of the straight segment a-b (trapezoid rule, samples every step_m); inf if it is blocked.

    Blocked: a sample's fine cell has clearance <= clearance_limit_m. Every point of a route lies
    inside the map, and the coarse cell is the fine cell divided by the factor, the grids being
    aligned. Compiled: string pulling runs it about 40 times per new route.
    """
    dx = bx - ax
    dy = by - ay
    length = math.sqrt(dx * dx + dy * dy)
    n = max(2, math.ceil(length / step_m) + 1)
    inv = 1.0 / (n - 1)
    total = 0.0
    first = last = 0.0
    for k in range(n):
        t = k * inv
        col = min(int(((ax - origin_x) + t * dx) * inv_fine_res), fine_cols - 1)
        row = min(int(((ay - origin_y) + t * dy) * inv_fine_res), fine_rows - 1)
        if fine_clearance_m[row * fine_cols + col] <= clearance_limit_m:
            return math.inf
        cost = coarse_cost[(row // factor) * coarse_cols + col // factor]
        total += cost
        if k == 0:
            first = cost
        last = cost
    return length * (total - 0.5 * (first + last)) / (n - 1)


@njit(cache=True)
def _follow(
    xy: np.ndarray,
    points_m: np.ndarray,
    along_m: np.ndarray,
    last: np.ndarray,
    route_length_m: np.ndarray,
    progress_index: np.ndarray,
    window: int,
    window_m: float,
    lookahead_m: float,
    subgoal: np.ndarray,
    remaining: np.ndarray,
) -> None:
    """RouteFollower.update's loop, compiled: one window of route points per robot.

    Window entries past a route's goal repeat the goal (as the padding does), so counts over
    the window and the interpolation bracket are those of the padded arrays.
    """
    for i in range(len(xy)):
        start = progress_index[i]
        start_along = along_m[i, min(start, last[i])]
        best_k = 0
        best_d2 = math.inf
        for k in range(window):
            j = min(start + k, last[i])
            if along_m[i, j] > start_along + window_m:
                continue
            dx = points_m[i, j, 0] - xy[i, 0]
            dy = points_m[i, j, 1] - xy[i, 1]
            d2 = dx * dx + dy * dy
            if d2 < best_d2:
                best_d2 = d2
                best_k = k
        progress = min(start + best_k, last[i])
        progress_index[i] = progress
        progress_m = along_m[i, progress]
        target_m = min(progress_m + lookahead_m, route_length_m[i])
        count = 0
        for k in range(window):
            if along_m[i, min(start + k, last[i])] <= target_m:
                count += 1
        lo = min(start + min(count - 1, window - 2), last[i])
        hi = min(start + min(count - 1, window - 2) + 1, last[i])
        span = along_m[i, hi] - along_m[i, lo]
        frac = min(max((target_m - along_m[i, lo]) / (span if span > 0.0 else 1.0), 0.0), 1.0)
        for c in range(2):
            subgoal[i, c] = points_m[i, lo, c] + frac * (points_m[i, hi, c] - points_m[i, lo, c])
        remaining[i] = route_length_m[i] - progress_m + math.sqrt(best_d2)


class RouteFollower:
    """Tracks N robots along N routes (vectorized): progress index, distance along the route, lookahead subgoal.

    Routes live in padded (N, capacity) arrays, each padded by repeating its goal, so one update
    gathers an (N, W) window of every route with fancy indexing and no loop over environments.
    Progress only searches the window ahead of the last progress point, so it never moves
    backwards and cannot jump to a later stretch of the route that passes nearby (an aisle
    driven the other way, the second leg of a U-turn).
    """

    def __init__(self, num_envs: int, lookahead_m: float = 1.75, window_m: float = 4.0) -> None:
        if num_envs < 1 or lookahead_m < 0 or window_m <= 0:
            raise ValueError("num_envs must be >= 1, lookahead_m >= 0 and window_m > 0")
        self.num_envs = int(num_envs)
        self.lookahead_m = float(lookahead_m)
        self.window_m = float(window_m)
        self._capacity = 2
        self._points_m = np.zeros((num_envs, self._capacity, 2))
        self._along_m = np.zeros((num_envs, self._capacity))
        self._last = np.zeros(num_envs, dtype=np.int64)  # index of each route's goal point
        self._has_route = np.zeros(num_envs, dtype=bool)
        self._window = 2  # points gathered per update, enough to span window_m + lookahead_m
        self._rows = np.arange(num_envs)
        self.progress_index = np.zeros(num_envs, dtype=np.int64)
        self.route_length_m = np.zeros(num_envs)

    @property
    def progress_m(self) -> np.ndarray:
        """(N,) distance along each route of its progress point."""
        return self._along_m[self._rows, self.progress_index]

    def _grow(self, capacity: int) -> None:
        """Widen the padded arrays, padding every route with its goal point."""
        extra = capacity - self._capacity
        last_points = self._points_m[self._rows, self._last]
        last_along = self._along_m[self._rows, self._last]
        self._points_m = np.concatenate([self._points_m, np.repeat(last_points[:, None], extra, axis=1)], axis=1)
        self._along_m = np.concatenate([self._along_m, np.repeat(last_along[:, None], extra, axis=1)], axis=1)
        self._capacity = capacity

    def set_route(self, env: int, route: Route) -> None:
        """Give environment ``env`` a new route and reset its progress to the start."""
        points = np.asarray(route.points_m, dtype=float)
        along = route.cumulative_m()
        k = len(points)
        if k > self._capacity:
            self._grow(max(k, 2 * self._capacity))
        self._points_m[env, :k] = points
        self._points_m[env, k:] = points[-1]
        self._along_m[env, :k] = along
        self._along_m[env, k:] = along[-1]
        self._last[env] = k - 1
        self._has_route[env] = True
        self.progress_index[env] = 0
        self.route_length_m[env] = along[-1]
        # The window must hold every point within window_m + lookahead_m of any point, plus the
        # one after (to interpolate the subgoal), whatever the spacing of this route.
        reach = np.searchsorted(along, along + self.window_m + self.lookahead_m, side="right") - np.arange(k)
        self._window = max(self._window, int(reach.max()) + 1)

    def update(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, 2) robot positions -> (subgoal_xy (N, 2), remaining_m (N,)); advances progress.

        Progress becomes the route point nearest the robot among those within window_m ahead of
        the last progress point; the subgoal is the point lookahead_m further along the route
        (interpolated, clamped to the goal); remaining_m is the route distance from the progress
        point to the goal plus the robot's distance to the progress point.
        """
        if not self._has_route.all():
            missing = np.flatnonzero(~self._has_route).tolist()
            raise RuntimeError(f"RouteFollower.update before set_route for envs {missing}")
        xy = np.ascontiguousarray(xy, dtype=np.float64)
        subgoal = np.empty((self.num_envs, 2))
        remaining = np.empty(self.num_envs)
        _follow(
            xy,
            self._points_m,
            self._along_m,
            self._last,
            self.route_length_m,
            self.progress_index,
            self._window,
            self.window_m,
            self.lookahead_m,
            subgoal,
            remaining,
        )
        return subgoal, remaining
