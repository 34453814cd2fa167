"""ILBiT policy: a Transformer encoder over the follower's state window, read out at the newest token."""

from collections import deque

import torch
from lerobot.policies.pretrained import PreTrainedPolicy
from lerobot.utils.constants import OBS_STATE
from torch import Tensor, nn

from ..common import TIMESTAMP, ActionChunkMixin, with_time
from .configuration_ilbit import ILBiTConfig


class ILBiTTransformer(nn.Module):
    """(B, n_obs_steps, state_dim) normalised states and (B, n_obs_steps) times s (or None) -> (B, 1, chunk_size,
    action_dim) normalised chunk, read out at the newest token. input_dim = state_dim (+ 1 with a time channel)."""

    def __init__(self, config: ILBiTConfig, input_dim: int, action_dim: int):
        super().__init__()
        self.input_proj = nn.Linear(input_dim, config.d_model)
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
        self.head = nn.Linear(config.d_model, config.chunk_size * action_dim)
        self.chunk_shape = (config.chunk_size, action_dim)

    def forward(self, states: Tensor, times: Tensor | None) -> Tensor:
        tokens = self.encoder(self.input_proj(with_time(states, times)) + self.pos_embed)
        return self.head(self.norm(tokens[:, -1:])).unflatten(-1, self.chunk_shape)


class ILBiTPolicy(ActionChunkMixin, PreTrainedPolicy):
    config_class = ILBiTConfig
    name = "ilbit"

    def __init__(self, config: ILBiTConfig, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config = config
        self.model = ILBiTTransformer(config, self.input_dim(), config.action_feature.shape[0])
        self.reset()

    def reset(self) -> None:
        """Forget the observation history and the queued actions; restart the decision clock (episode start)."""
        self._history: deque[Tensor] = deque(maxlen=self.config.n_obs_steps)
        self.reset_queue()

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, chunk_size, A) actions of the next decisions from a window batch[OBS_STATE] (B, n_obs_steps, 24)
        ending at batch["timestamp"] (B,) s (needed with time_input)."""
        self.eval()
        self.check_window(batch)
        return self.model(batch[OBS_STATE], self.window_times(batch))[:, -1]

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, A) from one observation (B, 24): queues it into the window (the start padded with the first
        observation, as LeRobot's dataset pads windows that reach before an episode) and returns the next queued
        action, predicting a new chunk when the queue is empty."""
        state = batch[OBS_STATE]
        if not self._history:
            self._history.extend([state] * (self.config.n_obs_steps - 1))
        self._history.append(state)
        window = {OBS_STATE: torch.stack(list(self._history), dim=1), TIMESTAMP: self.decision_time(len(state))}
        return self.next_action(lambda: self.predict_action_chunk(window))
