"""LeRobot robot type `crane_x7_bilateral_sim` (config only here; LeRobot finds the class by its module name)."""

from .config_crane_x7_bilateral_sim import CraneX7BilateralSimConfig

__all__ = ["CraneX7BilateralSimConfig"]
