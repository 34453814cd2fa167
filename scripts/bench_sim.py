"""Real-time factor of the simulated bilateral pair (MuJoCo physics + observers + 4ch control) on one core.

    .venv/bin/python scripts/bench_sim.py --seconds 20 --mode demo

Runs `seconds` of simulated time in one mode (demo: the wiping operator drives the leader; ep: autonomous EP
execution holding a pressing equilibrium; trajectory: follower-only replay of the same pressing pose) and prints the
simulated time over the wall-clock time. The operator's plan is evaluated every tick in demo mode, as in recording.
"""

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from lerobot_impclone.sim import BilateralSim, SimConfig, WipeOperator  # noqa: E402
from lerobot_impclone.sim.operator import K_PRESS, hand_torque  # noqa: E402


def run(mode: str, seconds: float) -> float:
    """Real-time factor (simulated s per wall-clock s) of `seconds` of simulated time in `mode`."""
    sim = BilateralSim(SimConfig(), seed=0)
    op = WipeOperator(seed=0, duration=seconds)
    n = int(round(seconds / sim.cfg.control_dt))
    zero = np.zeros(8)
    start = time.perf_counter()
    if mode == "demo":
        for _ in range(n):
            sim.tick_demo(hand_torque(*op.plan(sim.time), *sim.true_leader_state()))
    elif mode == "ep":
        for _ in range(n):
            sim.tick_ep(op.theta_press, K_PRESS)
    else:
        for _ in range(n):
            sim.tick_trajectory(op.theta_press, zero, zero)
    return seconds / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per mode")
    parser.add_argument("--mode", choices=("demo", "ep", "trajectory", "all"), default="all")
    args = parser.parse_args()
    modes = ("demo", "ep", "trajectory") if args.mode == "all" else (args.mode,)
    for mode in modes:
        print(f"{mode:10s} real-time factor {run(mode, args.seconds):6.1f}x  ({args.seconds:.0f} s simulated, 2 ms control, 1 ms physics)")


if __name__ == "__main__":
    main()
