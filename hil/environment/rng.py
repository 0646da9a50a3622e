"""Seeded random streams (compiled, allocation-free): SplitMix64 with Box-Muller normals.

Each random process (each deck-motion axis, each wake component) owns a stream: a one-element
uint64 state array. Streams are derived from the configuration seed and a stream number, so a run is
reproducible and adding a stream does not change the others.
"""

import math

import numpy as np
from numba import njit

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_INV53 = 1.0 / 9007199254740992.0


@njit(cache=True, inline="always")
def _mix(z):
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@njit(cache=True, inline="always")
def next_uniform(state, k):
    """Uniform double in (0, 1) from stream k of `state` (uint64 array)."""
    state[k] += _GOLDEN
    return (np.float64(_mix(state[k]) >> _S11) + 0.5) * _INV53


@njit(cache=True, inline="always")
def next_normal(state, k):
    """Standard normal from stream k (Box-Muller, one draw per call)."""
    u1 = next_uniform(state, k)
    u2 = next_uniform(state, k)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


def seed_streams(seed: int, n: int) -> np.ndarray:
    """State array for n independent streams from one seed."""
    out = np.empty(n, dtype=np.uint64)
    for k in range(n):
        out[k] = int(_mix(np.uint64((seed * 0x632BE59BD9B4E019 + k * 0x9E3779B97F4A7C15) % 2**64)))
    return out
