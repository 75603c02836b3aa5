"""Warehouse layouts: parameters and presets, seeded generation, MJCF, occupancy grid, map.

The names below are imported on first use (PEP 562): the command line reads the presets and
the parameter fields (``warehouse_mj.layout.params``) while building ``--help``, and the
generator would load MuJoCo, scipy and OpenCV for nothing.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from warehouse_mj.layout.generator import generate_layout
    from warehouse_mj.layout.params import PRESETS, LayoutError, LayoutParams, preset
    from warehouse_mj.layout.types import Layout, Pose, load_layout

_HOMES = {
    "PRESETS": "params",
    "LayoutError": "params",
    "LayoutParams": "params",
    "preset": "params",
    "generate_layout": "generator",
    "Layout": "types",
    "Pose": "types",
    "load_layout": "types",
}


def __getattr__(name: str) -> Any:
    """Import an exported name's module when the name is first asked for."""
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_HOMES[name]}"), name)
    globals()[name] = value
    return value


__all__ = ["PRESETS", "Layout", "LayoutError", "LayoutParams", "Pose", "generate_layout", "load_layout", "preset"]
