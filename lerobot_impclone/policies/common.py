"""What the learned bilateral policies (ILBiT, Mamba) share: the config base, the log-K processor step, the
pre/post pipelines, the masked MSE over action chunks and the action queue.

Both policies read the follower's `observation.state` = [θ(8), ω(8), τ̂(8)] and predict the leader's actions for
the next `chunk_size` decisions, either the trajectory [θ, ω, τ̂] (24-D) or the EP action [θ_eq(8), K_eq(8)] (16-D),
and execute the first `n_action_steps` of each chunk before deciding again (chunk_size = n_action_steps = 1 is
next-action imitation, as ILBiT and the paper do).

Action chunks (defaults 50 decisions predicted, 25 executed = 0.5 s / 0.25 s, as ACT's chunk_size /
n_action_steps). They do not by themselves make EP policies work in closed loop: trained on the demonstrations
alone, both backbones wait at home with or without chunks, because the start of each push shows in the follower
state only through the follower's reaction to it (docs/policies.md). What does is DAgger with the operator's
time-indexed EP as the labeller (`lerobot_impclone.dagger`); with it, chunks and single steps both keep contact,
and chunks execute a smoother, committed push between decisions.

Time input (`time_input`, default on). Each demonstration starts at rest: for its first ~0.6 s the operator's
equilibrium point moves away from home while static friction still holds both arms, and the only trace of that in
the follower state is its τ̂ growing (0 -> 0.2 Nm at J2) as the operator's push reaches it through the force channel.
A state-only policy learns "start when τ̂ rises"; in closed loop τ̂ rises only if the policy itself pushes, so it
waits at home for ever (docs/policies.md). The time since the episode's start, t (s, divided by TIME_SCALE_S), is
therefore a 25th input channel: in training from the dataset's `timestamp` (LeRobot keeps it through the
processors) shifted by each window entry's frame offset and clamped at 0 as LeRobot clamps the states; at inference
from the policy's own decision counter, t_k = k · frame_stride · 2 ms. The env's decision period must therefore be
frame_stride ticks (its default 5 = the policies' default).

Log-K normalisation. K_eq is positive and spans decades (0.01-10 Nm/rad), so the networks see and emit log K:
  preprocessor:  ... -> LogStiffnessProcessorStep (K -> log K) -> NormalizerProcessorStep (stats in log space)
  postprocessor: UnnormalizerProcessorStep (stats in log space) -> LogStiffnessProcessorStep(inverse) (exp) -> cpu
The dataset's stats describe the stored (linear) K, so `log_space_stats` maps them to log space: min, max and the
quantiles exactly (log is monotone), mean and std by log-normal moment matching (σ² = log(1 + std²/mean²),
μ = log mean − σ²/2). Any affine normalisation is exactly inverted by the same stats, so this only sets how well
conditioned the targets are, never whether the round trip is exact. exp makes every executed K positive.
"""

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.optim import AdamWConfig
from lerobot.processor import (
    PolicyAction,
    PolicyProcessorPipeline,
    ProcessorStep,
    ProcessorStepRegistry,
    TransitionKey,
)
from lerobot.processor.factory import make_default_policy_processor_steps, make_policy_processor_pipelines
from lerobot.utils.constants import ACTION, OBS_STATE
from torch import Tensor

from lerobot_impclone.constants import CONTROL_DT

TIMESTAMP = "timestamp"  # s since the episode's start, one per sample, as LeRobotDataset returns it
TIME_SCALE_S = 1.0  # s: the time input is t / TIME_SCALE_S, O(1) over the ~1 s before the arms break away
K_EQ_SUFFIX = ".k_eq"
K_FLOOR = 1e-6  # Nm/rad: clamp before log; the estimator's own lower bound is 0.01 Nm/rad
_ORDER_STATS = ("min", "max", "q01", "q10", "q50", "q90", "q99")


def k_eq_indices(action_names: list[str]) -> list[int]:
    """Positions of the stiffness entries (`*.k_eq`) in the action vector; empty for trajectory actions."""
    return [i for i, name in enumerate(action_names) if name.endswith(K_EQ_SUFFIX)]


