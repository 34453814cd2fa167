"""float32 log, exp and sincos written as plain arithmetic on arrays, so that numba/LLVM vectorises them.

numba without Intel SVML calls scalar libm for np.log/np.exp/np.sin, which keeps the particle loops scalar. These
block functions work in place on contiguous float32 arrays (float bits are read and written through int32
views). Max relative error about 1e-6 (checked against NumPy in the tests).
"""

import numpy as np
from numba import njit

_LN2 = np.float32(np.log(2.0))
_LOG2E = np.float32(1 / np.log(2.0))
_PI = np.float32(np.pi)
_HALF_PI = np.float32(np.pi / 2)
_EXP_MIN = np.float32(-87.0)  # exp(-87) ~ 1.6e-38 is still a normal float32
_MANT = np.int32(0x7FFFFF)
_ONE_BITS = np.int32(0x3F800000)


@njit(cache=True, fastmath=True, error_model="numpy")
def log_inplace(x, exponent):
    """x <- ln(x) for positive normal float32 x (N,); exponent is float32 scratch (N,)."""
    bits = x.view(np.int32)
    for i in range(x.size):
        exponent[i] = np.float32((bits[i] >> 23) - 127)
        bits[i] = (bits[i] & _MANT) | _ONE_BITS  # mantissa m in [1, 2)
    for i in range(x.size):
        s = (x[i] - np.float32(1.0)) / (x[i] + np.float32(1.0))  # ln m = 2 atanh(s), s in [0, 1/3)
        s2 = s * s
        series = np.float32(1 / 9) * s2 + np.float32(1 / 7)
        series = series * s2 + np.float32(1 / 5)
        series = series * s2 + np.float32(1 / 3)
        series = series * s2 + np.float32(1.0)
        x[i] = np.float32(2.0) * s * series + exponent[i] * _LN2


@njit(cache=True, fastmath=True, error_model="numpy")
def exp_inplace(x, scale_bits):
    """x <- exp(x) for float32 x (N,) in [-87, 88] (x < -87 gives exp(-87)); scale_bits is int32 scratch (N,)."""
    for i in range(x.size):
        xi = max(x[i], _EXP_MIN)
        n = np.floor(xi * _LOG2E + np.float32(0.5))
        f = xi - n * _LN2  # |f| <= ln2 / 2
        p = np.float32(1 / 720) * f + np.float32(1 / 120)
        p = p * f + np.float32(1 / 24)
        p = p * f + np.float32(1 / 6)
        p = p * f + np.float32(0.5)
        p = p * f + np.float32(1.0)
        x[i] = p * f + np.float32(1.0)
        scale_bits[i] = (np.int32(n) + np.int32(127)) << 23  # the float32 2^n
    scale = scale_bits.view(np.float32)
    for i in range(x.size):
        x[i] *= scale[i]


@njit(inline="always", cache=True, fastmath=True, error_model="numpy")
def sincos_turns(u):
    """(sin 2 pi u, cos 2 pi u) for float32 u in [0, 1), by folding to [-pi/2, pi/2] and Taylor polynomials."""
    x = np.float32(2.0) * _PI * (u - np.float32(0.5))  # in [-pi, pi); sin/cos(2 pi u) = -sin/cos(x)
    folded = abs(x) > _HALF_PI
    y = ((_PI - x) if x > 0 else (-_PI - x)) if folded else x
    y2 = y * y
    s = np.float32(-1 / 39916800) * y2 + np.float32(1 / 362880)
    s = s * y2 - np.float32(1 / 5040)
    s = s * y2 + np.float32(1 / 120)
    s = s * y2 - np.float32(1 / 6)
    s = (s * y2 + np.float32(1.0)) * y
    c = np.float32(1 / 479001600) * y2 - np.float32(1 / 3628800)
    c = c * y2 + np.float32(1 / 40320)
    c = c * y2 - np.float32(1 / 720)
    c = c * y2 + np.float32(1 / 24)
    c = c * y2 - np.float32(0.5)
    c = c * y2 + np.float32(1.0)
    return -s, (c if folded else -c)
