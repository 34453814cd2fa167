"""Wiping demonstrations at the nominal board height, recorded for the experiments (NumPy arrays, no dataset).

Demonstration i uses the operator seed and the reset seed `seed + i` (trial variation, tremor, initial-pose noise),
as the sim pipeline and `impclone-record` do, so the same seed gives the same demonstrations everywhere.
"""

import numpy as np
from tqdm import tqdm

from lerobot_impclone.sim import BilateralSim, SimConfig, WipeOperator, record_demo


def record_wipe_demos(n_demos: int, seed: int = 0, duration: float = 15.0, k_press_scale: float = 1.0,
                      progress: bool = True) -> list[dict[str, np.ndarray]]:
    """`n_demos` demonstrations of `duration` s at board offset 0, each the dict of `record_demo` ((T, 8) arrays).

    k_press_scale: multiplies the operator's press stiffness (WipeOperator).
    """
    sim = BilateralSim(SimConfig(task="wipe", board_offset=0.0), seed=seed)
    demos = []
    for i in tqdm(range(n_demos), desc=f"recording demos (K_press x {k_press_scale:g})", disable=not progress):
        sim.reset(seed=seed + i)
        op = WipeOperator(seed=seed + i, duration=duration, k_press_scale=k_press_scale)
        demos.append(record_demo(sim, op, reset=False))
    return demos


def stack(demos: list[dict[str, np.ndarray]], key: str) -> np.ndarray:
    """One recorded array of every demonstration, stacked: (E, T, ...) (all demos have the same length)."""
    return np.stack([d[key] for d in demos])
