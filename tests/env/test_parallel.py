"""The process-parallel batch: same episodes as the single-process batch, merged infos, clean shutdown."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.env import WarehouseNavBatch
from warehouse_mj.env.parallel import ParallelNavBatch
from warehouse_mj.errors import UserError


def test_parallel_batch_runs_the_same_episodes(small_config):
    single = WarehouseNavBatch(small_config, num_envs=4)
    parallel = ParallelNavBatch(small_config, num_envs=4, workers=2)
    try:
        obs_s = single.reset()
        obs_p = parallel.reset()
        np.testing.assert_array_equal(obs_s["scan"], obs_p["scan"])
        finished = []
        for k in range(40):
            actions = np.tile([0.7, 0.4 * np.sin(0.2 * k)], (4, 1))
            obs_s, reward_s, term_s, trunc_s, info_s = single.step(actions)
            obs_p, reward_p, _, _, info_p = parallel.step(actions)
            if term_s.any() or trunc_s.any():
                finished.append(k)
                break  # after an auto-reset the two number their next episodes differently
            np.testing.assert_array_equal(obs_s["proprio"], obs_p["proprio"])
            np.testing.assert_array_equal(reward_s, reward_p)
            np.testing.assert_array_equal(info_s["near_miss_penalty"], info_p["near_miss_penalty"])
            assert set(info_p["reward_terms"]) == set(info_s["reward_terms"])
        if finished:
            assert [e["env"] for e in info_p["episodes"]] == [e["env"] for e in info_s["episodes"]]
            np.testing.assert_array_equal(info_p["done_ids"], info_s["done_ids"])
    finally:
        parallel.close()


def test_parallel_episode_numbers_never_collide(small_config):
    parallel = ParallelNavBatch(
        small_config.replace(timeout_base_s=0.3, timeout_speed_fraction=100.0), num_envs=4, workers=2
    )
    try:
        parallel.reset()
        seen = []
        for _ in range(12):
            *_, info = parallel.step(np.zeros((4, 2)))
            seen += [e["episode"] for e in info.get("episodes", ())]
        assert len(seen) >= 8 and len(seen) == len(set(seen))
    finally:
        parallel.close()


def test_parallel_errors_are_raised_in_the_parent(small_config):
    with pytest.raises(UserError, match="rush"):
        ParallelNavBatch(small_config.replace(density="rush"), num_envs=2, workers=2)
    parallel = ParallelNavBatch(small_config, num_envs=2, workers=2)
    try:
        parallel.reset()
        with pytest.raises(UserError, match="shape"):
            parallel.step(np.zeros((3, 2)))
    finally:
        parallel.close()
    parallel.close()  # twice is harmless


def test_parallel_batch_answers_people_awareness_like_the_single_batch(small_config):
    config = small_config.replace(density="high")
    single = WarehouseNavBatch(config, num_envs=4, auto_reset=False)  # no renumbering after an episode ends
    parallel = ParallelNavBatch(config, num_envs=4, workers=2, auto_reset=False)
    try:
        single.reset()
        parallel.reset()
        for _ in range(20):
            single.step(np.tile([0.3, 0.0], (4, 1)))
            parallel.step(np.tile([0.3, 0.0], (4, 1)))
        for env in range(4):
            a, b = single.people_awareness(env), parallel.people_awareness(env)
            np.testing.assert_array_equal(a.attentive, b.attentive)
            np.testing.assert_array_equal(a.noticed, b.noticed)
            np.testing.assert_array_equal(a.giving_way, b.giving_way)
    finally:
        parallel.close()
