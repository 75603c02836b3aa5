"""Planners: the global route planner (route.py) and the DWA local planner baseline (dwa.py)."""

from __future__ import annotations

from warehouse_mj.planners.dwa import DWAConfig, DWAPolicy
from warehouse_mj.planners.route import Route, RouteError, RouteFollower, RoutePlanner

__all__ = ["DWAConfig", "DWAPolicy", "Route", "RouteError", "RouteFollower", "RoutePlanner"]
