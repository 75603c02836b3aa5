"""Warming the route planners changes no episode: the same routes, computed earlier (issue 21)."""

from __future__ import annotations

import numpy as np

from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig

CONFIG = EnvConfig(layout_preset="small", layout_seeds=(3,), density="low", threads=1)


def test_warm_planners_give_the_same_episodes_and_compute_no_field_in_resets():
    cold, warm = WarehouseNavBatch(CONFIG, 3, auto_reset=False), WarehouseNavBatch(CONFIG, 3, auto_reset=False)
    warm.warm_route_planners()
    planner = warm.worlds[0].planner
    computed = planner.fields_computed
    assert computed > 0 and cold.worlds[0].planner.fields_computed == 0
    try:
        for episodes in (np.array([0, 1, 2]), np.array([7, 8, 9])):
            cold.reset_envs(np.arange(3), episodes)
            warm.reset_envs(np.arange(3), episodes)
            for env in range(3):
                np.testing.assert_array_equal(cold.route_m(env), warm.route_m(env))
            np.testing.assert_array_equal(cold.state().xy_m, warm.state().xy_m)
        assert planner.fields_computed == computed  # every goal's field was there already
        assert cold.worlds[0].planner.fields_computed > 0
    finally:
        cold.close()
        warm.close()
