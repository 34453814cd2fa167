"""The EP model tau = K_eq (theta_eq - theta): the filter's state-space model, torque reconstruction and NRMSE.

The state-space functions are scalar numba functions inlined into the filter kernel (one particle, one step);
`reconstruct_torque` and `nrmse` are their NumPy counterparts for whole arrays.
"""

import numpy as np
from numba import njit


@njit(inline="always", cache=True, error_model="numpy")
def ep_torque(k_eq, theta_eq, theta):
    """tau = K_eq (theta_eq - theta), Nm, from Nm/rad and rad."""
    return k_eq * (theta_eq - theta)


@njit(inline="always", cache=True, error_model="numpy")
def transition(k_prev, theta_eq_prev, theta, eps_k, eps_theta, gamma, beta, k_min):
    """One step of the paper's transition for one particle; returns (K_t, theta_eq_t).

    theta_eq_t = theta_eq_{t-1} + alpha (theta_t - theta_eq_{t-1}) + eps_theta, alpha = gamma / (1 + beta K_{t-1});
    K_t = max(K_{t-1} + eps_k, k_min). eps_* are the drawn system noises (rad, Nm/rad).
    """
    alpha = gamma / (1 + beta * k_prev)
    theta_eq = theta_eq_prev + alpha * (theta - theta_eq_prev) + eps_theta
    return max(k_prev + eps_k, k_min), theta_eq


@njit(inline="always", cache=True, error_model="numpy")
def log_likelihood(k_eq, theta_eq, theta, tau, inv_two_sigma2):
    """log L = -(K (theta_eq - theta) - tau)^2 / (2 sigma^2); inv_two_sigma2 = 1 / (2 sigma^2) in 1/Nm^2."""
    r = ep_torque(k_eq, theta_eq, theta) - tau
    return -r * r * inv_two_sigma2


def reconstruct_torque(k_eq, theta_eq, theta) -> np.ndarray:
    """tau = K_eq (theta_eq - theta), Nm; inputs Nm/rad, rad, rad broadcast together (e.g. (T, D) or (E, T, D))."""
    return np.asarray(k_eq, dtype=float) * (np.asarray(theta_eq, dtype=float) - np.asarray(theta, dtype=float))


def nrmse(tau_rec, tau_meas, axis=-2, normalise: str = "range") -> float:
    """Normalised RMSE of a reconstructed torque against the measured one, averaged over joints.

    Per joint (every index not on `axis`), RMSE over `axis` (time; default -2 for (T, D) or (E, T, D) arrays, each
    episode a joint-series of its own) divided by the measured torque's range (max - min) over `axis`
    (normalise="range", the project's convention) or its std (normalise="std"); then the mean over joints.
    A joint whose measured torque is constant gives inf.
    """
    rec, meas = np.asarray(tau_rec, dtype=float), np.asarray(tau_meas, dtype=float)
    if rec.shape != meas.shape:
        raise ValueError(f"tau_rec shape {rec.shape} != tau_meas shape {meas.shape}")
    rmse = np.sqrt(np.mean((rec - meas) ** 2, axis=axis))
    if normalise == "range":
        scale = np.ptp(meas, axis=axis)
    elif normalise == "std":
        scale = np.std(meas, axis=axis)
    else:
        raise ValueError(f"normalise must be 'range' or 'std', got {normalise!r}")
    with np.errstate(divide="ignore"):
        return float(np.mean(rmse / scale))
