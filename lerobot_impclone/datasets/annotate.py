"""LeRobot dataset of bilateral demonstrations -> EP dataset whose action is [θ_eq(8), K_eq(8)].

The particle filter (`lerobot_impclone.ep.estimate_ep`) runs over every episode of the source dataset, reading the
leader's joint angle θ (rad) and RFOB torque τ̂ (Nm) from named entries of source features (default: the
demonstration action [θ(8), ω(8), τ̂(8)]). The output is a new LeRobot v3 dataset:

- ``action``: [θ_eq (rad), K_eq (Nm/rad)] per DOF, names ``<joint>.theta_eq`` then ``<joint>.k_eq``;
- ``ep.source_action``: the source's action, kept for analysis under a key LeRobot neither trains on nor feeds;
- ``ep.k_std``, ``ep.theta_eq_std``: posterior standard deviations; ``ep.ess``: effective sample size 1/Σw²;
- every other source feature unchanged; stats recomputed; ``meta/impclone_ep.json`` records the space, PF settings,
  seed and source.

``space="task"`` (the paper's task-space variant): the filter reads the leader's tool position x (m) and operational
force F (N) per frame instead (`lerobot_impclone.ep.task_space.task_space_signals`; the signals must be the 8 joints
J1..J7, gripper), and the action is [x_eq, y_eq, z_eq (m), gripper θ_eq (rad), K_x, K_y, K_z (N/m), gripper K
(Nm/rad)] named ``TASK_EP_ACTION_NAMES`` (``tool_x.x_eq`` … ``gripper.k_eq``); pass task-space PF settings
(``PFConfig.task_space()``). The gripper stays a joint DOF and runs in the same batched filter, converted to task
units through the preset's lever arm r (θ r in m, τ̂ / r in N) and back (θ_eq / r, K r²): under
``PFConfig.task_space()`` its settings are then exactly the Table-pf joint settings.

The output is built in a temporary folder beside the destination and moved into place only when complete; the
source dataset is only read.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from lerobot_impclone.constants import ACTION, EP_ESS, EP_K_STD, EP_SOURCE_ACTION, EP_THETA_EQ_STD, JOINTS, names
from lerobot_impclone.datasets.staging import staged_dir
from lerobot_impclone.ep import EPEstimate, PFConfig, estimate_ep
from lerobot_impclone.ep.config import TASK_SPACE_LEVER_ARM
from lerobot_impclone.ep.task_space import TASK_DOFS, TASK_EQ_NAMES, task_space_signals

META_FILE = "meta/impclone_ep.json"
FPS_MISMATCH_POLICIES = ("error", "warn")
SPACES = ("joint", "task")

log = logging.getLogger(__name__)


class AnnotationError(ValueError):
    """The source dataset cannot be annotated; the message names the episode, frame or feature at fault."""


@dataclass(frozen=True)
class SignalSpec:
    """Where the leader's θ (rad) and τ̂ (Nm) live in the source: a feature key and the entry names within it."""

    theta_feature: str = ACTION
    tau_feature: str = ACTION
    theta_names: tuple[str, ...] = tuple(names("pos"))
    tau_names: tuple[str, ...] = tuple(names("tau"))

    @property
    def joints(self) -> list[str]:
        """DOF names for the output features, taken from the θ entry names (`j1.pos` -> `j1`)."""
        return [n.rsplit(".", 1)[0] for n in self.theta_names]


def _column_indices(features: dict, key: str, entry_names: tuple[str, ...]) -> np.ndarray:
    if key not in features:
        raise AnnotationError(f"feature '{key}' is missing from the source dataset (has: {sorted(features)})")
    available = features[key].get("names") or []
    if isinstance(available, dict):  # some datasets store {"axes": [...]}
        available = next(iter(available.values()))
    missing = [n for n in entry_names if n not in available]
    if missing:
        raise AnnotationError(f"feature '{key}' has no entries named {missing} (it has {list(available)})")
    return np.array([list(available).index(n) for n in entry_names])


def _read_frames(root: Path) -> pd.DataFrame:
    """All data rows of a v3 dataset in LeRobot's own file order (the order dataset_tools writes arrays in)."""
    files = sorted((root / "data").glob("*/*.parquet"))
    if not files:
        raise AnnotationError(f"no data files under {root / 'data'}")
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