@dataclass
class BilateralPolicyConfig(PreTrainedConfig):
    """Fields shared by the learned bilateral policies (not registered itself).

    Args:
        frame_stride: dataset frames (2 ms each) per policy decision. One env step is one decision, so set it to the
            env's decision period / 2 ms. Default 5 = 10 ms = 100 Hz, ILBiT's own rate (Kobayashi et al. 2024);
            the Impedance Cloning paper inferred every ~100 ms over UDP (`frame_stride=50`), a communication limit,
            not the model's. Observation windows are strided by it and the targets are the leader's actions
            `frame_stride`, 2 `frame_stride`, ... frames ahead (the commands for the next decisions).
        chunk_size: decisions predicted at once (the targets of one sample).
        n_action_steps: decisions of each chunk executed before the policy predicts again (≤ chunk_size).
        time_input: feed the time since the episode's start as an extra input channel (module docstring); False
            gives the paper's state-only input.
        log_k_indices: action entries that are stiffness K_eq (Nm/rad), learned as log K. None: filled from the
            dataset's action names (`*.k_eq`) by `set_dataset_feature_metadata`; [] for trajectory actions.
        optimizer_lr: AdamW learning rate (the paper: 1e-3).
        optimizer_weight_decay: AdamW weight decay (PyTorch's AdamW default; the paper gives none).
        optimizer_grad_clip_norm: gradient-norm clip applied by lerobot-train.
        normalization_mapping: per feature type; MEAN_STD for the state and the (log-K) action.
    """

    frame_stride: int = 5
    chunk_size: int = 50
    n_action_steps: int = 25
    time_input: bool = True
    log_k_indices: list[int] | None = None
    optimizer_lr: float = 1e-3
    optimizer_weight_decay: float = 1e-2
    optimizer_grad_clip_norm: float = 10.0
    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.IDENTITY,
            "STATE": NormalizationMode.MEAN_STD,
            "ENV": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.MEAN_STD,
        }
    )

    def __post_init__(self):
        super().__post_init__()
        if self.frame_stride < 1:
            raise ValueError(f"frame_stride must be >= 1, got {self.frame_stride}")
        if not 1 <= self.n_action_steps <= self.chunk_size:
            raise ValueError(
                f"need 1 <= n_action_steps <= chunk_size, got n_action_steps={self.n_action_steps}, "
                f"chunk_size={self.chunk_size}"
            )

    def set_dataset_feature_metadata(self, features: dict[str, dict]) -> None:
        """Called by `make_policy` with the dataset's features: finds the K_eq entries of the action."""
        if self.log_k_indices is None:
            self.log_k_indices = k_eq_indices(list(features[ACTION].get("names") or []))

    def validate_features(self) -> None:
        if self.robot_state_feature is None:
            raise ValueError(f"{self.type} needs '{OBS_STATE}' (follower [θ, ω, τ̂]) as input")
        if self.action_feature is None:
            raise ValueError(f"{self.type} needs an '{ACTION}' output feature")
        action_dim = self.action_feature.shape[0]
        if any(not 0 <= i < action_dim for i in self.log_k_indices or []):
            raise ValueError(f"log_k_indices {self.log_k_indices} out of range for a {action_dim}-D action")

    def get_optimizer_preset(self) -> AdamWConfig:
        return AdamWConfig(
            lr=self.optimizer_lr,
            weight_decay=self.optimizer_weight_decay,
            grad_clip_norm=self.optimizer_grad_clip_norm,
        )

    def get_scheduler_preset(self) -> None:
        return None

    @property
    def reward_delta_indices(self) -> None:
        return None


@ProcessorStepRegistry.register("impclone_log_stiffness")
@dataclass
class LogStiffnessProcessorStep(ProcessorStep):
    """Maps the K_eq entries of the action to log K (or back with exp when `inverse`); the rest passes through.

    Args:
        k_indices: positions of K_eq (Nm/rad) in the last axis of the action.
        inverse: False in the preprocessor (K -> log K), True in the postprocessor (log K -> K > 0).
    """

    k_indices: list[int] = field(default_factory=list)
    inverse: bool = False

    def __call__(self, transition: dict) -> dict:
        action = transition.get(TransitionKey.ACTION)
        if action is None or not self.k_indices:
            return transition
        action = action.clone()
        k = action[..., self.k_indices]
        action[..., self.k_indices] = k.exp() if self.inverse else k.clamp_min(K_FLOOR).log()
        transition = transition.copy()
        transition[TransitionKey.ACTION] = action
        return transition

    def get_config(self) -> dict[str, Any]:
        return {"k_indices": list(self.k_indices), "inverse": self.inverse}

    def transform_features(self, features):
        return features


