"""Motion Copy configuration: replay of one recorded episode's action, the paper's replay baseline."""

from dataclasses import dataclass, field

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.optim import AdamWConfig
from lerobot.utils.constants import ACTION


@PreTrainedConfig.register_subclass("motion_copy")
@dataclass
class MotionCopyConfig(PreTrainedConfig):
    """Replays episode `episode_index` of a dataset step by step: the trajectory [θ, ω, τ̂] (the fixed-impedance
    Motion Copy baseline) or the EP action [θ_eq, K_eq] (the paper's replay-based Impedance Cloning).

    Decision k returns the recorded action at frame (k + 1)·`frame_stride`, the same "one decision ahead" target
    the learned policies are trained on; after the episode's end the last frame is held. The replayed sequence is
    a buffer of the policy, saved in model.safetensors, so a saved Motion Copy loads without the dataset.

    Args:
        dataset_repo_id: repo id of the dataset to replay (needed only when building from the dataset).
        dataset_root: local root of that dataset (None: LeRobot's cache for `dataset_repo_id`).
        episode_index: which episode to replay (the paper replays one of its ten demonstrations).
        frame_stride: dataset frames (2 ms each) per decision = the env's decision period / 2 ms.
        replay_length: decisions in the replay; filled in when the sequence is read from the dataset, so that a
            saved policy can rebuild its buffer before its weights load.
    """

    dataset_repo_id: str | None = None
    dataset_root: str | None = None
    episode_index: int = 0
    frame_stride: int = 5
    replay_length: int | None = None
    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.IDENTITY,
            "STATE": NormalizationMode.IDENTITY,
            "ENV": NormalizationMode.IDENTITY,
            "ACTION": NormalizationMode.IDENTITY,
        }
    )

    def __post_init__(self):
        super().__post_init__()
        if self.replay_length is None and self.dataset_repo_id is None:
            raise ValueError("motion_copy needs --policy.dataset_repo_id (or a saved replay)")

    def validate_features(self) -> None:
        if self.action_feature is None:
            raise ValueError(f"motion_copy needs an '{ACTION}' output feature")

    def get_optimizer_preset(self) -> AdamWConfig:
        return AdamWConfig()  # required by the interface; Motion Copy has nothing to train

    def get_scheduler_preset(self) -> None:
        return None

    @property
    def observation_delta_indices(self) -> None:
        return None

    @property
    def action_delta_indices(self) -> None:
        return None

    @property
    def reward_delta_indices(self) -> None:
        return None
