"""The navigation environment: batched (numpy), Gymnasium (``WarehouseNav-v0``) and dm_env.

Importing this package registers ``WarehouseNav-v0`` with Gymnasium; without importing it,
``gymnasium.make("warehouse_mj.env:WarehouseNav-v0")`` imports it for you.
"""

from __future__ import annotations

from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.env.gym_env import ENV_ID, WarehouseNavEnv, register

register()

__all__ = ["ENV_ID", "EnvConfig", "WarehouseNavBatch", "WarehouseNavEnv"]
