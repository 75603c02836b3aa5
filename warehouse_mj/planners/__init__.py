"""Planners: the global route planner (route.py); local planners such as DWA come later."""

from __future__ import annotations

from warehouse_mj.planners.route import Route, RouteError, RouteFollower, RoutePlanner

__all__ = ["Route", "RouteError", "RouteFollower", "RoutePlanner"]
