from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from warehouse_mj import assets
from warehouse_mj.robot import RobotSpec, load_robot_spec


@pytest.fixture(scope="session")
def robot() -> RobotSpec:
    return load_robot_spec()


@pytest.fixture(scope="session")
def scene_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_SCENE_XML))


def _warning_counts(data: mujoco.MjData) -> dict[str, int]:
    """Non-zero MuJoCo warning counters by name."""
    return {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning) if w.number}


@pytest.fixture(scope="session")
def warning_counts():
    """A function: MjData -> its non-zero warning counters by name."""
    return _warning_counts


def _open_floor(layout, clearance_m: float, count: int, seed: int = 0) -> np.ndarray:
    """Random points of the layout with at least ``clearance_m`` to every rack and wall."""
    grid = layout.grid
    cells = np.flatnonzero(grid.clearance_m.ravel() >= clearance_m)
    rng = np.random.default_rng(seed)
    rows_cols = np.column_stack(np.divmod(rng.choice(cells, count), grid.shape[1]))
    return np.asarray(grid.origin_m) + (rows_cols[:, ::-1] + 0.5) * grid.resolution_m


def _open_corridor(layout, length_m: float, clearance_m: float = 1.2) -> tuple[np.ndarray, np.ndarray]:
    """Two points ``length_m`` apart with ``clearance_m`` to racks and walls all along the segment."""
    grid = layout.grid
    size = np.array(grid.shape)[::-1]
    for start in _open_floor(layout, clearance_m, 400):
        for angle in np.linspace(-math.pi, math.pi, 16, endpoint=False):
            end = start + length_m * np.array([math.cos(angle), math.sin(angle)])
            points = start + np.linspace(0.0, 1.0, 30)[:, None] * (end - start)
            cells = ((points - np.asarray(grid.origin_m)) / grid.resolution_m).astype(int)
            if np.all((cells >= 0) & (cells < size)) and np.all(
                grid.clearance_m[cells[:, 1], cells[:, 0]] >= clearance_m
            ):
                return start, end
    raise AssertionError("no open corridor found")


@pytest.fixture(scope="session")
def open_floor():
    """A function (layout, clearance_m, count, seed=0) -> (count, 2) points in open floor."""
    return _open_floor


@pytest.fixture(scope="session")
def open_corridor():
    """A function (layout, length_m) -> (a, b): scripted scenes' two ends of a clear straight corridor."""
    return _open_corridor
