"""`impclone-record`: record virtual-operator demonstrations in the simulated bilateral pair as a LeRobot dataset.

    impclone-record --task wipe --episodes 10 --board-offset 0.0 --seed 0 \
        --repo-id local/wipe_demos --root data/wipe_demos [--duration S] [--overwrite] [--push-to-hub]

Episode i uses seed `seed + i` for both the simulation reset (initial-pose noise) and the operator (plan variation,
tremor), so a dataset is reproducible from its command line, which `meta/impclone_sim.json` records.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict
from pathlib import Path

import numpy as np
from tqdm import tqdm

from lerobot_impclone.datasets.demos import write_demo_dataset

TASKS = {"wipe": "wipe the board"}  # sim task name -> natural-language task stored in the dataset


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="impclone-record", description=__doc__.split("\n\n")[0])
    p.add_argument("--task", choices=sorted(TASKS), default="wipe")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--board-offset", type=float, default=0.0, help="board height offset, m (positive = higher)")
    p.add_argument("--kp-scale", type=float, default=1.0, help="follower Kp scale in trajectory replay (stored with the demos)")
    p.add_argument("--seed", type=int, default=0, help="seed of episode 0; episode i uses seed + i")
    p.add_argument("--duration", type=float, default=None, help="episode length, s (default: the operator plan's)")
    p.add_argument("--repo-id", default="local/wipe_demos")
    p.add_argument("--root", type=Path, default=Path("data/wipe_demos"))
    p.add_argument("--overwrite", action="store_true", help="replace an existing dataset at --root")
    p.add_argument("--push-to-hub", action="store_true")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error("--episodes must be >= 1")
    return args


def main(argv: list[str] | None = None) -> None:
    from lerobot_impclone.sim import BilateralSim, SimConfig, WipeOperator, record_demo

    args = parse_args(argv)
    cfg = SimConfig(task=args.task, board_offset=args.board_offset, kp_scale=args.kp_scale)
    seeds = [args.seed + i for i in range(args.episodes)]
    sim = BilateralSim(cfg, seed=args.seed)
    duration = {} if args.duration is None else {"duration": args.duration}
    episodes = []
    for seed in tqdm(seeds, desc="recording demos", unit="ep"):
        sim.reset(seed=seed)
        operator = WipeOperator(seed=seed, board_offset=args.board_offset, **duration)
        episodes.append(record_demo(sim, operator, reset=False))
    settings = {
        "sim_config": asdict(cfg),
        "bilateral_gains": {name: np.asarray(v).tolist() for name, v in asdict(sim.gains).items()},
        "episode_seeds": seeds,
        "duration_s": episodes[0]["time"][-1] + cfg.control_dt,
    }
    dataset = write_demo_dataset(
        episodes, args.repo_id, args.root, task=TASKS[args.task], push_to_hub=args.push_to_hub,
        sim_settings=settings, overwrite=args.overwrite,
    )
    print(f"wrote {dataset.meta.total_episodes} episodes, {dataset.meta.total_frames} frames to {args.root}")


if __name__ == "__main__":
    main()
