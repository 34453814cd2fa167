"""Evaluation metrics (NumPy; heavy backends are imported inside the functions that need them)."""

from .dtw import N_REFERENCE, dtw_rmse, reference_trajectory, resample_linear

__all__ = ["N_REFERENCE", "dtw_rmse", "reference_trajectory", "resample_linear"]
