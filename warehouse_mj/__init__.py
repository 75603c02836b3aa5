"""warehouse-mj: warehouse robot navigation in MuJoCo, with near-miss-aware training.

The simulation package imports and simulates without torch: the RL side lives in ``training/``.
"""

from __future__ import annotations

# Before anything imports mujoco, which reads MUJOCO_GL once: EGL on an NVIDIA GPU, else OSMesa
# (headless servers have no display for MuJoCo's GLFW default). A value already set is kept.
from warehouse_mj.render.gl import configure_gl

configure_gl()

__version__ = "0.1.0"
