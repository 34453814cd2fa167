"""Synthetic bilateral demonstrations from a known equilibrium-point (EP) operator.

Each DOF of the leader is a mass with viscous joint friction, pushed by a virtual operator that obeys the EP
hypothesis, ``tau_h = K(t) (theta_eq(t) - theta) - D omega``, and (on the "wall" DOFs) by a stiff one-sided
spring standing in for a contact the follower feels through the force channel:

    J theta'' = tau_h - b omega + tau_env,
    tau_env = -K_wall (theta - theta_wall) [when theta > theta_wall] + d(t).

tau_env is the follower's environment reflected to the leader by the force channel: the wall, plus a smooth
disturbance d(t) (surface friction, bumps). It moves theta relative to theta_eq, which is what makes
(K, theta_eq) identifiable; without it a slowly moving operator keeps theta ~ theta_eq and tau ~ 0.

The recorded torque is what an RFOB on the leader reports for the operator: ``tau_h`` plus white noise (the
joint friction ``b omega`` is part of the RFOB's model, so it is not in the external torque). The operator's
damping ``D omega`` is in it, as it is on hardware, so the EP model is slightly misspecified by ``D omega``;
set ``operator_damping=0`` for an exactly EP-generated torque.

Plans (per episode and DOF, from one seeded generator): ``K(t)`` log-smooth around a log-uniform level, clipped to
[0.1, 10] Nm/rad; ``theta_eq(t)`` a sum of three sinusoids (0.05-0.5 Hz) around a random offset; d(t) a sum
of three sinusoids (0.5-3 Hz). On wall DOFs the
wall sits inside the ``theta_eq`` swing, so the operator presses past it for part of every cycle.

NumPy only (no torch, LeRobot or numba), so demos and tests can use it alone.
"""

from dataclasses import dataclass

import numpy as np

K_RANGE = (0.1, 10.0)  # Nm/rad: the operator stiffness range the estimator's Table-pf settings point to


@dataclass(frozen=True)
class SyntheticEpisodes:
    """Demonstrations and their ground truth, all arrays (E, T, D).

    theta: measured leader angle, rad (truth + encoder noise).
    tau: measured operator torque (RFOB-like), Nm (truth + noise).
    k_true: operator stiffness K(t), Nm/rad.
    theta_eq_true: operator equilibrium point theta_eq(t), rad.
    omega: measured leader velocity, rad/s (truth + noise).
    in_contact: True where a wall DOF touches its wall.
    wall_dofs: indices of the DOFs with a wall.
    dt: sample period, s.
    """

    theta: np.ndarray
    tau: np.ndarray
    k_true: np.ndarray
    theta_eq_true: np.ndarray
    omega: np.ndarray
    in_contact: np.ndarray
    wall_dofs: tuple[int, ...]
    dt: float


