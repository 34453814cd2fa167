"""`impclone-demo`: the end-to-end pipeline on small default settings.

Synthetic bilateral demonstrations from a known EP operator are written as a LeRobot dataset, annotated with the
particle filter, and the recovered K_eq and θ_eq are scored against the truth (printed table + PNG).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lerobot_impclone.constants import JOINTS
from lerobot_impclone.ep import PFConfig, nrmse, reconstruct_torque
from lerobot_impclone.ep.synthetic import SyntheticEpisodes, make_synthetic_episodes


def synthetic_demos(n_episodes: int = 2, n_steps: int = 2000, seed: int = 0) -> tuple[list[dict], SyntheticEpisodes]:
    """Synthetic demonstrations as `record_demo`-style episode dicts (8 DOF, 500 Hz), and their ground truth.

    The follower is an ideally transparent copy of the leader: same θ, ω, and τ̂_f = −τ̂_l (DESIGN.md sign
    convention), with no contact force.
    """
    syn = make_synthetic_episodes(n_episodes=n_episodes, n_steps=n_steps, n_dof=len(JOINTS), seed=seed)
    episodes = []
    for e in range(n_episodes):
        episodes.append(
            {
                "leader_theta": syn.theta[e],
                "leader_omega": syn.omega[e],
                "leader_tau": syn.tau[e],
                "follower_theta": syn.theta[e],
                "follower_omega": syn.omega[e],
                "follower_tau": -syn.tau[e],
                "truth_k": syn.k_true[e],
                "truth_theta_eq": syn.theta_eq_true[e],
                "contact_force": np.zeros(n_steps),
                "phase": np.zeros(n_steps, dtype=np.int64),
            }
        )
    return episodes, syn


def _recovery_table(k_eq, theta_eq, syn: SyntheticEpisodes) -> tuple[list[str], dict]:
    """Per-joint median relative K error, θ_eq RMSE (rad) and torque NRMSE over all episodes (second half of each)."""
    half = syn.theta.shape[1] // 2
    k_err = np.median(np.abs(k_eq[:, half:] - syn.k_true[:, half:]) / syn.k_true[:, half:], axis=(0, 1))
    th_err = np.sqrt(np.mean((theta_eq[:, half:] - syn.theta_eq_true[:, half:]) ** 2, axis=(0, 1)))
    tau_rec = reconstruct_torque(k_eq, theta_eq, syn.theta)
    per_joint_nrmse = np.array([nrmse(tau_rec[..., d : d + 1], syn.tau[..., d : d + 1]) for d in range(len(JOINTS))])
    lines = [f"{'joint':8s} {'K rel. err (median)':>20s} {'θ_eq RMSE [rad]':>16s} {'τ NRMSE':>8s}"]
    for d, j in enumerate(JOINTS):
        lines.append(f"{j:8s} {k_err[d]:20.3f} {th_err[d]:16.4f} {per_joint_nrmse[d]:8.4f}")
    summary = {"k_rel_err": float(np.median(k_err)), "theta_eq_rmse": float(np.mean(th_err)),
               "nrmse": float(np.mean(per_joint_nrmse))}
    lines.append(f"{'mean':8s} {summary['k_rel_err']:20.3f} {summary['theta_eq_rmse']:16.4f} {summary['nrmse']:8.4f}")
    return lines, summary


def _plot(k_eq, theta_eq, syn: SyntheticEpisodes, path: Path, episode: int = 0) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(syn.theta.shape[1]) * syn.dt
    fig, axes = plt.subplots(len(JOINTS), 2, figsize=(11, 2.0 * len(JOINTS)), sharex=True)
    for d, j in enumerate(JOINTS):
        ax_k, ax_th = axes[d]
        ax_k.plot(t, syn.k_true[episode, :, d], "k", lw=1.5, label="truth")
        ax_k.plot(t, k_eq[episode, :, d], "C1", lw=1, label="PF estimate")
        ax_k.set_yscale("log")
        ax_k.set_ylabel(f"{j} K [Nm/rad]")
        ax_th.plot(t, syn.theta_eq_true[episode, :, d], "k", lw=1.5, label="θ_eq truth")
        ax_th.plot(t, theta_eq[episode, :, d], "C1", lw=1, label="θ_eq estimate")
        ax_th.plot(t, syn.theta[episode, :, d], "C0", lw=0.6, alpha=0.6, label="θ measured")
        ax_th.set_ylabel(f"{j} θ [rad]")
    axes[0, 0].legend(loc="upper right", fontsize=7)
    axes[0, 1].legend(loc="upper right", fontsize=7)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 1].set_xlabel("time [s]")
    fig.suptitle(f"EP estimate vs the synthetic operator's truth (episode {episode})")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def run_synthetic(out: Path, n_episodes: int, n_steps: int, n_particles: int, seed: int) -> dict:
    """Synthetic demos -> LeRobot dataset -> EP dataset; returns the recovery summary and writes a PNG."""
    from lerobot_impclone.constants import ACTION
    from lerobot_impclone.datasets.annotate import annotate_dataset
    from lerobot_impclone.datasets.demos import write_demo_dataset

    episodes, syn = synthetic_demos(n_episodes, n_steps, seed)
    src_root, dst_root = out / "synthetic_demos", out / "synthetic_demos_ep"
    write_demo_dataset(episodes, "local/synthetic_demos", src_root, task="synthetic EP operator", overwrite=True)
    ep_ds = annotate_dataset(
        "local/synthetic_demos", "local/synthetic_demos_ep", src_root=src_root, dst_root=dst_root,
        config=PFConfig(n_particles=n_particles), seed=seed, overwrite=True,
    )
    action = np.stack(ep_ds.hf_dataset.with_format("numpy")[ACTION]).reshape(n_episodes, n_steps, -1)
    n = len(JOINTS)
    theta_eq, k_eq = action[..., :n], action[..., n:]
    lines, summary = _recovery_table(k_eq, theta_eq, syn)
    print(f"EP dataset: {ep_ds.root} ({ep_ds.meta.total_episodes} episodes, {ep_ds.meta.total_frames} frames)")
    print("\n".join(lines))
    png = out / "synthetic_ep_recovery.png"
    _plot(k_eq, theta_eq, syn, png)
    print(f"plot: {png}")
    return summary


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="impclone-demo", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("outputs/demo"))
    p.add_argument("--episodes", type=int, default=2)
    p.add_argument("--steps", type=int, default=2500, help="frames per episode (500 Hz)")
    p.add_argument("--particles", type=int, default=PFConfig().n_particles)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    run_synthetic(args.out, args.episodes, args.steps, args.particles, args.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
