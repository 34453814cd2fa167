"""Benchmark `estimate_ep` against a straightforward NumPy particle filter on synthetic EP data.

The reference is the paper's filter written the obvious way: a Python loop over steps, one joint (and episode)
at a time, NumPy over the particles, `numpy.random.default_rng` float64 normals, log-weights, the same
default truncation ("likelihood") and systematic resampling. Both are scored against the synthetic truth.

    .venv/bin/python scripts/bench_pf.py            # paper scale: 10 episodes x 7500 steps x 8 DOF x 1000 particles
    .venv/bin/python scripts/bench_pf.py --small    # 2 x 1500 x 4 x 200, a quick check

One-time numba compilation is excluded: `estimate_ep` is called once on a tiny input first (and the kernel is
cached on disk). Runs of the two alternate (reference, fast, reference, fast, ...) so that load from other
processes hits both alike; wall-clock and process CPU time (all threads) are reported, best and median of each.
"""

import argparse
import statistics
import time

import numpy as np

from lerobot_impclone.ep import PFConfig, estimate_ep, nrmse, reconstruct_torque
from lerobot_impclone.ep.synthetic import make_synthetic_episodes


def reference_filter(theta: np.ndarray, tau: np.ndarray, cfg: PFConfig, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """One filter over theta, tau (T,): returns weighted-mean K_eq, theta_eq (T,)."""
    gen = np.random.default_rng(seed)
    n = cfg.n_particles
    k = np.maximum(np.exp(gen.uniform(np.log(cfg.k_init_low), np.log(cfg.k_init_high), n)), cfg.k_min)
    eq = theta[0] + cfg.theta_eq_init_std * gen.standard_normal(n)
    logw = np.zeros(n)
    k_est, eq_est = np.empty(theta.size), np.empty(theta.size)
    for t in range(theta.size):
        if t > 0:
            alpha = cfg.gamma / (1 + cfg.beta * k)
            eq = eq + alpha * (theta[t] - eq) + cfg.sigma_theta * gen.standard_normal(n)
            k = np.maximum(k + cfg.sigma_k * gen.standard_normal(n), cfg.k_min)
        ll = -((k * (eq - theta[t]) - tau[t]) ** 2) / (2 * cfg.sigma**2)
        logw += ll
        resample_now = (t + 1) % cfg.resample_interval == 0
        if resample_now and ll.max() >= np.log(cfg.likelihood_threshold):
            logw[ll < np.log(cfg.likelihood_threshold)] = -np.inf
        w = np.exp(logw - logw.max())
        w /= w.sum()
        k_est[t], eq_est[t] = w @ k, w @ eq
        if resample_now:
            idx = np.minimum(np.searchsorted(np.cumsum(w), (gen.uniform() + np.arange(n)) / n), n - 1)
            k, eq, logw = k[idx], eq[idx], np.zeros(n)
    return k_est, eq_est


def reference_estimate(theta: np.ndarray, tau: np.ndarray, cfg: PFConfig, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(E, T, D) in -> K_eq, theta_eq (E, T, D), one reference filter per (episode, DOF)."""
    k, eq = np.empty_like(theta), np.empty_like(theta)
    for e in range(theta.shape[0]):
        for d in range(theta.shape[2]):
            k[e, :, d], eq[e, :, d] = reference_filter(theta[e, :, d], tau[e, :, d], cfg, seed + 1000 * e + d)
    return k, eq


def accuracy(k, eq, data, warmup: int) -> dict:
    """Median |K error| / K_true, median |theta_eq error| (rad) after `warmup` steps, and torque NRMSE."""
    sl = slice(warmup, None)
    return {
        "k_rel_err": float(np.median(np.abs(k[:, sl] - data.k_true[:, sl]) / data.k_true[:, sl])),
        "theta_eq_err_rad": float(np.median(np.abs(eq[:, sl] - data.theta_eq_true[:, sl]))),
        "nrmse": nrmse(reconstruct_torque(k, eq, data.theta), data.tau),
    }


def timed(fn) -> tuple[object, float, float]:
    """(result, wall s, process CPU s) of one call."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def summary(name: str, walls: list[float], cpus: list[float]) -> str:
    return (f"{name}: wall best {min(walls):7.2f} s, median {statistics.median(walls):7.2f} s; "
            f"CPU best {min(cpus):7.2f} s over {len(walls)} runs")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="2 episodes x 1500 steps x 4 DOF x 200 particles")
    parser.add_argument("--runs", type=int, default=3, help="timed runs of each implementation, alternating")
    args = parser.parse_args()
    e, t, d, n = (2, 1500, 4, 200) if args.small else (10, 7500, 8, 1000)
    cfg = PFConfig(n_particles=n)
    data = make_synthetic_episodes(n_episodes=e, n_steps=t, n_dof=d, seed=0)
    estimate_ep(data.theta[:1, :20], data.tau[:1, :20], cfg)  # compile (or load the cache) outside the timing

    times = {"fast": ([], []), "reference": ([], [])}
    for _ in range(args.runs):
        (ref_k, ref_eq), wall, cpu = timed(lambda: reference_estimate(data.theta, data.tau, cfg, seed=0))
        times["reference"][0].append(wall), times["reference"][1].append(cpu)
        fast, wall, cpu = timed(lambda: estimate_ep(data.theta, data.tau, cfg, seed=0))
        times["fast"][0].append(wall), times["fast"][1].append(cpu)
    warmup = t // 5
    print(f"scale: {e} episodes x {t} steps x {d} DOF x {n} particles ({2 * e * t * d * n:.2e} normal draws)")
    (fast_wall, fast_cpu), (ref_wall, ref_cpu) = times["fast"], times["reference"]
    print(summary("fast estimate_ep", fast_wall, fast_cpu))
    print(summary("NumPy reference ", ref_wall, ref_cpu))
    print(f"wall speed-up: best/best {min(ref_wall) / min(fast_wall):.1f}x, median/median "
          f"{statistics.median(ref_wall) / statistics.median(fast_wall):.1f}x, worst pair "
          f"{min(r / f for r, f in zip(ref_wall, fast_wall)):.1f}x; CPU-time ratio {min(ref_cpu) / min(fast_cpu):.1f}x")
    print(f"mean ESS (fast): {fast.ess.mean():.0f} of {n}")
    for name, (k, eq) in (("fast", (fast.k_eq, fast.theta_eq)), ("reference", (ref_k, ref_eq))):
        acc = accuracy(k, eq, data, warmup)
        print(f"{name:9s}: median |dK|/K {acc['k_rel_err']:.3f}, median |d theta_eq| {acc['theta_eq_err_rad']:.4f} rad,"
              f" torque NRMSE {acc['nrmse']:.4f}   (after the first {warmup} steps)")


if __name__ == "__main__":
    main()
