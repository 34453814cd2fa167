"""Real-time factor of the simulated bilateral pair (MuJoCo physics + observers + 4ch control) on one core.

    taskset -c 1 .venv/bin/python scripts/bench_sim.py --seconds 20 --runs 3

Runs `seconds` of simulated time in each mode (demo: the wiping operator drives the leader; ep: autonomous EP
execution holding a pressing equilibrium; trajectory: follower-only replay of the same pressing pose) and prints the
simulated time over the wall-clock time, best and median of `runs`. The operator's plan is evaluated every tick in
demo mode, as in recording. The reference in the same run, "physics", is MuJoCo alone on the same model (two 1 ms
steps per 2 ms tick, no observers or control): the ratio shows what the control loop costs on top of the physics.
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
    if mode == "physics":
        import mujoco

        for _ in range(n):
            mujoco.mj_step(sim.model, sim.data, sim.cfg.substeps)
    elif mode == "demo":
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
    parser.add_argument("--runs", type=int, default=3, help="runs per mode (modes alternate)")
    args = parser.parse_args()
    modes = ("physics", "demo", "ep", "trajectory") if args.mode == "all" else ("physics", args.mode)
    rtf = {mode: [] for mode in modes}
    for _ in range(args.runs):
        for mode in modes:
            rtf[mode].append(run(mode, args.seconds))
    print(f"{args.seconds:.0f} s simulated per run, {args.runs} runs, 2 ms control, 1 ms physics")
    ref = np.median(rtf["physics"])
    for mode in modes:
        best, med = max(rtf[mode]), float(np.median(rtf[mode]))
        print(f"{mode:10s} real-time factor best {best:6.1f}x  median {med:6.1f}x  ({med / ref:4.2f} of physics alone)")


if __name__ == "__main__":
    main()
