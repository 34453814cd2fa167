"""The batched EP particle filter: one independent filter per (episode, DOF), all advanced by one numba kernel.

Algorithm per filter (bootstrap SIR, log-weights): initialise N particles (K log-uniform, theta_eq around the first
theta); at each step t >= 1 propagate with `model.transition`, add `model.log_likelihood` to the log-weights; at
every `resample_interval`-th step truncate (per `PFConfig.truncation`) and resample (per `PFConfig.resampling`);
the estimate of every step is the weighted mean and std of the particles under that step's weights, and ESS =
1 / sum(w^2) of the same normalised weights.

Numerics (deviations from a float64 textbook filter): particle states are float32; log-weights instead of
products of likelihoods; weighted sums in float64. Random numbers: `rng` (counter-based, so the result is the
same for any thread count). Episode e of a call with `first_episode_index=i0` uses the streams of episode index
i0 + e, so `estimate_ep(batch, seed=s)[e]` equals `estimate_ep(batch[e], seed=s, first_episode_index=e)`.
"""

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from . import rng
from .config import PFConfig
from .model import log_likelihood, transition
from .resampling import SCHEME_CODES, resample
from .vmath import exp_inplace

_DROPPED = np.float32(-1e30)  # log-weight of a truncated particle (finite: the kernel is compiled with fastmath)
_TRUNCATION_CODES = {"likelihood": 0, "relative": 1, "ess": 2, "none": 3}


class EPInputError(ValueError):
    """Invalid input to estimate_ep; the message names the episode, frame and DOF at fault."""


@dataclass(frozen=True)
class EPEstimate:
    """Per-step estimates, each shaped like the input theta ((T, D), (E, T, D), or a list of (T_e, D)).

    k_eq: weighted-mean K_eq, Nm/rad. theta_eq: weighted-mean theta_eq, rad.
    k_std, theta_eq_std: weighted std of the particles, same units.
    ess: effective sample size 1 / sum(w^2) of the step's normalised weights (after truncation), in particles.
    """

    k_eq: np.ndarray | list
    theta_eq: np.ndarray | list
    k_std: np.ndarray | list
    theta_eq_std: np.ndarray | list
    ess: np.ndarray | list


@njit(cache=True, fastmath=True, error_model="numpy")
def _run_filter(theta, tau, out, start, d, keys, n, p, scheme, truncation):
    """Run one filter over theta, tau (T,) float32; write rows start..start+T of out[:, :, d] (5 outputs).

    p = (sigma_theta, sigma_k, 1 / (2 sigma^2), gamma, beta, k_min, log k_init_low, log k_init_high,
    theta_eq_init_std, log likelihood_threshold, likelihood_threshold, resample_interval).
    Each step is a few passes over the particle arrays, each of which LLVM vectorises.
    """
    f32 = np.float32
    sig_th, sig_k, inv2s2, gamma, beta, k_min = f32(p[0]), f32(p[1]), f32(p[2]), f32(p[3]), f32(p[4]), f32(p[5])
    log_thr, interval = f32(p[9]), int(p[11])
    key_init, key_prop, key_res = keys[0], keys[1], keys[2]
    state = np.zeros((8, n), np.float32)
    k, eq, logw, ll, w, z1, z2, scratch = state[0], state[1], state[2], state[3], state[4], state[5], state[6], state[7]
    scale_bits = np.empty(n, np.int32)
    ancestors = np.empty(n, np.int64)
    rng.fill_normals(key_init, 0, z1, z2, scratch)
    span = f32(p[7] - p[6])
    for i in range(n):
        k[i] = max(f32(p[6]) + span * rng.uniform_pair(key_init, n + i)[1], f32(-87.0))
        eq[i] = theta[0] + f32(p[8]) * z1[i]
    exp_inplace(k, scale_bits)
    for i in range(n):
        k[i] = max(k[i], k_min)
    for t in range(theta.size):
        th, tq = theta[t], tau[t]
        if t > 0:
            rng.fill_normals(key_prop, t * n, z1, z2, scratch)
            for i in range(n):
                k[i], eq[i] = transition(k[i], eq[i], th, sig_k * z2[i], sig_th * z1[i], gamma, beta, k_min)
        for i in range(n):
            ll[i] = log_likelihood(k[i], eq[i], th, tq, inv2s2)
            logw[i] += ll[i]
        resample_now = (t + 1) % interval == 0
        if resample_now and truncation <= 1:
            best = ll.max()
            cut = log_thr + (best if truncation == 1 else f32(0.0))
            if best >= cut:
                for i in range(n):
                    logw[i] = logw[i] if ll[i] >= cut else _DROPPED
        top = logw.max()
        for i in range(n):
            w[i] = logw[i] - top
        exp_inplace(w, scale_bits)
        s = s_ww = s_k = s_kk = s_e = s_ee = 0.0
        for i in range(n):
            wi, ki, ei = np.float64(w[i]), np.float64(k[i]), np.float64(eq[i])
            s += wi
            s_ww += wi * wi
            s_k += wi * ki
            s_kk += wi * ki * ki
            s_e += wi * ei
            s_ee += wi * ei * ei
        mean_k, mean_e = s_k / s, s_e / s
        row = start + t
        out[0, row, d] = mean_k
        out[1, row, d] = mean_e
        out[2, row, d] = np.sqrt(max(s_kk / s - mean_k * mean_k, 0.0))
        out[3, row, d] = np.sqrt(max(s_ee / s - mean_e * mean_e, 0.0))
        ess = s * s / s_ww
        out[4, row, d] = ess
        if resample_now and (truncation != 2 or ess < p[10] * n):
            resample(w.astype(np.float64) / s, scheme, key_res, t * (n + 1), ancestors)  # <= n + 1 draws
            k[:] = k[ancestors]
            eq[:] = eq[ancestors]
            logw[:] = 0.0


