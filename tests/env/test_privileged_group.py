"""The environment's privileged group: only when asked for, and the ground truth the batch reports elsewhere."""

from __future__ import annotations

import numpy as np

from warehouse_mj.env import WarehouseNavBatch
from warehouse_mj.privileged import DRAW_TERMS, PRIVILEGED_FIELDS

FIELD = {name: k for k, name in enumerate(PRIVILEGED_FIELDS)}


def test_the_group_exists_only_when_the_config_asks_for_it(small_config):
    plain = WarehouseNavBatch(small_config, num_envs=2)
    assert set(plain.reset()) == {"scan", "proprio"}
    asked = WarehouseNavBatch(small_config.replace(privileged=True), num_envs=2)
    obs = asked.reset()
    assert obs["privileged"].shape == (2, len(PRIVILEGED_FIELDS)) and obs["privileged"].dtype == np.float32
    np.testing.assert_array_equal(obs["scan"], plain.reset()["scan"])  # the actor's view is unchanged


def test_the_group_agrees_with_the_obstacles_truth_and_the_episode_s_draws(small_config):
    config = small_config.replace(density="high", randomization="sim2real", privileged=True)
    env = WarehouseNavBatch(config, num_envs=2, auto_reset=False)
    env.reset()
    for _ in range(15):
        obs, *_ = env.step(np.tile([0.8, 0.2], (2, 1)))
    for e in range(2):
        row = obs["privileged"][e]
        truth = env.obstacles(e)
        yaw = env.yaw[e]
        rotation = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])
        for kind, prefix in (("person", "person0"), ("agv", "agv0")):
            mine = [k for k, name in enumerate(truth.kinds) if name == kind]
            offsets = truth.xy_m[mine] - env.xy[e]
            nearest = mine[int(np.argmin(np.hypot(offsets[:, 0], offsets[:, 1])))]
            expected_xy = rotation @ (truth.xy_m[nearest] - env.xy[e])
            expected_v = rotation @ truth.velocity_mps[nearest]
            got = row[[FIELD[f"{prefix}_{name}"] for name in ("x_m", "y_m", "vx_mps", "vy_mps")]]
            np.testing.assert_allclose(got, [*expected_xy, *expected_v], atol=1e-5)
        recorded = [env.draws[e][t] for t in DRAW_TERMS]
        np.testing.assert_allclose(row[[FIELD[f"draw_{t}"] for t in DRAW_TERMS]], recorded, rtol=1e-6)
        assert abs(row[FIELD["robot_forward_mps"]] - env.speed[e]) < 0.1  # physics against the wheel encoders


def test_computing_the_group_changes_no_episode(small_config):
    config = small_config.replace(density="high", randomization="sim2real", timeout_base_s=1.0)
    plain, asked = WarehouseNavBatch(config, 3), WarehouseNavBatch(config.replace(privileged=True), 3)
    plain.reset(), asked.reset()
    for k in range(30):
        actions = np.column_stack([np.full(3, 0.9), 0.5 * np.sin(0.3 * k + np.arange(3))])
        a, b = plain.step(actions), asked.step(actions)
        for group in ("scan", "proprio"):
            np.testing.assert_array_equal(a[0][group], b[0][group])
        np.testing.assert_array_equal(a[1], b[1])
        assert [e["episode"] for e in a[4].get("episodes", [])] == [e["episode"] for e in b[4].get("episodes", [])]