def log_space_stats(stats: dict[str, Any], k_indices: list[int]) -> dict[str, Any]:
    """Dataset stats of one feature with the `k_indices` entries mapped from K to log K (see the module doc)."""
    out = dict(stats)
    for name in _ORDER_STATS:
        if name in out:
            out[name] = _with_entries(out[name], k_indices, lambda v: np.log(np.maximum(v, K_FLOOR)))
    if "mean" in out and "std" in out:
        mean = np.maximum(np.asarray(stats["mean"], dtype=np.float64)[k_indices], K_FLOOR)
        var_log = np.log1p((np.asarray(stats["std"], dtype=np.float64)[k_indices] / mean) ** 2)
        out["mean"] = _with_entries(stats["mean"], k_indices, lambda _: np.log(mean) - var_log / 2)
        out["std"] = _with_entries(stats["std"], k_indices, lambda _: np.sqrt(var_log))
    return out


def _with_entries(value: Any, indices: list[int], fn) -> np.ndarray:
    """A copy of the stat `value` (array-like, dtype kept) with `value[indices]` replaced by `fn(value[indices])`."""
    array = np.array(value, copy=True)
    array[indices] = fn(array[indices].astype(np.float64))
    return array


def make_bilateral_pre_post_processors(
    config: BilateralPolicyConfig,
    dataset_stats: dict[str, dict[str, Any]] | None = None,
) -> tuple[PolicyProcessorPipeline[dict[str, Any], dict[str, Any]], PolicyProcessorPipeline[PolicyAction, PolicyAction]]:
    """LeRobot's default pipelines (rename, batch, device, normalise / unnormalise, cpu) with log K around the
    (un)normaliser when the action holds stiffness entries."""
    k_indices = list(config.log_k_indices or [])
    if dataset_stats is not None and k_indices and ACTION in dataset_stats:
        dataset_stats = {**dataset_stats, ACTION: log_space_stats(dataset_stats[ACTION], k_indices)}
    s = make_default_policy_processor_steps(config, dataset_stats)
    if not k_indices:
        return make_policy_processor_pipelines(
            input_steps=[s.rename_observations, s.add_batch_dim, s.to_device, s.normalize],
            output_steps=[s.unnormalize, s.to_cpu],
        )
    return make_policy_processor_pipelines(
        input_steps=[
            s.rename_observations,
            s.add_batch_dim,
            s.to_device,
            LogStiffnessProcessorStep(k_indices=k_indices),
            s.normalize,
        ],
        output_steps=[s.unnormalize, LogStiffnessProcessorStep(k_indices=k_indices, inverse=True), s.to_cpu],
    )


def window_times(timestamp: Tensor, delta_indices: list[int]) -> Tensor:
    """(B, T) time since the episode's start, s, of each entry of a window ending at `timestamp` (B,) s whose
    entries sit `delta_indices` (T) frames of 2 ms from it; clamped at 0 like LeRobot's padding of the states."""
    offsets = torch.tensor(delta_indices, dtype=timestamp.dtype, device=timestamp.device) * CONTROL_DT
    return (timestamp[:, None] + offsets).clamp_min(0.0)


def with_time(states: Tensor, times: Tensor | None) -> Tensor:
    """(..., S) states, plus the (...) times s as a last channel t / TIME_SCALE_S when given: (..., S + 1)."""
    if times is None:
        return states
    return torch.cat([states, (times / TIME_SCALE_S).to(states.dtype)[..., None]], dim=-1)


def chunked(sequence: Tensor, chunk_size: int) -> Tensor:
    """(B, T + chunk_size − 1, ...) entries one decision apart -> (B, T, chunk_size, ...): the chunk of every step."""
    windows = sequence.unfold(1, chunk_size, 1)  # (B, T, ..., chunk_size)
    return windows.movedim(-1, 2)


