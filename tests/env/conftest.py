from __future__ import annotations

import pytest

from warehouse_mj.env import EnvConfig


@pytest.fixture
def small_config() -> EnvConfig:
    """A small warehouse at medium density with nominal randomization: quick to build and step."""
    return EnvConfig(layout_preset="small", layout_seeds=(3,), density="medium", seed=11)
