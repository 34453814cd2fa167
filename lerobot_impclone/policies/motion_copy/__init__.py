from .configuration_motion_copy import MotionCopyConfig

__all__ = ["MotionCopyConfig"]
