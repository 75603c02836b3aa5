"""Reproducible random streams for batches of environments, vectorized over the batch.

The per-step loop needs fresh random numbers for every environment (lidar noise, people's
random walks) without a Python loop over environments, and environment i's numbers must not
depend on how many other environments share the batch: a Gymnasium env and slot i of a
64-env batch that run the same episode must see the same draws, bit for bit.

``BatchRNG`` is counter-based: a draw is a hash of (the environment's 64-bit key, its call
counter, the element's index), so every environment owns an independent stream, and a call
advances only the counters of the environments it draws for. The hash is SplitMix64's
finaliser, plenty for simulation noise (it is not for cryptography).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_LANE_MIX = np.uint64(0xD6E8FEB86659FD93)
_COUNTER_STRIDE = np.uint64(0xD1B54A32D192ED03)
_LANE_STRIDE = np.uint64(0x8CB92BA72F3D8DD7)
_BITS = 26  # each 64-bit hash yields two 26-bit uniforms
_HALF_MASK = np.uint64((1 << _BITS) - 1)
_TO_UNIT = 1.0 / float(1 << _BITS)
_TABLE_SIZE = 1 << 20  # values in each noise table
_TABLE_SEED = 0x5EED_1DA2


@lru_cache(maxsize=1)
def noise_tables(max_width: int = 4096) -> tuple[np.ndarray, np.ndarray]:
    """Fixed tables of standard normals and uniforms (float32), padded so any window fits."""
    rng = np.random.default_rng(_TABLE_SEED)
    normals = rng.standard_normal(_TABLE_SIZE + max_width, dtype=np.float32)
    uniforms = rng.random(_TABLE_SIZE + max_width, dtype=np.float32)
    return normals, uniforms


@njit(cache=True)
def _splitmix(x: np.uint64) -> np.uint64:
    """SplitMix64 finaliser on a uint64 (wrapping arithmetic), compiled for _draw."""
    z = x + _GOLDEN
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


@njit(cache=True)
def _draw(keys: np.ndarray, counters: np.ndarray, out: np.ndarray, normal: bool) -> None:
    """Fill out (n, count): env i's values of call number counters[i] of its stream keys[i].

    Each 64-bit hash of (key, counter, lane) gives two 26-bit uniforms, "high" and "low"; a row
    holds the pairs' highs first, then their lows. For normals each pair goes through Box-Muller
    (radius from the high, angle from the low): the cosines first, then the sines.
    """
    count = out.shape[1]
    pairs = (count + 1) // 2
    for i in range(len(keys)):
        base = _splitmix(keys[i] ^ (counters[i] * _COUNTER_STRIDE))
        for lane in range(pairs):
            z = base + np.uint64(lane + 1) * _LANE_STRIDE
            z = (z ^ (z >> np.uint64(32))) * _LANE_MIX
            z ^= z >> np.uint64(29)
            high = float(z >> np.uint64(64 - _BITS)) * _TO_UNIT
            low = float((z >> np.uint64(6)) & _HALF_MASK) * _TO_UNIT
            if normal:
                radius = math.sqrt(-2.0 * math.log(high + 0.5 * _TO_UNIT))
                angle = 2.0 * math.pi * low
                first, second = radius * math.cos(angle), radius * math.sin(angle)
            else:
                first, second = high, low
            out[i, lane] = first
            if pairs + lane < count:
                out[i, pairs + lane] = second


def episode_key(seed: int, *stream: int) -> int:
    """A 64-bit key for one stream of one episode: hash of (seed, episode index, purpose, ...)."""
    sequence = np.random.SeedSequence([int(seed), *(int(s) for s in stream)])
    return int(sequence.generate_state(1, dtype=np.uint64)[0])


class BatchRNG:
    """Independent counter-based streams, one per environment of a batch."""

    def __init__(self, num_envs: int) -> None:
        self.keys = np.zeros(num_envs, dtype=np.uint64)
        self.counters = np.zeros(num_envs, dtype=np.uint64)

    def seed(self, ids: np.ndarray, keys: np.ndarray) -> None:
        """Give environments ``ids`` new keys (see episode_key) and restart their counters."""
        self.keys[ids] = np.asarray(keys, dtype=np.uint64)
        self.counters[ids] = 0

    def _draw(self, count: int, ids: np.ndarray | None, normal: bool) -> np.ndarray:
        """(n_envs, count) uniforms or normals from one call of the selected envs."""
        if ids is None:
            keys, counters = self.keys, self.counters
        else:
            ids = np.asarray(ids, dtype=np.intp)
            keys, counters = self.keys[ids], self.counters[ids]
        out = np.empty((len(keys), count))
        _draw(keys, counters, out, normal)
        if ids is None:
            self.counters += np.uint64(1)
        else:
            self.counters[ids] += np.uint64(1)
        return out

    def uniform(self, shape: tuple[int, ...], ids: np.ndarray | None = None) -> np.ndarray:
        """Uniform floats in [0, 1) on a 2^-26 grid, shape (n_envs, *shape): one call per environment."""
        out = self._draw(int(np.prod(shape, dtype=np.int64)), ids, normal=False)
        return out.reshape((out.shape[0], *shape))

    def normal(self, shape: tuple[int, ...], ids: np.ndarray | None = None) -> np.ndarray:
        """Standard normal floats, shape (n_envs, *shape): Box-Muller, two normals per hash."""
        out = self._draw(int(np.prod(shape, dtype=np.int64)), ids, normal=True)
        return out.reshape((out.shape[0], *shape))

    def window_offsets(self, width: int, ids: np.ndarray | None = None) -> np.ndarray:
        """(n_envs,) int64 starts of ``width``-value windows of the noise tables (see noise_tables).

        About ten times cheaper than ``normal`` or ``uniform`` for a whole scan of sensor noise:
        one draw per environment, its window read from a fixed table. Two draws overlap only if
        their offsets fall within ``width`` of each other (chance width / 2^20).
        """
        if width > len(noise_tables()[0]) - _TABLE_SIZE:
            raise ValueError(f"window of {width} values is wider than the noise table's padding")
        return (self.uniform((1,), ids)[:, 0] * _TABLE_SIZE).astype(np.int64)
