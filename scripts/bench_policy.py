"""CPU decision latency and training throughput of the learned policies at their default sizes.

    python scripts/bench_policy.py [--calls 2000] [--train-steps 30] [--batch-size 64]

Latency: one `select_action` (one decision, batch 1, the model alone, normalised input) after warm-up, median
and p95 over all decisions, and the median and maximum over the decisions that predict a new action chunk (one in
`n_action_steps` for ILBiT, which only pops its queue in between; Mamba runs its recurrent step every decision),
with torch's default thread count and with one thread. The target is ≤ 2 ms, the control period.
Throughput: training samples/s of forward + backward + AdamW step on random normalised batches (the model alone,
no data loading), where a sample is one training window (ILBiT: one chunk of `chunk_size` targets; Mamba: a chunk
at each of its `sequence_length` steps).
"""

import argparse
import time

import numpy as np
import torch
from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.policies.factory import get_policy_class
from lerobot.utils.constants import ACTION, OBS_STATE

from lerobot_impclone.policies import ILBiTConfig, MambaBilateralConfig

EP_DIM, STATE_DIM = 16, 24


def build(config_cls):
    config = config_cls(device="cpu", push_to_hub=False, log_k_indices=list(range(8, 16)))
    config.input_features = {OBS_STATE: PolicyFeature(FeatureType.STATE, (STATE_DIM,))}
    config.output_features = {ACTION: PolicyFeature(FeatureType.ACTION, (EP_DIM,))}
    return get_policy_class(config.type)(config)


def latency_ms(policy, calls: int) -> tuple[float, float, float, float]:
    """(median, p95) over all decisions and (median, max) over the chunk-predicting ones, ms."""
    policy.eval()
    policy.reset()
    obs = {OBS_STATE: torch.randn(1, STATE_DIM)}
    times, refills = [], []
    with torch.inference_mode():
        for i in range(calls + 200):
            refill = not policy._queue
            start = time.perf_counter()
            policy.select_action(obs)
            if i >= 200:  # warm-up
                times.append(time.perf_counter() - start)
                if refill:
                    refills.append(times[-1])
    ms = 1e3
    return (float(np.median(times) * ms), float(np.percentile(times, 95) * ms), float(np.median(refills) * ms),
            float(np.max(refills) * ms))


def train_samples_per_s(policy, steps: int, batch_size: int) -> float:
    cfg = policy.config
    t_obs, t_act = len(cfg.observation_delta_indices), len(cfg.action_delta_indices)
    batch = {
        OBS_STATE: torch.randn(batch_size, t_obs, STATE_DIM),
        ACTION: torch.randn(batch_size, t_act, EP_DIM),
        "action_is_pad": torch.zeros(batch_size, t_act, dtype=torch.bool),
        "timestamp": torch.rand(batch_size) * 15.0,  # s since the episode's start (the time input)
    }
    optimizer = cfg.get_optimizer_preset().build(policy.get_optim_params())
    policy.train()
    for i in range(steps + 3):
        if i == 3:  # warm-up
            start = time.perf_counter()
        loss, _ = policy.forward(batch)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    return steps * batch_size / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=2000, help="timed select_action calls per setting")
    parser.add_argument("--train-steps", type=int, default=30, help="timed optimizer steps")
    parser.add_argument("--batch-size", type=int, default=64)
    args = parser.parse_args()

    default_threads = torch.get_num_threads()
    print(f"torch {torch.__version__}, default threads {default_threads}")
    print("| policy | params | threads | decision median (ms) | decision p95 (ms) | chunk decision median / max (ms) "
          "| train samples/s |")
    print("|---|---|---|---|---|---|---|")
    for config_cls in (ILBiTConfig, MambaBilateralConfig):
        torch.manual_seed(0)
        policy = build(config_cls)
        n_params = sum(p.numel() for p in policy.parameters())
        for threads in (default_threads, 1):
            torch.set_num_threads(threads)
            median, p95, refill, worst = latency_ms(policy, args.calls)
            throughput = train_samples_per_s(policy, args.train_steps, args.batch_size)
            print(f"| {policy.name} | {n_params} | {threads} | {median:.3f} | {p95:.3f} | {refill:.3f} / {worst:.3f} "
                  f"| {throughput:.0f} |")
        torch.set_num_threads(default_threads)


if __name__ == "__main__":
    main()
