"""Tiny synthetic LeRobot v3 datasets with the DESIGN.md layout, for the policy tests (no simulator, no Hub).

observation.state = follower [θ(8), ω(8), τ̂(8)]; action = the leader's trajectory [θ, ω, τ̂] (24-D, leading the
follower by a few frames) or the EP action [θ_eq(8), K_eq(8)] with K in 0.05-5 Nm/rad, both smooth functions of
the follower's recent state, so a small model can learn them in a few dozen steps.
"""

from pathlib import Path

import numpy as np
from lerobot.datasets import LeRobotDataset

from lerobot_impclone.constants import ACTION, EP_ACTION_NAMES, FPS, N_JOINTS, OBS_STATE, TRAJECTORY_NAMES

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
