"""Impedance Cloning for LeRobot."""

from . import policies  # noqa: F401