def _episode_signals(frames: pd.DataFrame, features: dict, spec: SignalSpec, min_len: int):
    """Per-episode θ and τ̂ arrays (T_e, D), validated; also the row positions of each episode in `frames`."""
    if len(spec.theta_names) != len(spec.tau_names):
        raise AnnotationError(
            f"{len(spec.theta_names)} θ entries but {len(spec.tau_names)} τ entries: the DOF counts must match"
        )
    theta_idx = _column_indices(features, spec.theta_feature, spec.theta_names)
    tau_idx = _column_indices(features, spec.tau_feature, spec.tau_names)
    thetas, taus, rows, episode_ids = [], [], [], []
    for ep, group in frames.groupby("episode_index", sort=True):
        group = group.sort_values("frame_index")
        theta = np.stack(group[spec.theta_feature].to_numpy())[:, theta_idx].astype(np.float64)
        tau = np.stack(group[spec.tau_feature].to_numpy())[:, tau_idx].astype(np.float64)
        if len(group) < min_len:
            raise AnnotationError(
                f"episode {ep} has {len(group)} frames, fewer than the resampling interval ({min_len})"
            )
        for what, arr, key, entry_names in (
            ("θ", theta, spec.theta_feature, spec.theta_names),
            ("τ", tau, spec.tau_feature, spec.tau_names),
        ):
            bad = ~np.isfinite(arr)
            if bad.any():
                t, d = np.argwhere(bad)[0]
                frame = int(group["frame_index"].iloc[t])
                raise AnnotationError(
                    f"episode {ep}, frame {frame}: {what} '{key}' entry '{entry_names[d]}' is {arr[t, d]}"
                    f" ({int(bad.sum())} non-finite values in this episode)"
                )
        thetas.append(theta)
        taus.append(tau)
        rows.append(group.index.to_numpy())
        episode_ids.append(int(ep))
    return thetas, taus, rows, episode_ids


def _check_fps(fps: float, config: PFConfig, policy: str) -> None:
    if policy not in FPS_MISMATCH_POLICIES:
        raise ValueError(f"fps_mismatch must be one of {FPS_MISMATCH_POLICIES}, got {policy!r}")
    if abs(fps * config.dt - 1.0) > 1e-6:
        msg = (
            f"dataset fps {fps} disagrees with the particle filter's Δt = {config.dt} s (1/Δt = {1 / config.dt:g}):"
            " the PF noise levels are per step, tuned for 2 ms. Resample the dataset, or set PFConfig.dt = 1/fps and"
            " retune sigma_theta/sigma_k, or pass fps_mismatch='warn' to run anyway."
        )
        if policy == "error":
            raise AnnotationError(msg)
        log.warning(msg)


