"""Scoring EP estimates against a known operator's truth: a per-joint table and a plot of K_eq, θ_eq vs the truth.

All arrays are (E, T, D): estimates k_eq (Nm/rad), theta_eq (rad); truth k_true, theta_eq_true; the measured leader
theta (rad) and tau (Nm); `mask` (E, T) selects the samples scored (e.g. the wiping phase, or after a settling time).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lerobot_impclone.constants import CONTROL_DT, JOINTS
from lerobot_impclone.ep import nrmse, reconstruct_torque


def recovery_table(k_eq, theta_eq, k_true, theta_eq_true, theta, tau, mask) -> tuple[list[str], dict]:
    """Per joint: median relative K error, θ_eq RMSE (rad) and torque-reconstruction NRMSE over the masked samples."""
    rows = []
    for d in range(k_eq.shape[-1]):
        k, kt = k_eq[..., d][mask], k_true[..., d][mask]
        th, tht = theta_eq[..., d][mask], theta_eq_true[..., d][mask]
        tau_rec = reconstruct_torque(k, th, theta[..., d][mask])
        rows.append((np.median(np.abs(k - kt) / kt), np.sqrt(np.mean((th - tht) ** 2)),
                     nrmse(tau_rec[:, None], tau[..., d][mask][:, None])))
    rows = np.array(rows)
    lines = [f"{'joint':8s} {'K rel. err (median)':>20s} {'θ_eq RMSE [rad]':>16s} {'τ NRMSE':>8s}"]
    lines += [f"{j:8s} {r[0]:20.3f} {r[1]:16.4f} {r[2]:8.4f}" for j, r in zip(JOINTS, rows)]
    summary = {"k_rel_err": float(np.median(rows[:, 0])), "theta_eq_rmse": float(np.mean(rows[:, 1])),
               "nrmse": float(np.mean(rows[:, 2]))}
    lines.append(f"{'all':8s} {summary['k_rel_err']:20.3f} {summary['theta_eq_rmse']:16.4f} {summary['nrmse']:8.4f}")
    return lines, summary


def plot_recovery(k_eq, theta_eq, k_true, theta_eq_true, theta, path: Path, episode: int = 0, title: str = "") -> None:
    """K_eq (log scale) and θ_eq of one episode beside the truth and the measured θ, one row per joint (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(k_eq.shape[1]) * CONTROL_DT
    fig, axes = plt.subplots(len(JOINTS), 2, figsize=(11, 2.0 * len(JOINTS)), sharex=True)
    for d, j in enumerate(JOINTS):
        ax_k, ax_th = axes[d]
        ax_k.plot(t, k_true[episode, :, d], "k", lw=1.5, label="operator K (truth)")
        ax_k.plot(t, k_eq[episode, :, d], "C1", lw=1, label="PF estimate K_eq")
        ax_k.set_yscale("log")
        ax_k.set_ylabel(f"{j} K [Nm/rad]")
        ax_th.plot(t, theta_eq_true[episode, :, d], "k", lw=1.5, label="θ_eq truth")
        ax_th.plot(t, theta_eq[episode, :, d], "C1", lw=1, label="θ_eq estimate")
        ax_th.plot(t, theta[episode, :, d], "C0", lw=0.6, alpha=0.7, label="θ measured")
        ax_th.set_ylabel(f"{j} θ [rad]")
    axes[0, 0].legend(loc="upper right", fontsize=7)
    axes[0, 1].legend(loc="upper right", fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title or f"EP estimate vs the operator's truth (episode {episode})")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
