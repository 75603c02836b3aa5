"""Warehouse layouts: parameters and presets, seeded generation, MJCF, occupancy grid, map."""

from __future__ import annotations

from warehouse_mj.layout.generator import generate_layout
from warehouse_mj.layout.params import PRESETS, LayoutError, LayoutParams, preset
from warehouse_mj.layout.types import Layout, Pose, load_layout

__all__ = ["PRESETS", "Layout", "LayoutError", "LayoutParams", "Pose", "generate_layout", "load_layout", "preset"]