def _to_task_space(theta: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leader θ, τ̂ (T, 8) -> the filter's task-space DOFs (T, 4): [x (m), gripper θ r], [F (N), gripper τ̂ / r]."""
    x, force = task_space_signals(theta, tau)
    r = TASK_SPACE_LEVER_ARM
    return np.column_stack([x, theta[:, 7] * r]), np.column_stack([force, tau[:, 7] / r])


def _gripper_to_joint_units(est: EPEstimate) -> EPEstimate:
    """Undo _to_task_space's gripper scaling in one episode's estimate: θ_eq / r (rad), K r² (Nm/rad)."""
    r = TASK_SPACE_LEVER_ARM
    scale = np.array([1.0, 1.0, 1.0, 1.0 / r])
    return EPEstimate(est.k_eq / scale**2, est.theta_eq * scale, est.k_std / scale**2, est.theta_eq_std * scale,
                      est.ess)


def _estimate(thetas, taus, config: PFConfig, seed: int, episode_ids: list[int], progress: bool):
    """Run the PF episode by episode (progress bar); episode e draws from the streams keyed by (seed, e), so its
    estimate equals `estimate_ep(theta_e, tau_e, config, seed, first_episode_index=e)`."""
    out = []
    for theta, tau, ep in tqdm(
        list(zip(thetas, taus, episode_ids)), desc="EP particle filter", unit="episode", disable=not progress
    ):
        out.append(estimate_ep(theta, tau, config=config, seed=seed, first_episode_index=ep))
    return out


def _scatter(values: list[np.ndarray], rows: list[np.ndarray], n_rows: int) -> np.ndarray:
    full = np.empty((n_rows, values[0].shape[1]), dtype=np.float32)
    for v, r in zip(values, rows):
        full[r] = v
    return full


def _feature(shape: int, entry_names: list[str]) -> dict:
    return {"dtype": "float32", "shape": (shape,), "names": entry_names}


def annotate_dataset(
    src_repo_id: str,
    dst_repo_id: str,
    *,
    src_root: str | Path | None = None,
    dst_root: str | Path | None = None,
    signals: SignalSpec = SignalSpec(),
    space: str = "joint",
    config: PFConfig = PFConfig(),
    seed: int = 0,
    fps_mismatch: str = "error",
    overwrite: bool = False,
    push_to_hub: bool = False,
    progress: bool = True,
):
    """Write the EP dataset of `src_repo_id` to `dst_root` (default: LeRobot's cache folder for `dst_repo_id`).

    space: "joint" (action [θ_eq, K_eq] per joint of `signals`) or "task" (module docstring; use
    `config=PFConfig.task_space()`). Returns the new `LeRobotDataset`. Raises `AnnotationError` naming the episode,
    frame or feature at fault for bad input, and `FileExistsError` if the destination exists and `overwrite` is
    False.
    """
    from lerobot.datasets import LeRobotDataset
    from lerobot.datasets.dataset_tools import modify_features, recompute_stats
    from lerobot.utils.constants import HF_LEROBOT_HOME

    if space not in SPACES:
        raise ValueError(f"space must be one of {SPACES}, got {space!r}")
    if space == "task" and signals.joints != list(JOINTS):
        raise AnnotationError(f"space='task' needs the signals of the joints {list(JOINTS)}, got {signals.joints}")
    src = LeRobotDataset(src_repo_id, root=src_root)
    dst = Path(dst_root) if dst_root is not None else HF_LEROBOT_HOME / dst_repo_id
    if dst.resolve() == Path(src.root).resolve():
        raise AnnotationError("the destination is the source dataset; the source is never modified")
    if dst.exists() and not overwrite:  # fail before the (long) estimation; staged_dir checks again
        raise FileExistsError(f"{dst} already exists; pass overwrite=True (CLI: --overwrite) to replace it")
    _check_fps(src.meta.fps, config, fps_mismatch)
    if ACTION not in src.meta.features:
        raise AnnotationError(f"the source dataset has no '{ACTION}' feature to replace")
    for key in (EP_SOURCE_ACTION, EP_K_STD, EP_THETA_EQ_STD, EP_ESS):
        if key in src.meta.features:
            raise AnnotationError(f"the source already has '{key}': it looks like an EP dataset already")

    frames = _read_frames(Path(src.root))
    thetas, taus, rows, episode_ids = _episode_signals(frames, src.meta.features, signals, config.resample_interval)
    if space == "task":
        thetas, taus = zip(*(_to_task_space(th, tq) for th, tq in zip(thetas, taus)))
    estimates = _estimate(thetas, taus, config, seed, episode_ids, progress)
    if space == "task":
        estimates = [_gripper_to_joint_units(e) for e in estimates]
        joints, eq_names = list(TASK_DOFS), list(TASK_EQ_NAMES)
    else:
        joints, eq_names = signals.joints, ["theta_eq"] * len(signals.joints)
    eq = [f"{j}.{e}" for j, e in zip(joints, eq_names)]
    n = len(frames)
    action = np.concatenate(
        [_scatter([e.theta_eq for e in estimates], rows, n), _scatter([e.k_eq for e in estimates], rows, n)], axis=1
    )
    source_action = src.meta.features[ACTION]
    first_pass = {
        EP_SOURCE_ACTION: (
            np.stack(frames[ACTION].to_numpy()).astype(np.float32),
            {**source_action, "dtype": "float32"},
        ),
        EP_K_STD: (_scatter([e.k_std for e in estimates], rows, n), _feature(len(joints), [f"{j}.k_std" for j in joints])),
        EP_THETA_EQ_STD: (
            _scatter([e.theta_eq_std for e in estimates], rows, n),
            _feature(len(joints), [f"{name}_std" for name in eq]),
        ),
        EP_ESS: (_scatter([e.ess for e in estimates], rows, n), _feature(len(joints), [f"{j}.ess" for j in joints])),
    }
    action_feature = _feature(2 * len(joints), eq + [f"{j}.k_eq" for j in joints])

    with staged_dir(dst, overwrite) as work, tempfile.TemporaryDirectory(dir=dst.parent, prefix=".stage-") as stage:
        # LeRobot refuses to add a feature that exists, so: drop `action` (keeping it as ep.source_action), then add
        # the new `action`. dataset_tools writes array values in the same file order as `_read_frames`.
        staged = modify_features(
            src, add_features=first_pass, remove_features=ACTION, output_dir=Path(stage) / "ds", repo_id=dst_repo_id
        )
        built = modify_features(
            staged, add_features={ACTION: (action, action_feature)}, output_dir=work, repo_id=dst_repo_id
        )
        recompute_stats(built)
        meta = {
            "transform": "lerobot_impclone.ep_action",
            "space": space,
            "source": {"repo_id": src_repo_id, "root": str(src.root)},
            "signals": dataclasses.asdict(signals),
            "pf_config": dataclasses.asdict(config),
            "seed": seed,
            "episode_streams": "estimate_ep(..., seed=seed, first_episode_index=episode_index)",
            "mean_ess": {j: float(np.mean([e.ess[:, d].mean() for e in estimates])) for d, j in enumerate(joints)},
        }
        (work / META_FILE).write_text(json.dumps(meta, indent=2))

    result = LeRobotDataset(dst_repo_id, root=dst)
    if push_to_hub:
        result.push_to_hub()
    return result


def load_annotation_meta(root: str | Path) -> dict:
    """The PF settings, seed and source recorded by `annotate_dataset` in an EP dataset's `meta/impclone_ep.json`."""
    path = Path(root) / META_FILE
    if not path.exists():
        raise FileNotFoundError(f"{path} not found: {root} is not an EP dataset written by annotate_dataset")
    return json.loads(path.read_text())
