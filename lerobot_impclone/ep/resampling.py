"""Resampling schemes for one filter: normalised weights (N,) -> ancestor indices (N,), numba-compiled.

Each scheme turns N sorted positions in [0, 1) into ancestors by inverting the weights' CDF; they differ only
in how the positions are drawn. Random numbers come from `rng.uniform(key, counter0 + j)`.
"""

import numpy as np
from numba import njit

from .rng import uniform

SYSTEMATIC, STRATIFIED, MULTINOMIAL, RESIDUAL = 0, 1, 2, 3
SCHEME_CODES = {"systematic": SYSTEMATIC, "stratified": STRATIFIED, "multinomial": MULTINOMIAL, "residual": RESIDUAL}


@njit(cache=True, error_model="numpy")
def _inverse_cdf(weights, positions, out, start):
    """Write to out[start:start+len(positions)] the index i with cdf[i-1] <= p < cdf[i] for sorted positions p."""
    n = weights.size
    i = 0
    cdf = weights[0]
    for j in range(positions.size):
        while positions[j] >= cdf and i < n - 1:
            i += 1
            cdf += weights[i]
        out[start + j] = i


@njit(cache=True, error_model="numpy")
def _sorted_uniforms(m, key, counter0):
    """m sorted iid uniforms in [0, 1), from normalised cumulative exponential spacings."""
    spacings = np.empty(m + 1)
    for j in range(m + 1):
        spacings[j] = -np.log(1.0 - uniform(key, counter0 + j))
    positions = np.cumsum(spacings)
    return positions[:m] / positions[m]


@njit(cache=True, error_model="numpy")
def resample(weights, scheme, key, counter0, out):
    """Fill `out` (int, N) with ancestor indices drawn from normalised `weights` (float64, N) by `scheme` code."""
    n = weights.size
    if scheme == RESIDUAL:
        copies = np.floor(n * weights)
        k = 0
        for i in range(n):
            for _ in range(int(copies[i])):
                out[k] = i
                k += 1
        rest = n - k
        if rest > 0:
            residual = n * weights - copies
            _inverse_cdf(residual / residual.sum(), _sorted_uniforms(rest, key, counter0), out, k)
        return
    if scheme == MULTINOMIAL:
        positions = _sorted_uniforms(n, key, counter0)
    else:
        positions = np.arange(n).astype(np.float64)
        if scheme == SYSTEMATIC:
            positions += uniform(key, counter0)
        else:
            for j in range(n):
                positions[j] += uniform(key, counter0 + j)
        positions /= n
    _inverse_cdf(weights, positions, out, 0)
