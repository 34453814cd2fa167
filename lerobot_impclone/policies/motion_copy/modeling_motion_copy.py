"""Motion Copy policy: no parameters, a replay buffer and a step counter."""

import numpy as np
import torch
from lerobot.datasets import LeRobotDataset
from lerobot.policies.pretrained import PreTrainedPolicy
from lerobot.utils.constants import ACTION, OBS_STATE
from torch import Tensor

from .configuration_motion_copy import MotionCopyConfig


def load_replay(config: MotionCopyConfig) -> Tensor:
    """(replay_length, A): the episode's action at frames stride, 2·stride, ... (the last frame if it is shorter)."""
    dataset = LeRobotDataset(config.dataset_repo_id, root=config.dataset_root, episodes=[config.episode_index])
    frames = dataset.hf_dataset.with_format("numpy")
    in_episode = np.asarray(frames["episode_index"]) == config.episode_index
    episode = torch.from_numpy(np.stack(frames[ACTION])[in_episode])
    steps = torch.arange(config.frame_stride, len(episode) + config.frame_stride, config.frame_stride)
    return episode[steps.clamp_max(len(episode) - 1)].float()


class MotionCopyPolicy(PreTrainedPolicy):
    config_class = MotionCopyConfig
    name = "motion_copy"

    def __init__(self, config: MotionCopyConfig, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config = config
        if config.replay_length is None:
            replay = load_replay(config)
            config.replay_length = len(replay)
        else:
            replay = torch.zeros(config.replay_length, config.action_feature.shape[0])  # filled by load
        self.register_buffer("replay", replay)
        self.reset()

    def get_optim_params(self):
        return self.parameters()

    def reset(self) -> None:
        """Rewind to the episode's start."""
        self._step = 0

    def forward(self, batch: dict[str, Tensor], reduction: str = "mean"):
        raise NotImplementedError("motion_copy replays a recording; it has nothing to train")

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, 1, A): the replayed action for the current decision (does not advance)."""
        action = self.replay[min(self._step, len(self.replay) - 1)]
        return action.expand(batch[OBS_STATE].shape[0], 1, -1).clone()

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, A): the replayed action for this decision, then advance one decision."""
        action = self.predict_action_chunk(batch)[:, 0]
        self._step += 1
        return action
