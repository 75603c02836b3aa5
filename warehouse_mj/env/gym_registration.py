"""``WarehouseNav-v0`` in Gymnasium's registry, by name: nothing of the environment is imported here.

``import warehouse_mj`` calls ``register_gym_env``, so ``gymnasium.make("WarehouseNav-v0")`` works
after importing the package (or ``gymnasium.make("warehouse_mj:WarehouseNav-v0")`` without it).
The entry point is a string: MuJoCo, numba and the batch load only when an environment is made.
"""

from __future__ import annotations

GYM_ENV_ID = "WarehouseNav-v0"
_ENTRY_POINT = "warehouse_mj.env.gym_env:WarehouseNavEnv"


def register_gym_env() -> None:
    """Register WarehouseNav-v0 once; a Python without Gymnasium simply has no registration."""
    try:
        import gymnasium
    except ImportError:
        return
    if GYM_ENV_ID not in gymnasium.registry:
        gymnasium.register(id=GYM_ENV_ID, entry_point=_ENTRY_POINT)
