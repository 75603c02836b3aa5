"""The navigation environment: the ``NavBatch`` interface, its batches, and Gymnasium and dm_env views.

- ``NavBatch`` and ``NavState`` (``warehouse_mj.interface``): what every consumer uses, re-exported here.
- ``batched``: ``WarehouseNavBatch``, N environments in one process (MuJoCo's C threads).
- ``parallel``: ``ParallelNavBatch``, the same interface over worker processes.
- ``world``: ``PhysicsWorld``, one layout's physics (scene, MuJoCo batch, obstacles, latency buffers).
- ``config``, ``plans``, ``rewards``, ``poses``: the task's settings, episode plans, reward terms,
  and the substep obstacle poses.
- ``gym_env`` (``WarehouseNav-v0``, registered by ``import warehouse_mj``) and ``dm_env_adapter``.

Names are imported on first use, so that ``from warehouse_mj.interface import NavState`` (as
the torch-free deploy side and the policies do) loads neither MuJoCo nor numba.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_LAZY = {
    "ENV_ID": "warehouse_mj.env.gym_env",
    "WarehouseNavEnv": "warehouse_mj.env.gym_env",
    "EnvConfig": "warehouse_mj.env.config",
    "WarehouseNavBatch": "warehouse_mj.env.batched",
    "ParallelNavBatch": "warehouse_mj.env.parallel",
    "NavBatch": "warehouse_mj.interface",
    "NavState": "warehouse_mj.interface",
}

if TYPE_CHECKING:
    from warehouse_mj.env.batched import WarehouseNavBatch
    from warehouse_mj.env.config import EnvConfig
    from warehouse_mj.env.gym_env import ENV_ID, WarehouseNavEnv
    from warehouse_mj.env.parallel import ParallelNavBatch
    from warehouse_mj.interface import NavBatch, NavState


def __getattr__(name: str) -> Any:
    """Import a public name's module when the name is first used."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


__all__ = [
    "ENV_ID",
    "EnvConfig",
    "NavBatch",
    "NavState",
    "ParallelNavBatch",
    "WarehouseNavBatch",
    "WarehouseNavEnv",
]