def _stiffness_plan(rng: np.random.Generator, t: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """K(t), (E, T, D) Nm/rad: log-uniform level in [0.3, 3] times a slow (0.05-0.3 Hz) log-sinusoid, clipped."""
    level = np.exp(rng.uniform(np.log(0.3), np.log(3.0), shape))
    freq = rng.uniform(0.05, 0.3, shape)
    phase = rng.uniform(0.0, 2 * np.pi, shape)
    log_mod = 0.7 * np.sin(2 * np.pi * freq[:, None, :] * t[None, :, None] + phase[:, None, :])
    return np.clip(level[:, None, :] * np.exp(log_mod), *K_RANGE)


def _sinusoids(rng: np.random.Generator, t: np.ndarray, shape: tuple[int, int], amp_max: float, f_lo: float,
               f_hi: float) -> np.ndarray:
    """(E, T, D): per (episode, DOF) a sum of three sinusoids, amplitudes U(amp_max/6, amp_max), freqs U(f_lo, f_hi) Hz."""
    amp = rng.uniform(amp_max / 6, amp_max, shape + (3,))
    freq = rng.uniform(f_lo, f_hi, shape + (3,))
    phase = rng.uniform(0.0, 2 * np.pi, shape + (3,))
    arg = 2 * np.pi * freq[:, None] * t[None, :, None, None] + phase[:, None]
    return np.sum(amp[:, None] * np.sin(arg), axis=-1)


def make_synthetic_episodes(
    n_episodes: int = 2,
    n_steps: int = 2000,
    n_dof: int = 8,
    dt: float = 0.002,
    seed: int = 0,
    wall_dofs: tuple[int, ...] | None = None,
    inertia: float = 0.02,
    joint_friction: float = 0.3,
    operator_damping: float = 0.02,
    wall_stiffness: float = 200.0,
    disturbance: float = 0.3,
    theta_noise: float = 1e-4,
    tau_noise: float = 0.02,
    omega_noise: float = 1e-3,
    substeps: int = 4,
) -> SyntheticEpisodes:
    """Simulate ``n_episodes`` demonstrations of ``n_steps`` samples at period ``dt`` (s) on ``n_dof`` joints.

    wall_dofs: DOFs pressing a wall; default every third DOF starting at 1 (J2, J5, J8 for 8 DOF). Pass () for none.
    inertia: leader inertia J, kg m^2. joint_friction: leader viscous friction b, Nm s/rad (RFOB-compensated).
    operator_damping: D, Nm s/rad. wall_stiffness: Nm/rad. disturbance: largest amplitude of each of d(t)'s three
    sinusoids, Nm (0 for none). Noise stds: theta rad, tau Nm, omega rad/s.
    substeps: semi-implicit Euler substeps per sample (the plans are held within a sample).
    """
    if wall_dofs is None:
        wall_dofs = tuple(range(1, n_dof, 3))
    wall_dofs = tuple(int(d) for d in wall_dofs)
    if any(not 0 <= d < n_dof for d in wall_dofs):
        raise ValueError(f"wall_dofs {wall_dofs} out of range for n_dof={n_dof}")
    rng = np.random.default_rng(seed)
    shape = (n_episodes, n_dof)
    t = np.arange(n_steps) * dt
    k_true = _stiffness_plan(rng, t, shape)
    theta_eq = rng.uniform(-0.5, 0.5, shape)[:, None, :] + _sinusoids(rng, t, shape, 0.3, 0.05, 0.5)
    tau_dist = _sinusoids(rng, t, shape, disturbance, 0.5, 3.0)

    has_wall = np.zeros(n_dof, dtype=bool)
    has_wall[list(wall_dofs)] = True
    # The wall sits 30-70 % of the way up the theta_eq swing, so contact covers part of every cycle.
    lo, hi = theta_eq.min(axis=1), theta_eq.max(axis=1)
    theta_wall = np.where(has_wall, lo + rng.uniform(0.3, 0.7, shape) * (hi - lo), np.inf)

    h = dt / substeps
    theta = theta_eq[:, 0, :].copy()
    omega = np.zeros(shape)
    out_theta, out_omega, out_tau = (np.empty((n_episodes, n_steps, n_dof)) for _ in range(3))
    for step in range(n_steps):
        k, eq = k_true[:, step], theta_eq[:, step]
        out_theta[:, step], out_omega[:, step] = theta, omega
        out_tau[:, step] = k * (eq - theta) - operator_damping * omega
        for _ in range(substeps):
            tau_h = k * (eq - theta) - operator_damping * omega
            tau_env = tau_dist[:, step] - wall_stiffness * np.maximum(theta - theta_wall, 0.0)
            omega = omega + h * (tau_h - joint_friction * omega + tau_env) / inertia
            theta = theta + h * omega

    in_contact = out_theta > theta_wall[:, None, :]
    return SyntheticEpisodes(
        theta=out_theta + theta_noise * rng.standard_normal(out_theta.shape),
        tau=out_tau + tau_noise * rng.standard_normal(out_tau.shape),
        k_true=k_true,
        theta_eq_true=theta_eq,
        omega=out_omega + omega_noise * rng.standard_normal(out_omega.shape),
        in_contact=in_contact,
        wall_dofs=wall_dofs,
        dt=dt,
    )
