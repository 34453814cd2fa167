"""Impedance Cloning for LeRobot."""

from . import policies  # noqa: F401
from . import envs, robots, teleoperators  # noqa: F401
