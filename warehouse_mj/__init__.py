"""warehouse-mj: warehouse robot navigation in MuJoCo, with near-miss-aware training.

The simulation package imports and simulates without torch, and never imports the training code
(``warehouse_mj_train``), which builds on it. Importing it registers ``WarehouseNav-v0`` with
Gymnasium by name only: the environment's modules load when ``gymnasium.make`` first asks.
"""

from __future__ import annotations

# Before anything imports mujoco, which reads MUJOCO_GL once: EGL on an NVIDIA GPU, else OSMesa
# (headless servers have no display for MuJoCo's GLFW default). A value already set is kept.
from warehouse_mj.render.gl import configure_gl

configure_gl()

from warehouse_mj.env.gym_registration import register_gym_env  # noqa: E402 (after configure_gl)

register_gym_env()

__version__ = "0.1.0"
