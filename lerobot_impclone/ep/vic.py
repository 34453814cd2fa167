"""Variance-based stiffness baseline (VIC): stiff where demonstrations agree, compliant where they spread.

K_d(t) = clip(c_d / var_d(t), k_low, k_high): var_d(t) is the across-demonstration variance of joint d's angle
at normalised time t (each demo resampled to n points by linear interpolation), and c_d is set per joint so that
the least-variable instant gets k_high. This is the "stiffness inversely proportional to the positional variance"
reading of the paper's VIC baseline (Zhang et al. 2021 use a quadratic map instead; see the background notes §6).
"""

import numpy as np

from ..metrics.dtw import resample_linear


def variance_stiffness(demos, n: int = 500, k_low: float = 0.1, k_high: float = 10.0,
                       var_floor: float = 1e-8) -> tuple[np.ndarray, np.ndarray]:
    """demos: list of (T_k, D) joint angles, rad (>= 2 demos). Returns (K (n, D) Nm/rad, mean theta (n, D) rad).

    var_floor (rad^2) keeps the map finite where demonstrations coincide.
    """
    if len(demos) < 2:
        raise ValueError(f"need at least 2 demonstrations, got {len(demos)}")
    if not 0 < k_low <= k_high:
        raise ValueError(f"need 0 < k_low <= k_high, got {k_low}, {k_high}")
    stack = np.stack([resample_linear(np.asarray(x, float).reshape(len(x), -1), n) for x in demos])
    var = np.maximum(stack.var(axis=0), var_floor)
    scale = k_high * var.min(axis=0)
    return np.clip(scale / var, k_low, k_high), stack.mean(axis=0)
