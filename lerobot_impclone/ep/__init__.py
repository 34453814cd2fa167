"""Equilibrium-point model and particle-filter estimator (NumPy/numba only; no torch, LeRobot or gymnasium)."""

from .config import PFConfig
from .filter import EPEstimate, EPInputError, estimate_ep
from .model import nrmse, reconstruct_torque

__all__ = ["EPEstimate", "EPInputError", "PFConfig", "estimate_ep", "nrmse", "reconstruct_torque"]
