"""Impedance Cloning for LeRobot."""
