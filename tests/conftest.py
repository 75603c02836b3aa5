from __future__ import annotations

import mujoco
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
