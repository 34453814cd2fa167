"""ILBiT configuration: a Transformer over a strided window of the follower's [θ, ω, τ̂]."""

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from ..common import BilateralPolicyConfig, chunk_targets, strided_window


@PreTrainedConfig.register_subclass("ilbit")
@dataclass
class ILBiTConfig(BilateralPolicyConfig):
    """ILBiT (Kobayashi et al. 2024, arXiv 2401.16653): imitation learning for bilateral control with a Transformer.

    Input: the last `n_obs_steps` follower states [θ(8) rad, ω(8) rad/s, τ̂(8) Nm], `frame_stride` frames apart,
    each with its time since the episode's start (s) when `time_input` (see policies/common.py).
    Output: the leader's actions for the next `chunk_size` decisions (`frame_stride` frames apart, the first one
    decision ahead): the trajectory [θ, ω, τ̂] or the EP action [θ_eq (rad), K_eq (Nm/rad)]; its size comes from the
    dataset's `action` feature. ILBiT itself predicts one step (chunk_size = n_action_steps = 1); chunks are ours,
    for the closed loop (policies/common.py).

    The original's sizes are not published (background notes §2), so these are ours. They are small on purpose:
    the datasets are ~10 demonstrations (~75,000 frames at 500 Hz, the paper), 24 inputs, and a decision must take
    ≤ 2 ms on one CPU core so a policy could decide at the 2 ms control rate. 2 pre-norm encoder layers of width 64
    with 4 heads over 10 tokens (~70 k parameters) fit that; 10 tokens at the default 10 ms stride see 90 ms of
    history, about one RFOB/contact transient.

    Args:
        n_obs_steps: observation tokens in the window (the current one included).
        d_model: token width.
        n_heads: attention heads (must divide d_model).
        n_layers: Transformer encoder layers.
        dim_feedforward: hidden width of each layer's feed-forward block.
        dropout: dropout probability inside the encoder layers.
        (frame_stride, log_k_indices, optimizer_*, normalization_mapping: see BilateralPolicyConfig.)
    """

    n_obs_steps: int = 10
    d_model: int = 64
    n_heads: int = 4
    n_layers: int = 2
    dim_feedforward: int = 128
    dropout: float = 0.1

    def __post_init__(self):
        super().__post_init__()
        if self.d_model % self.n_heads:
            raise ValueError(f"d_model ({self.d_model}) must be divisible by n_heads ({self.n_heads})")

    @property
    def observation_delta_indices(self) -> list[int]:
        return strided_window(self.n_obs_steps, self.frame_stride)

    @property
    def action_delta_indices(self) -> list[int]:
        return chunk_targets([0], self.frame_stride, self.chunk_size)
