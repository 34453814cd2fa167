"""LeRobot teleoperator type `ep_operator` (config only here; LeRobot finds the class by its module name)."""

from .config_ep_operator import EPOperatorConfig

__all__ = ["EPOperatorConfig"]
