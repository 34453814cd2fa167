from .configuration_ilbit import ILBiTConfig

__all__ = ["ILBiTConfig"]