class ActionChunkMixin:
    """`forward`, `get_optim_params`, the decision clock and the action queue of a policy whose
    `self.model(states, times)` maps a normalised observation window (B, T_obs, 24) and its times (B, T_obs) s (None
    without `time_input`) to action chunks (B, T, chunk_size, A), one per output step; `batch[ACTION]` holds the
    actions (B, T + chunk_size − 1, A) one decision apart that those chunks cover."""

    def get_optim_params(self):
        return self.parameters()

    def window_times(self, batch: dict[str, Tensor]) -> Tensor | None:
        """Times (B, T) s of the window `batch[OBS_STATE]` (B, T, 24) of entries `frame_stride` frames apart,
        ending at `batch["timestamp"]` (B,) s."""
        if not self.config.time_input:
            return None
        if TIMESTAMP not in batch:
            raise KeyError(f"{self.name} with time_input needs batch['{TIMESTAMP}'] (s since the episode's start)")
        offsets = strided_window(batch[OBS_STATE].shape[1], self.config.frame_stride)
        return window_times(batch[TIMESTAMP].reshape(-1), offsets)

    def model_kwargs(self, batch: dict[str, Tensor]) -> dict[str, Tensor]:
        """Extra inputs of `self.model` in training, read from the batch (none by default)."""
        return {}

    def check_window(self, batch: dict[str, Tensor]) -> None:
        """`predict_action_chunk` takes an observation window (B, T, 24); single observations go to select_action."""
        if batch[OBS_STATE].dim() != 3:
            raise ValueError(f"{self.name}.predict_action_chunk expects a window batch['{OBS_STATE}'] of shape "
                             f"(B, T, state_dim), got {tuple(batch[OBS_STATE].shape)}; use select_action for one "
                             "observation per call")

    def decision_time(self, batch_size: int) -> Tensor:
        """(B,) time of the current decision, k · frame_stride · 2 ms, for `select_action` (k counts since reset)."""
        return torch.full((batch_size,), self._decision * self.config.frame_stride * CONTROL_DT)

    def input_dim(self) -> int:
        """Model input width: the state's, plus one for the time channel."""
        return self.config.robot_state_feature.shape[0] + int(self.config.time_input)

    def reset_queue(self) -> None:
        """Empty the queue of actions still to execute and restart the decision clock (start of an episode)."""
        self._queue: deque[Tensor] = deque()
        self._decision = 0

    def next_action(self, chunk: Callable[[], Tensor]) -> Tensor:
        """(B, A): the next queued action, refilled with the first `n_action_steps` of `chunk()` (B, chunk_size, A)
        when empty; advances the decision clock."""
        if not self._queue:
            self._queue.extend(chunk()[:, : self.config.n_action_steps].unbind(1))
        self._decision += 1
        return self._queue.popleft()

    def forward(self, batch: dict[str, Tensor], reduction: str = "mean") -> tuple[Tensor, dict[str, float]]:
        """Masked MSE (the paper's loss) over the action targets of every chunk. A target counts when its action
        lies inside the episode (`action_is_pad`) and the step it belongs to (the last T entries of the observation
        window) observes a real frame (`observation.state_is_pad`): LeRobot pads a window reaching before the
        episode with its first frame, and an output step fed that repeated frame would be taught targets shifted
        by the padding, a history `select_action` never produces."""
        prediction = self.model(batch[OBS_STATE], self.window_times(batch), **self.model_kwargs(batch))  # (B, T, H, A)
        target = chunked(batch[ACTION], self.config.chunk_size)
        err = (prediction - target).pow(2).mean(-1)  # (B, T, H)
        valid = torch.ones_like(err, dtype=torch.bool)
        if "action_is_pad" in batch:
            valid &= ~chunked(batch["action_is_pad"], self.config.chunk_size)
        if f"{OBS_STATE}_is_pad" in batch:
            valid &= ~batch[f"{OBS_STATE}_is_pad"][:, -err.shape[1] :, None]
        err, valid = err.flatten(1), valid.flatten(1).to(err.dtype)
        per_sample = (err * valid).sum(-1) / valid.sum(-1).clamp_min(1.0)
        loss = (err * valid).sum() / valid.sum().clamp_min(1.0)
        return (per_sample if reduction == "none" else loss), {"mse": loss.item()}


def strided_window(length: int, stride: int) -> list[int]:
    """Frame offsets of a causal window of `length` samples ending at the current frame: [-(length-1)s, ..., 0]."""
    return [stride * (i - length + 1) for i in range(length)]


def chunk_targets(window: list[int], stride: int, chunk_size: int) -> list[int]:
    """Frame offsets of the actions covering the chunks of every step of `window` (frame offsets `stride` apart):
    from one decision after its first entry to `chunk_size` decisions after its last."""
    return [window[0] + stride * (i + 1) for i in range(len(window) + chunk_size - 1)]
