"""Counter-based random numbers: one independent stream per seed, whatever runs beside it.

Many learners ("lanes") are trained at once in numpy. A shared generator would make a seed's
curve depend on which other seeds, methods or learning rates share its batch. Here every draw is
a hash (SplitMix64) of (seed, stream, draw counter, position), so seed 3 gives bit-identical
numbers alone, in a 5-seed slider redraw, or inside the full figure grid.
"""

from __future__ import annotations

import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


def _splitmix64(x: np.ndarray) -> np.ndarray:
    """The SplitMix64 finaliser (Steele, Lea and Flood 2014), elementwise on uint64 (wrapping)."""
    x = x + _GOLDEN
    x = (x ^ (x >> np.uint64(30))) * _MIX1
    x = (x ^ (x >> np.uint64(27))) * _MIX2
    return x ^ (x >> np.uint64(31))


class Streams:
    """Uniform draws for a set of lanes; lane ``l`` depends only on ``seeds[l]`` and ``stream``."""

    def __init__(self, seeds: np.ndarray, stream: int) -> None:
        seeds = np.asarray(seeds, dtype=np.int64).astype(np.uint64)
        self._lane_keys = _splitmix64(_splitmix64(seeds) ^ np.uint64(stream))
        self._counter = 0
        self.n_lanes = len(seeds)

    def uniform(self, *shape: int) -> np.ndarray:
        """An array ``(n_lanes, *shape)`` of floats in [0, 1); each call draws fresh numbers."""
        self._counter += 1
        size = int(np.prod(shape, dtype=np.int64))
        positions = np.arange(size, dtype=np.uint64) + np.uint64(self._counter << 32)
        bits = _splitmix64(self._lane_keys[:, None] ^ _splitmix64(positions)[None, :])
        return ((bits >> np.uint64(11)).astype(np.float64) * 2.0**-53).reshape(-1, *shape)


class UniformBlocks:
    """Draws of one shape served from blocks of ``per_block``: one hash pass per block instead
    of one per draw (the hash costs a few dozen numpy calls). Deterministic: the block size is
    fixed, so every lane sees the same numbers whatever else runs."""

    def __init__(self, streams: Streams, shape: tuple[int, ...], per_block: int = 64) -> None:
        self._streams = streams
        self._shape = shape
        self._per_block = per_block
        self._block = np.empty((streams.n_lanes, 0, *shape))
        self._next = 0

    def next(self) -> np.ndarray:
        """The next draw, an array (n_lanes, *shape) of floats in [0, 1)."""
        if self._next == self._block.shape[1]:
            self._block = self._streams.uniform(self._per_block, *self._shape)
            self._next = 0
        self._next += 1
        return self._block[:, self._next - 1]
