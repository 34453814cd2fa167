"""Bilateral demonstrations (episode dicts from `lerobot_impclone.sim.record_demo`) → a LeRobot v3 dataset.

Layout (DESIGN.md, Conventions), one frame per 2 ms control tick (500 Hz, no video):

| key                   | shape | content                                                | names              |
|-----------------------|-------|--------------------------------------------------------|--------------------|
| `observation.state`   | (24,) | follower `[θ (rad), ω (rad/s), τ̂ (Nm, RFOB)]`         | `TRAJECTORY_NAMES` |
| `action`              | (24,) | leader `[θ, ω, τ̂]` (τ̂ = the operator's torque as seen) | `TRAJECTORY_NAMES` |
| `truth.k_h`           | (8,)  | operator stiffness K_h(t), Nm/rad                      | `j1.k_h` …         |
| `truth.theta_h_eq`    | (8,)  | operator equilibrium point θ_h_eq(t), rad              | `j1.theta_h_eq` …  |
| `truth.contact_force` | (1,)  | exact tool-board normal force, N                       | `contact_force`    |
| `truth.phase`         | (1,)  | operator plan phase (0 reach, 1 press/wipe, 2 lift)    | `phase`            |

A task-space operator (`space="task"`) has `truth.k_h` (4,) in N/m for tool_x/y/z and Nm/rad for the gripper
(names `tool_x.k_h` …) and `truth.theta_h_eq` (4,) in m and rad (names `tool_x.x_h_eq` … `gripper.theta_h_eq`).

Ground truth stays under `truth.*`: `dataset_to_policy_features` ignores it, so no policy ever sees it.

The simulation settings (board offset, seeds, gains, ...) are written to `meta/impclone_sim.json`. LeRobot ignores
unknown files under `meta/` when loading and `push_to_hub` uploads the whole folder, so the file survives both;
read it back with `load_sim_settings(dataset)`.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import datasets
import numpy as np
from lerobot.datasets import LeRobotDataset
from tqdm import tqdm

from lerobot_impclone.constants import (
    ACTION,
    FPS,
    JOINTS,
    OBS_STATE,
    TRAJECTORY_NAMES,
    TRUTH_FORCE,
    TRUTH_K,
    TRUTH_THETA_EQ,
)
from lerobot_impclone.datasets.staging import staged_dir
from lerobot_impclone.ep.task_space import TASK_DOFS, TASK_EQ_NAMES

TRUTH_PHASE = "truth.phase"
SIM_SETTINGS_FILE = "meta/impclone_sim.json"
ROBOT_TYPE = "crane_x7_bilateral_sim"


def _float_feature(columns: list[str]) -> dict:
    return {"dtype": "float32", "shape": (len(columns),), "names": columns}


def demo_features(space: str = "joint") -> dict[str, dict]:
    """The dataset features of demonstrations whose operator acts in `space`: "joint" (truth per joint, K_h Nm/rad,
    θ_h_eq rad) or "task" (truth per task DOF tool_x/y/z + gripper: K_h N/m, x_h_eq m; gripper Nm/rad, rad)."""
    if space == "joint":
        dofs, eq = list(JOINTS), ["theta_h_eq"] * len(JOINTS)
    elif space == "task":
        dofs, eq = list(TASK_DOFS), [e.replace("_eq", "_h_eq") for e in TASK_EQ_NAMES]
    else:
        raise ValueError(f"space must be 'joint' or 'task', got {space!r}")
    return {
        OBS_STATE: _float_feature(TRAJECTORY_NAMES),
        ACTION: _float_feature(TRAJECTORY_NAMES),
        TRUTH_K: _float_feature([f"{d}.k_h" for d in dofs]),
        TRUTH_THETA_EQ: _float_feature([f"{d}.{e}" for d, e in zip(dofs, eq)]),
        TRUTH_FORCE: _float_feature(["contact_force"]),
        TRUTH_PHASE: {"dtype": "int64", "shape": (1,), "names": ["phase"]},
    }


def episode_columns(ep: Mapping[str, np.ndarray], features: Mapping[str, dict]) -> dict[str, np.ndarray]:
    """One `record_demo` episode dict → arrays keyed by dataset feature, each of shape (T, dim)."""
    follower = np.concatenate([ep["follower_theta"], ep["follower_omega"], ep["follower_tau"]], axis=1)
    leader = np.concatenate([ep["leader_theta"], ep["leader_omega"], ep["leader_tau"]], axis=1)
    cols = {
        OBS_STATE: follower.astype(np.float32),
        ACTION: leader.astype(np.float32),
        TRUTH_K: np.asarray(ep["truth_k"], dtype=np.float32),
        TRUTH_THETA_EQ: np.asarray(ep["truth_theta_eq"], dtype=np.float32),
        TRUTH_FORCE: np.asarray(ep["contact_force"], dtype=np.float32).reshape(-1, 1),
        TRUTH_PHASE: np.asarray(ep["phase"], dtype=np.int64).reshape(-1, 1),
    }
    n_frames = {k: len(v) for k, v in cols.items()}
    if len(set(n_frames.values())) != 1:
        raise ValueError(f"episode arrays disagree on the number of frames: {n_frames}")
    for key, col in cols.items():
        if col.shape[1:] != features[key]["shape"]:
            raise ValueError(f"{key}: expected per-frame shape {features[key]['shape']}, got {col.shape[1:]}")
    return cols


def write_demo_dataset(
    episodes: Sequence[Mapping[str, np.ndarray]],
    repo_id: str,
    root: str | Path,
    task: str = "wipe the board",
    push_to_hub: bool = False,
    sim_settings: Mapping | None = None,
    overwrite: bool = False,
    space: str = "joint",
) -> LeRobotDataset:
    """Write demonstrations as a LeRobot v3 dataset at 500 Hz and return it loaded from `root`.

    Args:
        episodes: `record_demo` dicts (leader_/follower_ theta/omega/tau (T, 8), truth_k, truth_theta_eq (T, 8),
            contact_force (T,), phase (T,)).
        repo_id: dataset id, e.g. "local/wipe_demos" (any "owner/name" for a local-only dataset).
        root: final dataset folder. The dataset is built in a sibling temporary folder and moved into place only
            once complete, so an error never leaves a half-written dataset at `root`.
        task: the natural-language task string stored with every frame.
        push_to_hub: upload with LeRobot's own `LeRobotDataset.push_to_hub` after writing.
        sim_settings: JSON-serialisable simulation settings (board_offset in m, seeds, gains, ...) saved as
            `meta/impclone_sim.json`.
        overwrite: replace an existing `root` (only after the new dataset is complete); otherwise raise.
        space: where the operator's truth lives, "joint" or "task" (`demo_features`).
    """
    if not episodes:
        raise ValueError("no episodes to write")
    with staged_dir(root, overwrite) as tmp_root:
        _build(episodes, repo_id, tmp_root, task, sim_settings or {}, demo_features(space))
    dataset = LeRobotDataset(repo_id, root=root)
    if push_to_hub:
        dataset.push_to_hub()
    return dataset


def _episode_buffer(cols: dict[str, np.ndarray], episode_index: int, task: str) -> dict:
    """A whole episode in the form `save_episode(episode_data=...)` takes (what `add_frame` would have built frame
    by frame: 500 Hz episodes are long, and per-frame adds cost ~1 ms each). `index` and `task_index` are
    placeholders that `save_episode` overwrites."""
    n = len(cols[OBS_STATE])
    return {
        "size": n,
        "task": [task] * n,
        "episode_index": episode_index,
        "index": np.zeros(n, dtype=np.int64),
        "task_index": np.zeros(n, dtype=np.int64),
        "frame_index": np.arange(n, dtype=np.int64),
        "timestamp": (np.arange(n) / FPS).astype(np.float32),
        **cols,
    }


def save_episodes(
    columns: Iterable[dict[str, np.ndarray]],
    repo_id: str,
    root: Path,
    features: dict,
    task: str,
    robot_type: str = ROBOT_TYPE,
    progress: bool = True,
) -> None:
    """Create a 500 Hz LeRobot dataset at `root` (a fresh folder, e.g. a `staged_dir`) from whole episodes, each
    a dict of `features`' columns (T, dim), and finalise it. One progress bar counts episodes."""
    dataset = LeRobotDataset.create(repo_id, FPS, features=features, root=root, robot_type=robot_type, use_videos=False)
    bars = datasets.is_progress_bar_enabled()
    datasets.disable_progress_bars()  # LeRobot maps every row through `datasets`; our bar counts episodes
    try:
        for cols in tqdm(columns, desc="writing episodes", unit="ep", disable=not progress):
            dataset.save_episode(episode_data=_episode_buffer(cols, dataset.meta.total_episodes, task))
    finally:
        dataset.finalize()
        if bars:
            datasets.enable_progress_bars()


def _build(episodes, repo_id: str, root: Path, task: str, sim_settings: Mapping, features: dict) -> None:
    save_episodes((episode_columns(ep, features) for ep in episodes), repo_id, root, features, task)
    (root / SIM_SETTINGS_FILE).write_text(json.dumps(dict(sim_settings), indent=2, sort_keys=True))


def load_sim_settings(dataset: LeRobotDataset) -> dict:
    """The simulation settings saved beside a demonstration dataset ({} if it has none)."""
    path = Path(dataset.root) / SIM_SETTINGS_FILE
    return json.loads(path.read_text()) if path.exists() else {}
