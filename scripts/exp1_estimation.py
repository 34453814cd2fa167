"""Experiment 1 (validity of the EP parameter estimation) on simulated wiping demonstrations with a known operator.
Writes a Markdown table beside the paper's numbers, a CSV of the γ-β sweep and PNGs under --out.

    python scripts/exp1_estimation.py --out outputs/exp1            # paper-like sizes (10 demos, 3 seeds)
    python scripts/exp1_estimation.py --out /tmp/exp1 --small       # a quick run (2 demos, 1 seed; minutes)

What is measured: lerobot_impclone/experiments/estimation.py (module docstring). Outputs: estimation.md,
estimation.csv, estimation_grid.png, estimation_recovery.png.
"""

import argparse
import time
from pathlib import Path

from lerobot_impclone.experiments.estimation import run_estimation

PAPER = dict(n_demos=10, duration=15.0, n_particles=1000, n_seeds=3)
SMALL = dict(n_demos=2, duration=15.0, n_particles=1000, n_seeds=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("outputs/exp1"))
    parser.add_argument("--small", action="store_true", help="2 demos and 1 seed per setting")
    parser.add_argument("--seed", type=int, default=0, help="demonstrations' seed (and Table pf's filter seed)")
    args = parser.parse_args()
    start = time.perf_counter()
    run_estimation(args.out, seed=args.seed, **(SMALL if args.small else PAPER))
    print((args.out / "estimation.md").read_text())
    print(f"Experiment 1: {time.perf_counter() - start:.0f} s; outputs under {args.out}")


if __name__ == "__main__":
    main()
