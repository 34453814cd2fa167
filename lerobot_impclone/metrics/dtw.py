"""DTW-RMSE, the paper's torque-tracking error ("Evaluation Criteria").

Reference: every training trajectory resampled to N = 500 points by linear interpolation over its own normalised
time, then averaged across trials. Error of a test trajectory s against the reference r, per joint: the exact DTW
path P = {(i_l, j_l)} with squared local cost (dtaidistance `dtw.warping_path`, no window), then
RMSE = sqrt(mean over the L path pairs of (s_j - r_i)^2).

Tie-break / path length: RMSE divides by L, so equal-cost paths of different length can give different values.
We take dtaidistance's path as it is (its own backtrack from the last cell, reference as the first series) and
do not re-rank ties; tests/test_dtw.py pins the path it returns on hand-checked examples, so a change of that
rule in the library shows up as a test failure.
Follower torques have the opposite sign of the leader's: pass `flip_reference_sign=True` to compare a follower
trajectory with a leader-derived reference (the paper flips the reference).
"""

import numpy as np

N_REFERENCE = 500


def resample_linear(trajectory, n: int = N_REFERENCE) -> np.ndarray:
    """(T,) or (T, D) -> (n,) or (n, D) by linear interpolation on normalised time [0, 1]."""
    x = np.asarray(trajectory, dtype=float)
    if x.ndim not in (1, 2) or x.shape[0] < 2:
        raise ValueError(f"trajectory must be (T,) or (T, D) with T >= 2, got shape {x.shape}")
    src, dst = np.linspace(0.0, 1.0, x.shape[0]), np.linspace(0.0, 1.0, n)
    if x.ndim == 1:
        return np.interp(dst, src, x)
    return np.stack([np.interp(dst, src, x[:, d]) for d in range(x.shape[1])], axis=1)


def reference_trajectory(trajectories, n: int = N_REFERENCE) -> np.ndarray:
    """Mean of the training trajectories (list of (T_k,) or (T_k, D), lengths may differ) after resampling to n."""
    if len(trajectories) == 0:
        raise ValueError("no training trajectories")
    return np.mean([resample_linear(x, n) for x in trajectories], axis=0)


def dtw_rmse(test, reference, flip_reference_sign: bool = False, resample: bool = True) -> np.ndarray:
    """DTW-RMSE per joint of `test` (T, D) or (T,) against `reference` (N, D) or (N,); returns (D,) or a float.

    Units are those of the inputs (Nm for torques). resample: first resample the test trajectory linearly to the
    reference's length N, as the paper compares two series of length N; False uses it as given.
    """
    from dtaidistance import dtw  # C extension; imported here to keep `lerobot_impclone.metrics` light

    s, r = np.asarray(test, dtype=float), np.asarray(reference, dtype=float)
    if flip_reference_sign:
        r = -r
    if s.ndim != r.ndim or s.ndim not in (1, 2) or (s.ndim == 2 and s.shape[1] != r.shape[1]):
        raise ValueError(f"test shape {s.shape} and reference shape {r.shape} must both be (T,) or (T, D), same D")
    if s.ndim == 1:
        return float(dtw_rmse(s[:, None], r[:, None], resample=resample)[0])
    if resample:
        s = resample_linear(s, r.shape[0])
    out = np.empty(s.shape[1])
    for d in range(s.shape[1]):
        path = np.asarray(dtw.warping_path(r[:, d], s[:, d], use_c=True))  # (i into reference, j into test)
        out[d] = np.sqrt(np.mean((s[path[:, 1], d] - r[path[:, 0], d]) ** 2))
    return out
