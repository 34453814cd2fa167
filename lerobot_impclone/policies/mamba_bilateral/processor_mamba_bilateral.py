"""Mamba pre/post pipelines: LeRobot's defaults with log K around the (un)normaliser for EP actions."""

from typing import Any

from lerobot.processor import PolicyAction, PolicyProcessorPipeline

from ..common import make_bilateral_pre_post_processors
from .configuration_mamba_bilateral import MambaBilateralConfig


def make_mamba_bilateral_pre_post_processors(
    config: MambaBilateralConfig,
    dataset_stats: dict[str, dict[str, Any]] | None = None,
) -> tuple[PolicyProcessorPipeline[dict[str, Any], dict[str, Any]], PolicyProcessorPipeline[PolicyAction, PolicyAction]]:
    return make_bilateral_pre_post_processors(config, dataset_stats)
