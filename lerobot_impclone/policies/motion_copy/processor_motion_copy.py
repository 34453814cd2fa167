"""Motion Copy pipelines: LeRobot's defaults with IDENTITY normalisation (the replay is already in SI units)."""

from typing import Any

from lerobot.processor import PolicyAction, PolicyProcessorPipeline, make_default_pre_post_processors

from .configuration_motion_copy import MotionCopyConfig


def make_motion_copy_pre_post_processors(
    config: MotionCopyConfig,
    dataset_stats: dict[str, dict[str, Any]] | None = None,
) -> tuple[PolicyProcessorPipeline[dict[str, Any], dict[str, Any]], PolicyProcessorPipeline[PolicyAction, PolicyAction]]:
    return make_default_pre_post_processors(config, dataset_stats)
