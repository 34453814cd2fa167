"""Tiny synthetic LeRobot v3 datasets with the DESIGN.md layout, and small policies trained on them, for the policy
and evaluation tests (no simulator, no Hub).

observation.state = follower [θ(8), ω(8), τ̂(8)]; action = the leader's trajectory [θ, ω, τ̂] (24-D, leading the
follower by a few frames) or the EP action [θ_eq(8), K_eq(8)] with K in 0.05-5 Nm/rad, both smooth functions of
the follower's recent state, so a small model can learn them in a few dozen steps.
"""

import itertools
from pathlib import Path

import numpy as np
import torch
from lerobot.datasets import LeRobotDataset
from lerobot.datasets.factory import resolve_delta_timestamps
from lerobot.policies.factory import make_policy, make_pre_post_processors

from lerobot_impclone.constants import ACTION, EP_ACTION_NAMES, FPS, N_JOINTS, OBS_STATE, TRAJECTORY_NAMES
from lerobot_impclone.policies import ILBiTConfig, MambaBilateralConfig

LEAD_FRAMES = 5  # the leader runs this many frames ahead of the follower


def _episode(rng: np.random.Generator, n_frames: int, action_space: str) -> tuple[np.ndarray, np.ndarray]:
    """(n_frames, 24) follower states and (n_frames, A) leader actions of one episode."""
    t = (np.arange(n_frames + LEAD_FRAMES) / FPS)[:, None]
    freq = rng.uniform(0.8, 1.2, N_JOINTS) * 2 * np.pi  # rad/s
    phase = rng.uniform(0, 2 * np.pi, N_JOINTS)
    theta = 0.5 * np.sin(freq * t + phase)
    omega = 0.5 * freq * np.cos(freq * t + phase)
    tau = -0.8 * theta + 0.05 * omega
    follower = np.concatenate([theta, omega, tau], axis=1)[:n_frames]
    if action_space == "trajectory":
        action = np.concatenate([theta, omega, tau], axis=1)[LEAD_FRAMES:]
    else:
        k_eq = 0.5 * np.exp(np.log(10.0) * np.sin(freq * t + phase + 1.0))  # 0.05-5 Nm/rad
        action = np.concatenate([theta + 0.2 * np.cos(freq * t + phase), k_eq], axis=1)[LEAD_FRAMES:]
    return follower.astype(np.float32), action.astype(np.float32)


def make_dataset(
    root: Path,
    action_space: str = "ep",
    n_episodes: int = 3,
    n_frames: int = 200,
    repo_id: str = "local/impclone_policy_test",
    seed: int = 0,
) -> LeRobotDataset:
    """Write and return a finalised dataset under `root` ("trajectory" or "ep" action)."""
    action_names = TRAJECTORY_NAMES if action_space == "trajectory" else EP_ACTION_NAMES
    features = {
        OBS_STATE: {"dtype": "float32", "shape": (len(TRAJECTORY_NAMES),), "names": TRAJECTORY_NAMES},
        ACTION: {"dtype": "float32", "shape": (len(action_names),), "names": action_names},
    }
    dataset = LeRobotDataset.create(repo_id, fps=FPS, root=root, features=features, use_videos=False)
    rng = np.random.default_rng(seed)
    for _ in range(n_episodes):
        states, actions = _episode(rng, n_frames, action_space)
        for state, action in zip(states, actions, strict=True):
            dataset.add_frame({OBS_STATE: state, ACTION: action, "task": "wipe the board"})
        dataset.save_episode()
    dataset.finalize()
    return LeRobotDataset(repo_id, root=root)


_SMALL = {"device": "cpu", "push_to_hub": False, "frame_stride": 2, "chunk_size": 4, "n_action_steps": 2}
SMALL_CONFIGS = {  # small windows and chunks keep the tests fast; the defaults are documented in the configs
    "ilbit": lambda **kw: ILBiTConfig(**{**_SMALL, "n_obs_steps": 4, **kw}),
    "mamba_bilateral": lambda **kw: MambaBilateralConfig(**{**_SMALL, "sequence_length": 12, **kw}),
}


def build(policy_type: str, dataset: LeRobotDataset, **overrides):
    """Policy, pre/post processors and the windowed dataset for a small `policy_type`, as lerobot-train builds them.

    overrides: config fields (e.g. frame_stride=5) on top of SMALL_CONFIGS.
    """
    cfg = SMALL_CONFIGS[policy_type](**overrides)
    windowed = LeRobotDataset(
        dataset.repo_id, root=dataset.root, delta_timestamps=resolve_delta_timestamps(cfg, dataset.meta)
    )
    policy = make_policy(cfg, ds_meta=windowed.meta)
    pre, post = make_pre_post_processors(cfg, dataset_stats=windowed.meta.stats)
    return policy, pre, post, windowed


def batches(windowed: LeRobotDataset, pre, n: int = 4, batch_size: int = 16) -> list[dict]:
    """`n` preprocessed batches drawn with a fixed shuffle seed."""
    loader = torch.utils.data.DataLoader(
        windowed, batch_size=batch_size, shuffle=True, generator=torch.Generator().manual_seed(0)
    )
    return [pre(b) for b in itertools.islice(loader, n)]


def train(policy, fixed_batches: list[dict], steps: int) -> dict:
    """`steps` AdamW steps (the policy's preset) cycling over `fixed_batches`; returns the last info dict."""
    optimizer = policy.config.get_optimizer_preset().build(policy.get_optim_params())
    policy.train()
    for batch in itertools.islice(itertools.cycle(fixed_batches), steps):
        loss, info = policy.forward(batch)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    return info


def tiny_checkpoint(policy_type: str, dataset: LeRobotDataset, path: Path, steps: int = 5, **overrides) -> Path:
    """Train a small policy a few steps and save it with its processors, as lerobot-train's pretrained_model."""
    torch.manual_seed(0)
    policy, pre, post, windowed = build(policy_type, dataset, **overrides)
    train(policy, batches(windowed, pre, n=2), steps)
    for part in (policy, pre, post):
        part.save_pretrained(path)
    return path
