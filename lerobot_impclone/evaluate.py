"""`impclone-eval`: closed-loop evaluation of a trained policy on the registered `crane_x7` env, with the metrics
`lerobot-eval` cannot aggregate: F_avg over the contact window, success, and DTW-RMSE of the follower torque.

It drives the same objects as `lerobot-eval`: the env made from `CraneX7EnvConfig` (gymnasium id registered by the
plugin), the policy and its saved pre/post-processors loaded through LeRobot's factory, and LeRobot's
`preprocess_observation`.

DTW-RMSE follows the paper: the demonstrations' leader torques are resampled to N = 500 points and averaged into a
reference; the reference is sign-flipped (leader operator torque vs follower external torque, DESIGN.md), the
evaluated follower torque is resampled to N = 500 too, and the RMSE along the exact DTW path is reported per joint.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from lerobot_impclone.constants import ACTION, EP_SOURCE_ACTION, JOINTS, N_JOINTS


@dataclass(frozen=True)
class EpisodeMetrics:
    """One closed-loop episode at `board_offset` (m): F_avg (N) and success from the env's contact window,
    DTW-RMSE of the follower torque per joint (Nm, J1..gripper; empty without a reference)."""

    board_offset: float
    seed: int
    f_avg: float
    success: bool
    dtw_rmse: list[float]


def load_policy(path: str | Path, device: str = "cpu"):
    """A saved policy (e.g. `outputs/train/run/checkpoints/last/pretrained_model`) with its saved processors."""
    import lerobot_impclone.plugin  # noqa: F401  (registers our policy types before the config is parsed)
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies.factory import get_policy_class, make_pre_post_processors

    cfg = PreTrainedConfig.from_pretrained(path)
    cfg.device = device
    policy = get_policy_class(cfg.type).from_pretrained(path, config=cfg)
    policy.eval()
    overrides = {"device_processor": {"device": device}}
    pre, post = make_pre_post_processors(cfg, pretrained_path=str(path), preprocessor_overrides=overrides)
    return policy, pre, post


def torque_reference(repo_id: str, root: str | Path | None) -> np.ndarray:
    """Mean leader-torque trajectory of a demonstration (or EP) dataset, (500, 8) Nm."""
    from lerobot.datasets import LeRobotDataset

    from lerobot_impclone.datasets.columns import episode_arrays
    from lerobot_impclone.metrics import reference_trajectory

    ds = LeRobotDataset(repo_id, root=root)
    key = EP_SOURCE_ACTION if EP_SOURCE_ACTION in ds.meta.features else ACTION
    if ds.meta.features[key]["shape"] != (3 * N_JOINTS,):
        raise ValueError(f"'{key}' of {repo_id} is not a leader [θ, ω, τ] action; no torque reference in it")
    return reference_trajectory([a[:, 2 * N_JOINTS :] for a in episode_arrays(ds, key)])


def run_episode(env, policy, pre, post, seed: int) -> tuple[dict, np.ndarray]:
    """One closed-loop episode; returns the final info and the follower torque at each decision, (T, 8) Nm."""
    import torch
    from lerobot.envs.utils import preprocess_observation

    policy.reset()
    obs, info = env.reset(seed=seed)
    taus = []
    done = False
    while not done:
        taus.append(obs["agent_pos"][2 * N_JOINTS :].copy())
        batch = preprocess_observation({"agent_pos": obs["agent_pos"][None]})
        batch["task"] = [env.unwrapped.task_description]
        with torch.inference_mode():
            action = post(policy.select_action(pre(batch)))
        obs, _, terminated, truncated, info = env.step(action[0].cpu().numpy())
        done = terminated or truncated
    return info, np.asarray(taus)


def evaluate(
    policy_path: str | Path,
    board_offsets: list[float],
    episodes: int = 1,
    episode_length: int | None = None,
    seed: int = 0,
    reference: np.ndarray | None = None,
) -> list[EpisodeMetrics]:
    """Run `episodes` closed-loop episodes at each board offset (m); the action space follows the policy's output."""
    import gymnasium as gym

    from lerobot_impclone.envs import CraneX7EnvConfig
    from lerobot_impclone.metrics import dtw_rmse, resample_linear

    policy, pre, post = load_policy(policy_path)
    action_dim = policy.config.output_features[ACTION].shape[0]
    action_space = {2 * N_JOINTS: "ep", 3 * N_JOINTS: "trajectory"}[action_dim]
    ticks = getattr(policy.config, "frame_stride", 5)
    results = []
    for offset in board_offsets:
        cfg = CraneX7EnvConfig(board_offset=offset, action_space=action_space, decision_period_ticks=ticks,
                               seed=seed, **({} if episode_length is None else {"episode_length": episode_length}))
        env = gym.make(cfg.gym_id, disable_env_checker=True, **cfg.gym_kwargs)
        for k in range(episodes):
            info, taus = run_episode(env, policy, pre, post, seed=seed + k)
            rmse = [] if reference is None else dtw_rmse(resample_linear(taus), reference, True).tolist()
            results.append(EpisodeMetrics(offset, seed + k, float(info["f_avg"]), bool(info["is_success"]), rmse))
        env.close()
    return results


def _print_table(results: list[EpisodeMetrics]) -> None:
    print(f"{'offset [cm]':>11s} {'seed':>5s} {'F_avg [N]':>10s} {'success':>8s} {'DTW-RMSE grip.':>15s} {'all 8':>8s}")
    for r in results:
        grip, mean = (f"{r.dtw_rmse[-1]:15.3f}", f"{np.mean(r.dtw_rmse):8.3f}") if r.dtw_rmse else ("-" * 15, "-" * 8)
        print(f"{r.board_offset * 100:11.1f} {r.seed:5d} {r.f_avg:10.2f} {str(r.success):>8s} {grip} {mean}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="impclone-eval", description=__doc__.split("\n\n")[0])
    p.add_argument("--policy-path", required=True, help="a saved pretrained_model folder")
    p.add_argument("--board-offset", type=float, nargs="+", default=[0.0], help="board offsets, m")
    p.add_argument("--episodes", type=int, default=1, help="episodes per offset (seeds seed, seed+1, ...)")
    p.add_argument("--episode-length", type=int, default=None, help="decisions per episode (env default if unset)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--reference-repo-id", default=None, help="demonstration dataset for the DTW torque reference")
    p.add_argument("--reference-root", default=None)
    p.add_argument("--out", type=Path, default=None, help="write the per-episode metrics as JSON here")
    args = p.parse_args(argv)
    reference = torque_reference(args.reference_repo_id, args.reference_root) if args.reference_repo_id else None
    results = evaluate(args.policy_path, args.board_offset, args.episodes, args.episode_length, args.seed, reference)
    _print_table(results)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"joints": list(JOINTS), "episodes": [asdict(r) for r in results]}, indent=2))
        print(f"metrics: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
