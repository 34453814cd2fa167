"""Mamba-for-bilateral-control configuration: one selective-SSM block with a fixed A."""

from dataclasses import dataclass, field

from lerobot.configs import PreTrainedConfig

from ..common import BilateralPolicyConfig, chunk_targets, strided_window


@PreTrainedConfig.register_subclass("mamba_bilateral")
@dataclass
class MambaBilateralConfig(BilateralPolicyConfig):
    """Mamba as a motion encoder (Tsuji 2025, arXiv 2409.02636) as configured in the Impedance Cloning paper:
    one Mamba block, SSM state size 4, A fixed to diag[−0.5, −0.2, −0.08, −0.032], dropout keep probability 0.75.

    Reading of "one input and three output linear layers (n_i=1, n=3, n_o=1)": n_i = 1 linear input layer
    (24 + 1 time channel -> d_model), n = 3 linear layers in the output head (d_model -> d_model -> d_model ->
    chunk_size · A, SiLU between), n_o = 1 output, the next action (here a chunk of them). The Mamba block (Gu & Dao
    2023) sits between them with a pre-norm residual.

    The model is causal: trained on windows of `sequence_length` decisions with a target chunk at every step (the
    leader's actions for the next `chunk_size` decisions; the paper's Mamba predicts one, chunk_size = 1), run at
    inference one decision at a time with its SSM state and conv buffer carried across `select_action` calls (the
    recurrent form of the same computation), executing `n_action_steps` of a chunk before using the next.

    Args:
        sequence_length: decisions per training window (64 x 10 ms = 0.64 s, twice the slowest mode's time
            constant of 1/0.032 ≈ 31 decisions at Δ = 1).
        d_model: width after the input layer (ours: small for ≤ 2 ms CPU decisions).
        d_state: SSM state size per channel (the paper: 4).
        expand: inner width factor E of the block (Gu & Dao: 2).
        d_conv: causal depthwise convolution width (Gu & Dao: 4).
        a_diag: the fixed diagonal of A, shared by every channel (the paper; not learned, a buffer).
        dt_min, dt_max: range of the initial step sizes Δ (log-uniform). Around 1 so that A's diagonal reads as
            per-decision decay rates (time constants 2-31 decisions); Gu & Dao's 1e-3-1e-1 suits their learned,
            larger |A|.
        dropout: dropout probability after the block (the paper: keep probability 0.75).
        (frame_stride, log_k_indices, optimizer_*, normalization_mapping: see BilateralPolicyConfig.)
    """

    sequence_length: int = 64
    d_model: int = 32
    d_state: int = 4
    expand: int = 2
    d_conv: int = 4
    a_diag: list[float] = field(default_factory=lambda: [-0.5, -0.2, -0.08, -0.032])
    dt_min: float = 0.5
    dt_max: float = 2.0
    dropout: float = 0.25

    def __post_init__(self):
        super().__post_init__()
        if len(self.a_diag) != self.d_state or any(a >= 0 for a in self.a_diag):
            raise ValueError(f"a_diag must hold d_state={self.d_state} negative values, got {self.a_diag}")

    @property
    def observation_delta_indices(self) -> list[int]:
        return strided_window(self.sequence_length, self.frame_stride)

    @property
    def action_delta_indices(self) -> list[int]:
        return chunk_targets(self.observation_delta_indices, self.frame_stride, self.chunk_size)
