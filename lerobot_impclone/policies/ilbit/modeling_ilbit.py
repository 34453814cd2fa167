"""ILBiT policy: a Transformer encoder over the follower's state window, read out at the newest token."""

from collections import deque

import torch
from lerobot.policies.pretrained import PreTrainedPolicy
from lerobot.utils.constants import OBS_STATE
from torch import Tensor, nn

from ..common import NextActionRegressionMixin
from .configuration_ilbit import ILBiTConfig


class ILBiTTransformer(nn.Module):
    """(B, n_obs_steps, state_dim) normalised states -> (B, 1, action_dim) normalised next action."""

    def __init__(self, config: ILBiTConfig, state_dim: int, action_dim: int):
        super().__init__()
        self.input_proj = nn.Linear(state_dim, config.d_model)
        self.pos_embed = nn.Parameter(torch.randn(1, config.n_obs_steps, config.d_model) * 0.02)
        layer = nn.TransformerEncoderLayer(
            config.d_model,
            config.n_heads,
            config.dim_feedforward,
            config.dropout,
            activation="gelu",
            batch_first=True,
            norm_first=True,
        )
        self.encoder = nn.TransformerEncoder(layer, config.n_layers, enable_nested_tensor=False)
        self.norm = nn.LayerNorm(config.d_model)
        self.head = nn.Linear(config.d_model, action_dim)

    def forward(self, states: Tensor) -> Tensor:
        tokens = self.encoder(self.input_proj(states) + self.pos_embed)
        return self.head(self.norm(tokens[:, -1:]))


class ILBiTPolicy(NextActionRegressionMixin, PreTrainedPolicy):
    config_class = ILBiTConfig
    name = "ilbit"

    def __init__(self, config: ILBiTConfig, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config = config
        self.model = ILBiTTransformer(
            config, config.robot_state_feature.shape[0], config.action_feature.shape[0]
        )
        self.reset()

    def reset(self) -> None:
        """Forget the observation history (start of an episode)."""
        self._history: deque[Tensor] = deque(maxlen=self.config.n_obs_steps)

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, 1, A) next action from a window batch[OBS_STATE] of shape (B, n_obs_steps, 24)."""
        self.eval()
        return self.model(batch[OBS_STATE])

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, A) from one observation (B, 24): queues it into the window, padding the start with the first
        observation as LeRobot's dataset pads windows that reach before an episode."""
        state = batch[OBS_STATE]
        if not self._history:
            self._history.extend([state] * (self.config.n_obs_steps - 1))
        self._history.append(state)
        return self.predict_action_chunk({OBS_STATE: torch.stack(list(self._history), dim=1)})[:, 0]
