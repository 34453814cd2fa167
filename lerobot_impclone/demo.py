"""`impclone-demo`: the end-to-end pipeline on small default settings.

Default (`--source sim`): wiping demonstrations on the simulated CRANE-X7 bilateral pair -> LeRobot dataset -> EP
dataset (particle filter) -> EP vs trajectory Motion Copy replays at board offsets -6, 0, +6 cm
(`lerobot_impclone.pipeline`). `--source synthetic`: synthetic demonstrations of independent joints driven by a known
EP operator -> LeRobot dataset -> EP dataset. Both score the estimate against the operator's truth and save plots.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lerobot_impclone.constants import ACTION, JOINTS
from lerobot_impclone.ep import PFConfig
from lerobot_impclone.ep.synthetic import SyntheticEpisodes, make_synthetic_episodes
from lerobot_impclone.recovery import plot_recovery, recovery_table


def synthetic_demos(n_episodes: int = 2, n_steps: int = 2000, seed: int = 0) -> tuple[list[dict], SyntheticEpisodes]:
    """Synthetic demonstrations as `record_demo`-style episode dicts (8 DOF, 500 Hz), and their ground truth.

    The follower is an ideally transparent copy of the leader: same θ, ω, and τ̂_f = −τ̂_l (DESIGN.md sign
    convention), with no contact force.
    """
    syn = make_synthetic_episodes(n_episodes=n_episodes, n_steps=n_steps, n_dof=len(JOINTS), seed=seed)
    episodes = [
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
        for e in range(n_episodes)
    ]
    return episodes, syn


def run_synthetic(out: Path, n_episodes: int, n_steps: int, n_particles: int, seed: int) -> dict:
    """Synthetic demos -> LeRobot dataset -> EP dataset; prints the recovery table, writes a PNG, returns the summary."""
    from lerobot_impclone.datasets.annotate import annotate_dataset
    from lerobot_impclone.datasets.columns import episode_arrays
    from lerobot_impclone.datasets.demos import write_demo_dataset

    episodes, syn = synthetic_demos(n_episodes, n_steps, seed)
    src_root, dst_root = out / "synthetic_demos", out / "synthetic_demos_ep"
    write_demo_dataset(episodes, "local/synthetic_demos", src_root, task="synthetic EP operator", overwrite=True)
    ep_ds = annotate_dataset(
        "local/synthetic_demos", "local/synthetic_demos_ep", src_root=src_root, dst_root=dst_root,
        config=PFConfig(n_particles=n_particles), seed=seed, overwrite=True,
    )
    action = np.stack(episode_arrays(ep_ds, ACTION))
    n = len(JOINTS)
    theta_eq, k_eq = action[..., :n], action[..., n:]
    mask = np.zeros(syn.theta.shape[:2], dtype=bool)
    mask[:, n_steps // 2 :] = True  # score the second half: the filter starts from a broad prior
    lines, summary = recovery_table(k_eq, theta_eq, syn.k_true, syn.theta_eq_true, syn.theta, syn.tau, mask)
    print(f"EP dataset: {ep_ds.root} ({ep_ds.meta.total_episodes} episodes, {ep_ds.meta.total_frames} frames)")
    print("Recovery against the synthetic operator's truth (second half of each episode):")
    print("\n".join(lines))
    png = out / "synthetic_ep_recovery.png"
    plot_recovery(k_eq, theta_eq, syn.k_true, syn.theta_eq_true, syn.theta, png,
                  title="EP estimate vs the synthetic operator's truth (episode 0)")
    print(f"plot: {png}")
    return summary


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="impclone-demo", description=__doc__.split("\n\n")[0])
    p.add_argument("--source", choices=("sim", "synthetic"), default="sim")
    p.add_argument("--out", type=Path, default=Path("outputs/demo"))
    p.add_argument("--episodes", type=int, default=2, help="demonstrations to record")
    p.add_argument("--duration", type=float, default=15.0, help="sim: seconds per demonstration (the paper's ~15 s)")
    p.add_argument("--steps", type=int, default=2500, help="synthetic: frames per episode (500 Hz)")
    p.add_argument("--offsets", type=float, nargs="+", default=[-0.06, 0.0, 0.06], help="sim: board offsets, m")
    p.add_argument("--space", choices=("joint", "task"), default="joint",
                   help="sim: joint-space EP (the default) or the Cartesian variant")
    p.add_argument("--particles", type=int, default=PFConfig().n_particles)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.source == "synthetic":
        run_synthetic(args.out, args.episodes, args.steps, args.particles, args.seed)
    else:
        from lerobot_impclone.pipeline import run_sim_pipeline

        run_sim_pipeline(args.out, n_demos=args.episodes, offsets=tuple(args.offsets), n_particles=args.particles,
                         seed=args.seed, duration=args.duration, space=args.space)
    return 0


if __name__ == "__main__":
    sys.exit(main())