@njit(parallel=True, cache=True, error_model="numpy")
def _pf_kernel(theta, tau, starts, lengths, keys, n, p, scheme, truncation, out):
    """All filters: theta, tau (sum T_e, D) float32 with episode e at rows starts[e]:starts[e]+lengths[e]."""
    n_dof = theta.shape[1]
    for f in prange(starts.size * n_dof):
        e, d = f // n_dof, f % n_dof
        s, m = starts[e], lengths[e]
        th = np.ascontiguousarray(theta[s : s + m, d])
        tq = np.ascontiguousarray(tau[s : s + m, d])
        _run_filter(th, tq, out, s, d, keys[e, d], n, p, scheme, truncation)


def _as_episodes(theta, tau) -> tuple[list[np.ndarray], list[np.ndarray], str]:
    """Validate and split the input into per-episode (T_e, D) float arrays; also return the input kind."""
    if isinstance(theta, (list, tuple)) != isinstance(tau, (list, tuple)):
        raise EPInputError("theta and tau must both be lists of episodes or both be arrays")
    if isinstance(theta, (list, tuple)):
        if len(theta) != len(tau):
            raise EPInputError(f"theta has {len(theta)} episodes but tau has {len(tau)}")
        if len(theta) == 0:
            raise EPInputError("no episodes given")
        kind, th_list, tq_list = "list", [np.asarray(x, float) for x in theta], [np.asarray(x, float) for x in tau]
        for e, (a, b) in enumerate(zip(th_list, tq_list)):
            if a.ndim != 2:
                raise EPInputError(f"episode {e}: theta must be (T, D), got ndim={a.ndim} shape {a.shape}")
    else:
        th, tq = np.asarray(theta, float), np.asarray(tau, float)
        if th.ndim not in (2, 3):
            raise EPInputError(f"theta must be (T, D) or (E, T, D), got ndim={th.ndim} shape {th.shape}")
        kind = "single" if th.ndim == 2 else "batch"
        th_list, tq_list = (list(th), list(tq)) if th.ndim == 3 and tq.ndim == 3 else ([th], [tq])
        if tq.shape != th.shape:
            raise EPInputError(f"theta shape {th.shape} != tau shape {tq.shape}")
    n_dof = th_list[0].shape[1]
    for e, (a, b) in enumerate(zip(th_list, tq_list)):
        if b.shape != a.shape:
            raise EPInputError(f"episode {e}: theta shape {a.shape} != tau shape {b.shape}")
        if a.shape[1] != n_dof:
            raise EPInputError(f"episode {e}: {a.shape[1]} DOFs, episode 0 has {n_dof}")
        for name, x in (("theta", a), ("tau", b)):
            bad = np.argwhere(~np.isfinite(x))
            if bad.size:
                frame, dof = bad[0]
                raise EPInputError(f"episode {e}: {name} is not finite at frame {frame}, DOF {dof} ({x[frame, dof]})")
    return th_list, tq_list, kind


def estimate_ep(theta, tau, config: PFConfig = PFConfig(), seed: int = 0, first_episode_index: int = 0) -> EPEstimate:
    """Estimate K_eq (Nm/rad) and theta_eq (rad) per step and DOF from leader angle theta (rad) and torque tau (Nm).

    theta, tau: (T, D), (E, T, D), or lists of (T_e, D) episodes (lengths may differ); the result has the same
    layout. seed: non-negative int. first_episode_index: index of the first episode for the random streams (see
    module docstring); episode e draws from streams keyed by (seed, first_episode_index + e, DOF).
    Raises EPInputError naming the episode/frame/DOF for non-finite values, bad shapes or an episode shorter
    than config.resample_interval.
    """
    th_list, tq_list, kind = _as_episodes(theta, tau)
    for e, a in enumerate(th_list):
        if a.shape[0] < config.resample_interval:
            raise EPInputError(
                f"episode {e}: {a.shape[0]} frames, shorter than resample_interval={config.resample_interval}"
            )
    if seed < 0 or first_episode_index < 0:
        raise EPInputError(f"seed ({seed}) and first_episode_index ({first_episode_index}) must be >= 0")
    lengths = np.array([a.shape[0] for a in th_list], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    n_dof = th_list[0].shape[1]
    keys = np.array(
        [
            [[rng.stream_key(seed, first_episode_index + e, d, s) for s in (rng.INIT, rng.PROPAGATE, rng.RESAMPLE)]
             for d in range(n_dof)]
            for e in range(len(th_list))
        ],
        dtype=np.uint64,
    ).reshape(len(th_list), n_dof, 3)
    c = config
    params = np.array(
        [c.sigma_theta, c.sigma_k, 1 / (2 * c.sigma**2), c.gamma, c.beta, c.k_min, np.log(c.k_init_low),
         np.log(c.k_init_high), c.theta_eq_init_std, np.log(c.likelihood_threshold), c.likelihood_threshold,
         c.resample_interval],
        dtype=np.float64,
    )
    out = np.empty((5, int(lengths.sum()), n_dof))
    _pf_kernel(
        np.concatenate(th_list).astype(np.float32), np.concatenate(tq_list).astype(np.float32), starts, lengths,
        keys, c.n_particles, params, SCHEME_CODES[c.resampling], _TRUNCATION_CODES[c.truncation], out,
    )
    parts = [np.split(o, starts[1:]) for o in out]
    if kind == "list":
        return EPEstimate(*parts)
    if kind == "single":
        return EPEstimate(*(q[0] for q in parts))
    return EPEstimate(*(np.stack(q) for q in parts))
