"""Experiment 2 (wiping, robustness to board height) in joint space on the simulated pair, plus the
operator-stiffness sweep. Writes Markdown tables beside the paper's numbers, CSVs and PNGs under --out.

    python scripts/exp2_wipe_height.py --out outputs/exp2            # paper-like sizes (about 20 min on 1 core)
    python scripts/exp2_wipe_height.py --out /tmp/exp2 --small       # a quick run (a few minutes)

Protocol: lerobot_impclone/experiments/wipe_height.py (module docstring). Outputs: wipe_height.{md,csv,png},
stiffness_sweep.{md,csv,png}.
"""

import argparse
import time
from pathlib import Path

from lerobot_impclone.experiments.wipe_height import (KP_SCALES, OFFSETS, STIFFNESS_SCALES, SWEEP_OFFSETS,
                                                      run_stiffness_sweep, run_wipe_height)

PAPER = dict(n_demos=10, duration=15.0, n_particles=1000, n_trials=5, offsets=OFFSETS, scales=STIFFNESS_SCALES)
SMALL = dict(n_demos=2, duration=15.0, n_particles=300, n_trials=2, offsets=(-0.10, -0.06, 0.0, 0.04, 0.08),
             scales=(0.25, 1.0, 4.0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("outputs/exp2"))
    parser.add_argument("--small", action="store_true", help="fewer demos, particles, trials, offsets and scales")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--skip-sweep", action="store_true", help="only the main experiment")
    args = parser.parse_args()
    size = dict(SMALL if args.small else PAPER)
    offsets, scales = size.pop("offsets"), size.pop("scales")

    start = time.perf_counter()
    run_wipe_height(args.out, offsets=offsets, kp_scales=KP_SCALES, seed=args.seed, **size)
    print((args.out / "wipe_height.md").read_text())
    print(f"main experiment: {time.perf_counter() - start:.0f} s")
    if not args.skip_sweep:
        start = time.perf_counter()
        run_stiffness_sweep(args.out, scales=scales, offsets=SWEEP_OFFSETS, kp_scales=(1.0,), seed=args.seed, **size)
        print((args.out / "stiffness_sweep.md").read_text())
        print(f"stiffness sweep: {time.perf_counter() - start:.0f} s")
    print(f"outputs under {args.out}")


if __name__ == "__main__":
    main()
