"""`impclone-dagger`: one DAgger round for a policy on the EP action, with the virtual operator's plan as the expert.

Why. Learned EP policies trained on the demonstrations alone never leave home in closed loop: the start of each
push shows in the follower state only through the follower's reaction to it (τ̂, the gripper's velocity), so the
policy waits for a reaction only its own push could cause (docs/policies.md). DAgger (Ross et al. 2011) breaks
that loop by adding the states the policy itself visits, labelled by the expert.

The expert's label. The virtual operator's EP plan θ_h_eq(t), K_h(t) is a function of time alone: its hand is a
spring around the plan, and the plan never looks at where the arm is (sim/operator.py). So what the operator would
command at any state the policy reaches at time t is its EP at t, whatever the state; the EP dataset holds the
particle filter's estimate of it for each demonstration. A rollout is therefore labelled frame by frame with the EP
action of the demonstration it is paired with (rollout i of source episode e: e's action at the same frame), the
same estimated labels the policy was trained on, only at new states. This holds for the EP action only: a leader
*trajectory* depends on where the arm is (a blocked arm blocks the leader), so trajectory datasets are refused.

What it writes: a new LeRobot dataset (staged, then moved into place; the source is never modified) holding every
source episode (`observation.state`, `action`) followed by the rollouts, each as long as its source episode, with
the provenance in `meta/impclone_dagger.json`. Train on it with `lerobot-train` as on any EP dataset.

Example (one round):
    impclone-dagger --policy-path outputs/train/ilbit_ep/checkpoints/last/pretrained_model \
        --src-repo-id local/wipe_demos_ep --src-root data/wipe_demos_ep \
        --dst-repo-id local/wipe_demos_ep_dagger1 --dst-root data/wipe_demos_ep_dagger1
    lerobot-train --config_path=configs/ilbit_ep.json --dataset.repo_id=local/wipe_demos_ep_dagger1 \
        --dataset.root=data/wipe_demos_ep_dagger1 ...
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from lerobot_impclone.constants import ACTION, EP_ACTION_NAMES, FPS, N_JOINTS, OBS_STATE

DAGGER_META_FILE = "meta/impclone_dagger.json"


def rollout_states(policy, pre, post, sim, seed: int, n_frames: int) -> np.ndarray:
    """(n_frames, 24) follower states [θ rad, ω rad/s, τ̂ Nm] sensed at every 2 ms tick of one closed-loop EP
    episode from `sim.reset(seed)`, the policy deciding every `frame_stride` ticks as the crane_x7 env steps it
    (row k is the state before tick k, as in the demonstrations)."""
    import torch
    from lerobot.envs.utils import preprocess_observation

    from lerobot_impclone.envs.crane_x7_env import execute_tick

    stride = getattr(policy.config, "frame_stride", 5)
    sim.reset(seed=seed)
    policy.reset()
    states = np.zeros((n_frames, 3 * N_JOINTS), dtype=np.float32)
    action = None
    for k in range(n_frames):
        states[k] = np.concatenate(sim.follower_state())
        if k % stride == 0:
            batch = preprocess_observation({"agent_pos": states[k][None]})
            with torch.inference_mode():
                action = post(policy.select_action(pre(batch)))[0].cpu().numpy().astype(np.float64)
        execute_tick(sim, "ep", action)
    return states


def _check_ep_action(features: dict, repo_id: str) -> None:
    names = list(features.get(ACTION, {}).get("names") or [])
    if names != EP_ACTION_NAMES:
        raise ValueError(
            f"{repo_id}: DAgger relabels rollouts with the operator's time-indexed EP, which needs the joint-space EP "
            f"action {EP_ACTION_NAMES[:2]}...; its '{ACTION}' is {names[:3]}... (a leader trajectory depends on the "
            "arm's state, so it cannot be relabelled this way)"
        )


def aggregate_dataset(
    policy_path: str | Path,
    src_repo_id: str,
    src_root: str | Path | None,
    dst_repo_id: str,
    dst_root: str | Path,
    rollouts_per_episode: int = 1,
    seed: int = 0,
    board_offset: float = 0.0,
    overwrite: bool = False,
    progress: bool = True,
):
    """Write source episodes + labelled rollouts of the policy at `policy_path` as a new dataset; return it loaded.

    Args:
        policy_path: a saved EP policy with its processors (lerobot-train's `pretrained_model`).
        src_repo_id, src_root: the EP dataset the policy was trained on.
        dst_repo_id, dst_root: the aggregated dataset to write (staged; `overwrite` replaces an existing one).
        rollouts_per_episode: closed-loop rollouts per source episode; rollout j of episode e starts from
            `sim.reset(seed + j · n_episodes + e)` (initial-pose noise) and is labelled with e's action.
        board_offset: whiteboard height of the rollouts, m (the demonstrations' height: 0 for impclone-record's).
    """
    from lerobot.datasets import LeRobotDataset
    from tqdm import tqdm

    from lerobot_impclone.datasets.columns import episode_arrays
    from lerobot_impclone.datasets.demos import ROBOT_TYPE, save_episodes
    from lerobot_impclone.datasets.staging import staged_dir
    from lerobot_impclone.evaluate import load_policy
    from lerobot_impclone.sim import BilateralSim, SimConfig

    if rollouts_per_episode < 1:
        raise ValueError(f"rollouts_per_episode must be >= 1, got {rollouts_per_episode}")
    if Path(dst_root).exists() and not overwrite:  # before minutes of rollouts, not after
        raise FileExistsError(f"{dst_root} already exists; pass overwrite=True (CLI: --overwrite) to replace it")
    src = LeRobotDataset(src_repo_id, root=src_root)
    _check_ep_action(src.meta.features, src_repo_id)
    if src.meta.fps != FPS:
        raise ValueError(
            f"{src_repo_id} is at {src.meta.fps} fps; rollouts are recorded at the control rate, {FPS} fps"
        )
    policy, pre, post = load_policy(policy_path)
    if policy.config.output_features[ACTION].shape != src.meta.features[ACTION]["shape"]:
        raise ValueError(f"policy at {policy_path} outputs {policy.config.output_features[ACTION].shape}, "
                         f"the dataset's action is {src.meta.features[ACTION]['shape']}")
    states, actions = episode_arrays(src, OBS_STATE), episode_arrays(src, ACTION)
    sim = BilateralSim(SimConfig(task="wipe", board_offset=board_offset), seed=seed)
    jobs = [(j, e) for j in range(rollouts_per_episode) for e in range(len(states))]
    rollouts = []
    for j, e in tqdm(jobs, desc="DAgger rollouts", unit="ep", disable=not progress):
        sim_seed = seed + j * len(states) + e
        rollouts.append((e, sim_seed, rollout_states(policy, pre, post, sim, sim_seed, len(states[e]))))

    features = {key: {k: src.meta.features[key][k] for k in ("dtype", "shape", "names")} for key in (OBS_STATE, ACTION)}
    episodes = [(s, a) for s, a in zip(states, actions, strict=True)] + [(s, actions[e]) for e, _, s in rollouts]
    columns = ({OBS_STATE: s.astype(np.float32), ACTION: a.astype(np.float32)} for s, a in episodes)
    task = str(src.meta.tasks.index[0])  # the demonstrations' one task string
    with staged_dir(dst_root, overwrite) as tmp_root:
        save_episodes(columns, dst_repo_id, tmp_root, features, task, src.meta.robot_type or ROBOT_TYPE, progress)
        meta = {
            "source": {"repo_id": src_repo_id, "root": str(src.root), "episodes": len(states)},
            "policy_path": str(policy_path),
            "board_offset_m": board_offset,
            "label_rule": "rollout of source episode e: e's action at the same frame (the operator's EP is a "
                          "function of time only)",
            "rollouts": [{"episode_index": len(states) + i, "label_episode": e, "sim_seed": s}
                         for i, (e, s, _) in enumerate(rollouts)],
        }
        (tmp_root / DAGGER_META_FILE).write_text(json.dumps(meta, indent=2))
    return LeRobotDataset(dst_repo_id, root=dst_root)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="impclone-dagger", description=__doc__.split("\n\n")[0])
    p.add_argument("--policy-path", required=True, help="saved EP policy (lerobot-train's pretrained_model folder)")
    p.add_argument("--src-repo-id", required=True, help="the EP dataset the policy was trained on")
    p.add_argument("--src-root", default=None, help="its local folder")
    p.add_argument("--dst-repo-id", required=True, help="repo id of the aggregated dataset to write")
    p.add_argument("--dst-root", required=True, help="folder to write it to")
    p.add_argument("--rollouts-per-episode", type=int, default=1, help="closed-loop rollouts per source episode")
    p.add_argument("--seed", type=int, default=100, help="sim seed of the first rollout (initial-pose noise)")
    p.add_argument("--board-offset", type=float, default=0.0, help="board height of the rollouts, m")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --dst-root")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    try:
        ds = aggregate_dataset(args.policy_path, args.src_repo_id, args.src_root, args.dst_repo_id, args.dst_root,
                               args.rollouts_per_episode, args.seed, args.board_offset, args.overwrite,
                               not args.no_progress)
    except (ValueError, FileExistsError) as err:
        print(f"impclone-dagger: error: {err}", file=sys.stderr)
        return 2
    print(f"wrote {ds.meta.total_episodes} episodes ({ds.meta.total_frames} frames) to {ds.root}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
