"""Counter-based random numbers for the filter kernel: every draw is a pure function of (key, counter).

The generator is SplitMix64 evaluated at an arbitrary position: draw c of stream `key` is
mix64(key + (c + 1) * GOLDEN), the (c+1)-th output of a SplitMix64 seeded with `key` (SplitMix64 passes
BigCrush). Because no state is carried, the particle loop has no loop-carried dependency (it vectorises), the
result does not depend on threads or on how filters are batched, and no draw is ever reused: each
(stream, step, particle) has its own counter. Streams are keyed by hashing (seed, episode, DOF, purpose).

Normals come from Box-Muller on two 24-bit float32 uniforms (one 64-bit output per normal pair), so |z| <= 5.9,
with the vectorisable float32 log/sincos of `vmath`.
"""

import numpy as np
from numba import njit

from .vmath import log_inplace, sincos_turns

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31 = np.uint64(30), np.uint64(27), np.uint64(31)
_S40, _S11 = np.uint64(40), np.uint64(11)
_LOW24 = np.uint64(0xFFFFFF)
_TWO_M24 = np.float32(2.0**-24)
_TWO_M53 = 2.0**-53

# Stream purposes, hashed into the key so that the draws of different uses never coincide.
INIT, PROPAGATE, RESAMPLE = 1, 2, 3


@njit(inline="always", cache=True, error_model="numpy")
def mix64(x):
    """SplitMix64 finaliser: a bijective avalanche hash of a uint64."""
    x = np.uint64(x)
    x = (x ^ (x >> _S30)) * _M1
    x = (x ^ (x >> _S27)) * _M2
    return x ^ (x >> _S31)


@njit(cache=True, error_model="numpy")
def stream_key(seed, episode, dof, purpose):
    """uint64 key of the stream for (seed, episode index, DOF index, purpose); all non-negative ints."""
    x = mix64(np.uint64(seed) ^ _GOLDEN)
    x = mix64(x + np.uint64(episode))
    x = mix64(x + np.uint64(dof) * _GOLDEN)
    return mix64(x + np.uint64(purpose))


@njit(inline="always", cache=True, error_model="numpy")
def _draw(key, counter):
    return mix64(np.uint64(key) + (np.uint64(counter) + np.uint64(1)) * _GOLDEN)


@njit(inline="always", cache=True, error_model="numpy")
def uniform(key, counter):
    """float64 uniform in [0, 1) with 53 random bits."""
    return np.float64(_draw(key, counter) >> _S11) * _TWO_M53


@njit(inline="always", cache=True, error_model="numpy")
def uniform_pair(key, counter):
    """Two float32 uniforms from one draw: the first in (0, 1), the second in [0, 1), 24 bits each."""
    z = _draw(key, counter)
    u_open = (np.float32(z >> _S40) + np.float32(0.5)) * _TWO_M24
    u = np.float32(z & _LOW24) * _TWO_M24
    return u_open, u


@njit(cache=True, fastmath=True, error_model="numpy")
def fill_normals(key, counter0, z1, z2, scratch):
    """Fill float32 arrays z1, z2 (N,) with standard normals from draws counter0 .. counter0+N-1 of `key`.

    scratch: float32 (N,). Draw counter0+i gives the Box-Muller pair (z1[i], z2[i]).
    """
    for i in range(z1.size):
        z1[i], z2[i] = uniform_pair(key, counter0 + i)
    log_inplace(z1, scratch)
    for i in range(z1.size):
        r = np.sqrt(np.float32(-2.0) * z1[i])
        s, c = sincos_turns(z2[i])
        z1[i] = r * c
        z2[i] = r * s
