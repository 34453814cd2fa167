"""Registered LeRobot policies: `ilbit`, `mamba_bilateral`, `motion_copy` (configs only; models load lazily)."""

from .ilbit.configuration_ilbit import ILBiTConfig
from .mamba_bilateral.configuration_mamba_bilateral import MambaBilateralConfig
from .motion_copy.configuration_motion_copy import MotionCopyConfig

__all__ = ["ILBiTConfig", "MambaBilateralConfig", "MotionCopyConfig"]
