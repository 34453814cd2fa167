"""Read a feature of a loaded LeRobot dataset back as one array per episode."""

from __future__ import annotations

import numpy as np


def episode_arrays(dataset, key: str) -> list[np.ndarray]:
    """`key` of every episode of `dataset` (a LeRobotDataset), in episode order, each (T_e, dim) or (T_e,).

    The column is read once; the episodes are sliced by the dataset's own episode index ranges.
    """
    column = np.stack(dataset.hf_dataset.with_format("numpy")[key])
    return [column[ep["dataset_from_index"] : ep["dataset_to_index"]] for ep in dataset.meta.episodes]
