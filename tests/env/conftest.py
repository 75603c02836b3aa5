from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from warehouse_mj.env import EnvConfig
from warehouse_mj.env.batched import WarehouseNavBatch


@pytest.fixture
def small_config() -> EnvConfig:
    """A small warehouse at medium density with nominal randomization: quick to build and step."""
    return EnvConfig(layout_preset="small", layout_seeds=(3,), density="medium", seed=11)


def _place_robot(env: WarehouseNavBatch, xy: np.ndarray, yaw_rad: float) -> None:
    """Move environment 0's robot to (xy, yaw) on the floor, at rest."""
    world = env.worlds[0]
    root = world.index.root_qpos
    world.qpos[0, root : root + 2] = xy
    world.qpos[0, root + 3 : root + 7] = [math.cos(0.5 * yaw_rad), 0.0, 0.0, math.sin(0.5 * yaw_rad)]
    world.qvel[0] = 0.0
    world.batch.forward(np.array([0]))


@pytest.fixture
def place_robot() -> Callable[[WarehouseNavBatch, np.ndarray, float], None]:
    """``place_robot(env, xy, yaw_rad)``: a scripted scene's robot where the test wants it, standing."""
    return _place_robot


@pytest.fixture(scope="module")
def corridor(open_corridor, robot) -> tuple[np.ndarray, np.ndarray]:
    """Two points 5 m apart along an open aisle of medium layout 0: room for one scripted encounter."""
    from warehouse_mj.layout import PRESETS, generate_layout

    return open_corridor(generate_layout(PRESETS["medium"], 0, robot, preset="medium"), 5.0)
