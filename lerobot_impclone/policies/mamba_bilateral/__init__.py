from .configuration_mamba_bilateral import MambaBilateralConfig

__all__ = ["MambaBilateralConfig"]
