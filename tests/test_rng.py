from __future__ import annotations

import numpy as np

from warehouse_mj.rng import BatchRNG, episode_key


def _seeded(n: int, offset: int = 0) -> BatchRNG:
    rng = BatchRNG(n)
    rng.seed(np.arange(n), [episode_key(7, offset + i) for i in range(n)])
    return rng


def test_distributions_are_right():
    rng = _seeded(64)
    u = rng.uniform((500,))
    z = rng.normal((500,))
    assert u.shape == z.shape == (64, 500)
    assert u.min() >= 0.0 and u.max() < 1.0
    assert abs(u.mean() - 0.5) < 0.01 and abs(u.std() - 12**-0.5) < 0.01
    assert abs(z.mean()) < 0.02 and abs(z.std() - 1.0) < 0.02


def test_an_environment_draws_the_same_alone_or_in_a_batch():
    alone = _seeded(1, offset=5)
    batch = _seeded(16)
    for _ in range(3):
        np.testing.assert_array_equal(alone.normal((7, 3))[0], batch.normal((7, 3))[5])
        np.testing.assert_array_equal(alone.uniform((11,))[0], batch.uniform((11,))[5])


def test_drawing_for_a_subset_advances_only_that_subset():
    a, b = _seeded(4), _seeded(4)
    a.uniform((3,), ids=np.array([1]))
    np.testing.assert_array_equal(a.uniform((3,))[[0, 2, 3]], b.uniform((3,))[[0, 2, 3]])


def test_successive_calls_and_environments_differ():
    rng = _seeded(2)
    first, second = rng.uniform((8,)), rng.uniform((8,))
    assert not np.array_equal(first, second)
    assert not np.array_equal(first[0], first[1])


def test_episode_keys_differ_by_stream():
    assert len({episode_key(0, e, s) for e in range(20) for s in range(4)}) == 80
