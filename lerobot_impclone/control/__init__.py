"""Bilateral control of a leader-follower pair: observers, the 4-channel law, the human-torque reconstruction.

Pure NumPy, no LeRobot, gymnasium or MuJoCo imports, so the same code can drive a real CRANE-X7 pair.
"""

from lerobot_impclone.control.bilateral import BilateralGains, four_channel, replay
from lerobot_impclone.control.human_torque import tau_human_est
from lerobot_impclone.control.observers import DisturbanceObserver, LowPass, PseudoDifferentiator, ReactionForceObserver

__all__ = [
    "BilateralGains",
    "DisturbanceObserver",
    "LowPass",
    "PseudoDifferentiator",
    "ReactionForceObserver",
    "four_channel",
    "replay",
    "tau_human_est",
]
