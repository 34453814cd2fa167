"""Mamba policy for bilateral control: one selective-SSM block (Gu & Dao 2023) in pure PyTorch with a fixed A.

Two forms of one computation:
  * `forward` (training): the whole window at once, causal conv1d and a chunked parallel scan (cumulative sums);
  * `step` (inference): one decision, carrying the SSM state h (B, E, N) and the last d_conv − 1 conv inputs.
Their outputs agree to float rounding (tests/test_policies.py checks it).
"""

import math

import torch
import torch.nn.functional as F
from lerobot.policies.pretrained import PreTrainedPolicy
from lerobot.utils.constants import OBS_STATE
from torch import Tensor, nn

from ..common import ActionChunkMixin, with_time
from .configuration_mamba_bilateral import MambaBilateralConfig

DT_LIMIT = 10.0  # decisions: upper clamp on Δ, which bounds the scan's exponents below
MAX_LOG_GROWTH = 40.0  # largest exponent the parallel scan forms (e^40 ≈ 2e17, far from float32's 3e38)


def selective_scan(x: Tensor, dt: Tensor, a: Tensor, b: Tensor, c: Tensor) -> Tensor:
    """y_t = C_t · h_t with h_t = exp(Δ_t A) h_{t-1} + Δ_t B_t x_t, h_{-1} = 0, over a window at once.

    Within a chunk, with S_t the cumulative sum of Δ A from the chunk's start,
    h_t = exp(S_t) (h_start + Σ_{s≤t} exp(−S_s) Δ_s B_s x_s): two cumulative sums instead of a loop over time.
    Chunks are short enough that −S ≤ MAX_LOG_GROWTH (Δ ≤ DT_LIMIT), and run in sequence carrying h.

    Args:
        x, dt: (B, L, E) inputs and step sizes; a: (E, N) the (negative) diagonal of A; b, c: (B, L, N).
    Returns:
        y (B, L, E), without the skip term.
    """
    chunk = max(1, int(MAX_LOG_GROWTH // (DT_LIMIT * float(a.abs().max()))))
    h = x.new_zeros(x.shape[0], x.shape[2], a.shape[1])
    ys = []
    for start in range(0, x.shape[1], chunk):
        sl = slice(start, start + chunk)
        log_decay = (dt[:, sl, :, None] * a).cumsum(dim=1)  # S_t, (B, c, E, N), ≤ 0
        inputs = (dt[:, sl] * x[:, sl])[..., None] * b[:, sl, None, :]  # Δ_s B_s x_s, (B, c, E, N)
        states = log_decay.exp() * (h[:, None] + ((-log_decay).exp() * inputs).cumsum(dim=1))
        ys.append(torch.einsum("bten,btn->bte", states, c[:, sl]))
        h = states[:, -1]
    return torch.cat(ys, dim=1)


class MambaBlock(nn.Module):
    """In-projection, causal depthwise conv, SiLU, input-dependent Δ, B, C, selective scan with fixed A, skip D,
    SiLU gate, out-projection."""

    def __init__(self, config: MambaBilateralConfig):
        super().__init__()
        inner = config.expand * config.d_model
        self.d_state = config.d_state
        self.dt_rank = math.ceil(config.d_model / 16)  # Gu & Dao's rank of the Δ projection
        self.in_proj = nn.Linear(config.d_model, 2 * inner)
        self.conv = nn.Conv1d(inner, inner, config.d_conv, groups=inner, padding=config.d_conv - 1)
        self.x_proj = nn.Linear(inner, self.dt_rank + 2 * config.d_state, bias=False)
        self.dt_proj = nn.Linear(self.dt_rank, inner)
        dt = torch.exp(torch.rand(inner) * math.log(config.dt_max / config.dt_min) + math.log(config.dt_min))
        with torch.no_grad():
            self.dt_proj.bias.copy_(dt + torch.log(-torch.expm1(-dt)))  # softplus⁻¹(dt)
        self.register_buffer("a", torch.tensor(config.a_diag).expand(inner, -1).clone())  # fixed, not learned
        self.d_skip = nn.Parameter(torch.ones(inner))
        self.out_proj = nn.Linear(inner, config.d_model)

    def _selective_params(self, x: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        dt, b, c = self.x_proj(x).split([self.dt_rank, self.d_state, self.d_state], dim=-1)
        return F.softplus(self.dt_proj(dt)).clamp_max(DT_LIMIT), b, c

    def forward(self, u: Tensor, real: Tensor | None = None) -> Tensor:
        """(B, L, d_model) -> (B, L, d_model) over the whole window. real (B, L) bool: False for padding steps
        before an episode's start, which then feed zeros to the conv and nothing to the SSM state, so the real
        steps see exactly the zero conv buffer and state that `step` starts an episode from."""
        x, z = self.in_proj(u).chunk(2, dim=-1)
        keep = None if real is None else real[..., None].to(x.dtype)
        if keep is not None:
            x = x * keep
        x = F.silu(self.conv(x.transpose(1, 2))[..., : u.shape[1]].transpose(1, 2))
        if keep is not None:
            x = x * keep
        dt, b, c = self._selective_params(x)
        y = selective_scan(x, dt, self.a, b, c)
        return self.out_proj((y + self.d_skip * x) * F.silu(z))

    def step(self, u: Tensor, state: tuple[Tensor, Tensor] | None) -> tuple[Tensor, tuple[Tensor, Tensor]]:
        """(B, d_model) -> (B, d_model) for one step. state = (conv inputs (B, E, d_conv − 1), h (B, E, N))."""
        x, z = self.in_proj(u).chunk(2, dim=-1)
        if state is None:
            conv_in = x.new_zeros(x.shape[0], x.shape[1], self.conv.kernel_size[0] - 1)
            h = x.new_zeros(x.shape[0], x.shape[1], self.d_state)
        else:
            conv_in, h = state
        window = torch.cat([conv_in, x[..., None]], dim=-1)  # (B, E, d_conv)
        x = F.silu((window * self.conv.weight[:, 0]).sum(-1) + self.conv.bias)
        dt, b, c = self._selective_params(x)
        h = torch.exp(dt[..., None] * self.a) * h + (dt * x)[..., None] * b[:, None, :]
        y = (h * c[:, None, :]).sum(-1)
        return self.out_proj((y + self.d_skip * x) * F.silu(z)), (window[..., 1:], h)


class MambaBilateralNet(nn.Module):
    """Input layer -> pre-norm residual Mamba block -> dropout -> 3-layer output head (the docstring's reading).
    input_dim = state_dim (+ 1 with a time channel)."""

    def __init__(self, config: MambaBilateralConfig, input_dim: int, action_dim: int):
        super().__init__()
        self.input_proj = nn.Linear(input_dim, config.d_model)
        self.norm = nn.LayerNorm(config.d_model)
        self.block = MambaBlock(config)
        self.dropout = nn.Dropout(config.dropout)
        self.head = nn.Sequential(
            nn.Linear(config.d_model, config.d_model),
            nn.SiLU(),
            nn.Linear(config.d_model, config.d_model),
            nn.SiLU(),
            nn.Linear(config.d_model, config.chunk_size * action_dim),
        )
        self.chunk_shape = (config.chunk_size, action_dim)

    def forward(self, states: Tensor, times: Tensor | None, real: Tensor | None = None) -> Tensor:
        """(B, L, state_dim) states and (B, L) times s (or None) -> (B, L, chunk_size, action_dim); real (B, L)
        marks the steps inside the episode (MambaBlock.forward)."""
        u = self.input_proj(with_time(states, times))
        return self.head(self.dropout(u + self.block(self.norm(u), real))).unflatten(-1, self.chunk_shape)

    def step(
        self, state: Tensor, time: Tensor | None, memory: tuple[Tensor, Tensor] | None
    ) -> tuple[Tensor, tuple[Tensor, Tensor]]:
        """(B, state_dim) state and (B,) time s (or None) -> (B, chunk_size, action_dim), carrying the block's
        memory."""
        u = self.input_proj(with_time(state, time))
        mixed, memory = self.block.step(self.norm(u), memory)
        return self.head(self.dropout(u + mixed)).unflatten(-1, self.chunk_shape), memory


class MambaBilateralPolicy(ActionChunkMixin, PreTrainedPolicy):
    config_class = MambaBilateralConfig
    name = "mamba_bilateral"

    def __init__(self, config: MambaBilateralConfig, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config = config
        self.model = MambaBilateralNet(config, self.input_dim(), config.action_feature.shape[0])
        self.reset()

    def reset(self) -> None:
        """Clear the SSM state, conv buffer and queued actions; restart the decision clock (start of an episode)."""
        self._memory: tuple[Tensor, Tensor] | None = None
        self.reset_queue()

    def model_kwargs(self, batch: dict[str, Tensor]) -> dict[str, Tensor]:
        """The steps of the window inside the episode, from LeRobot's `observation.state_is_pad` when present."""
        pad = batch.get(f"{OBS_STATE}_is_pad")
        return {} if pad is None else {"real": ~pad}

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, chunk_size, A): the chunk after the last step of a window (B, L, 24) ending at batch["timestamp"]
        (B,) s (needed with time_input), run from a zero state (padding steps skipped, `model_kwargs`)."""
        self.eval()
        self.check_window(batch)
        return self.model(batch[OBS_STATE], self.window_times(batch), **self.model_kwargs(batch))[:, -1]

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, A) from one observation (B, 24): advances the recurrent state by one decision (every call, so the
        memory sees every observation) and returns the next queued action, refilled from this step's chunk."""
        self.eval()
        state = batch[OBS_STATE]
        time = self.decision_time(len(state)) if self.config.time_input else None
        chunk, self._memory = self.model.step(state, time, self._memory)
        return self.next_action(lambda: chunk)
