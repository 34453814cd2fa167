"""Wiping-force metrics: the paper's F_avg over the contact window, the force-height slope, a contact-lost flag.

Forces are the true tool-board normal force in N (positive = the cleaner presses on the board; the paper's figure
plots the pressing force as negative). Contact means a force above CONTACT_THRESHOLD = 0.5 N (DESIGN.md); the
window runs from t_s to t_f, the first and last contact samples of the wiping phase, and

    F_avg = dt / (t_f - t_s) * sum_{t = t_s}^{t_f} F_z(t)        (the paper's equation, both ends included).
"""

from dataclasses import dataclass

import numpy as np

CONTACT_THRESHOLD = 0.5  # N
WIPE_PHASE = 1  # the phase label of press/wipe in recorded demonstrations (lerobot_impclone.sim.operator)
MIN_CONTACT_FRACTION = 0.5  # contact_lost when fewer wiping-phase samples than this are in contact


@dataclass(frozen=True)
class WipeForce:
    """F_avg N, the window t_s, t_f s (nan without contact), the contact fraction of the wiping phase, contact_lost."""

    f_avg: float
    t_s: float
    t_f: float
    contact_fraction: float
    contact_lost: bool


def wipe_force(force: np.ndarray, dt: float = 0.002, phase: np.ndarray | None = None,
               threshold: float = CONTACT_THRESHOLD) -> WipeForce:
    """Force metrics of one trial from force (T,) N sampled every dt s.

    phase: (T,) int labels; only samples labelled WIPE_PHASE count (None: the whole trial is the wiping phase).
    F_avg is 0 and contact_lost True when the wiping phase never reaches the threshold.
    """
    force = np.asarray(force, float)
    in_wipe = np.ones(len(force), bool) if phase is None else np.asarray(phase) == WIPE_PHASE
    contact = np.flatnonzero(in_wipe & (force > threshold))
    fraction = len(contact) / max(int(in_wipe.sum()), 1)
    if len(contact) == 0:
        return WipeForce(0.0, float("nan"), float("nan"), 0.0, True)
    i_s, i_f = contact[0], contact[-1]
    duration = max((i_f - i_s) * dt, dt)
    f_avg = dt / duration * float(force[i_s : i_f + 1].sum())
    return WipeForce(f_avg, i_s * dt, i_f * dt, fraction, fraction < MIN_CONTACT_FRACTION)


def f_avg(force: np.ndarray, dt: float = 0.002, phase: np.ndarray | None = None,
          threshold: float = CONTACT_THRESHOLD) -> float:
    """The paper's average wiping force, N (see wipe_force)."""
    return wipe_force(force, dt, phase, threshold).f_avg


def contact_lost(force: np.ndarray, dt: float = 0.002, phase: np.ndarray | None = None,
                 threshold: float = CONTACT_THRESHOLD) -> bool:
    """True when less than MIN_CONTACT_FRACTION of the wiping phase is in contact (see wipe_force)."""
    return wipe_force(force, dt, phase, threshold).contact_lost


def force_height_slope(board_offset: np.ndarray, f_avgs: np.ndarray) -> float:
    """Slope of a linear fit of F_avg (N) against board offset (m, positive = higher), in N/cm.

    Several trials per offset are fine (pass them flattened, offsets repeated).
    """
    slope_per_m = np.polyfit(np.asarray(board_offset, float), np.asarray(f_avgs, float), 1)[0]
    return float(slope_per_m / 100.0)
