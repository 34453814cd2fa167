"""Which part of an EP replay's force gap is estimation and which is execution physics.

    .venv/bin/python scripts/ep_execution_check.py --duration 8 --seed 0

Records one wiping demonstration at the nominal board height, estimates [θ_eq, K_eq] with the particle filter, and
replays both the estimate and the operator's TRUE [θ_h_eq, K_h] through EP execution, for each execution-damping
setting (SimConfig.ep_damping_mu, s) and injection point (SimConfig.ep_injection). Prints F_avg (N) beside the
demonstration's.
"""

import argparse

import numpy as np

from lerobot_impclone.ep import PFConfig, estimate_ep
from lerobot_impclone.metrics.force import f_avg
from lerobot_impclone.pipeline import replay
from lerobot_impclone.sim import BilateralSim, SimConfig, WipeOperator, record_demo


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=8.0, help="demonstration length, s")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--mu", type=float, nargs="+", default=[0.0, 0.05, 0.2], help="ep_damping_mu values, s")
    args = p.parse_args()
    sim = BilateralSim(SimConfig(), seed=args.seed)
    sim.reset(seed=args.seed)
    demo = record_demo(sim, WipeOperator(seed=args.seed, duration=args.duration), reset=False)
    est = estimate_ep(demo["leader_theta"], demo["leader_tau"], PFConfig(), seed=args.seed)
    actions = {"truth": np.concatenate([demo["truth_theta_eq"], demo["truth_k"]], axis=1),
               "PF estimate": np.concatenate([est.theta_eq, est.k_eq], axis=1)}
    print(f"demonstration F_avg {f_avg(demo['contact_force'], phase=demo['phase']):.2f} N")
    print(f"{'injection':>10s} {'mu [s]':>7s} " + " ".join(f"{k:>12s}" for k in actions))
    for injection in ("hand", "reference"):
        for mu in args.mu:
            sim = BilateralSim(SimConfig(ep_injection=injection, ep_damping_mu=mu), seed=args.seed)
            forces = [f_avg(replay(sim, "ep", a, seed=args.seed), phase=demo["phase"]) for a in actions.values()]
            print(f"{injection:>10s} {mu:7.2f} " + " ".join(f"{v:12.2f}" for v in forces))


if __name__ == "__main__":
    main()
