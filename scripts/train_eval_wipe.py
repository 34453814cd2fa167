"""The wiping experiment end to end: demos -> EP dataset -> lerobot-train -> closed-loop impclone-eval.

    python scripts/train_eval_wipe.py --out outputs/wipe_policies           # the recipe of docs/policies.md
    python scripts/train_eval_wipe.py --out /tmp/wipe_small --small         # a quick smoke run (minutes)

1. `impclone-record`: `--episodes` wiping demonstrations of `--duration` s at the nominal board height (500 Hz).
2. `impclone-annotate`: the particle filter writes the EP dataset (action = [θ_eq, K_eq]).
3. `lerobot-train` (subprocess, plugin found by discovery) for every backbone in `--policies` and action space in
   `--action-spaces`, from `configs/<backbone>_<space>.json`: trajectory baselines on the demonstrations, EP
   policies on the EP dataset. Per-backbone batch sizes (`--batch-size-ilbit`, `--batch-size-mamba`) because one
   Mamba sample is a window with a target chunk at each of its `sequence_length` steps and one ILBiT sample is
   one chunk.
4. `--dagger-rounds` DAgger rounds for every EP policy: `impclone-dagger` rolls the last checkpoint out in closed
   loop from the demos' starts, labels each rollout with its demo's EP (the operator's plan is time-indexed) and
   aggregates, then `lerobot-train` trains a fresh policy on the aggregate (`<backbone>_ep_dagger<r>`).
5. Motion Copy of demonstration 0 in both action spaces (the replay baselines), saved like a trained policy.
6. `impclone-eval` of every policy at every `--offsets` board offset (m), episodes as long as the demonstrations.
7. `results.csv`, `results.md` (F_avg and success per offset beside the demonstrations' F_avg; DTW-RMSE of the
   follower torque), `f_avg_vs_offset.png` under `--out`.

The demonstrations' F_avg uses the env's definition (mean normal force from the first to the last contact above
0.5 N over the whole episode), so the two columns compare like with like. Steps that already have their output
are skipped (`--force` redoes them), so an interrupted run resumes.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
CONFIGS = {"ilbit": "ilbit", "mamba_bilateral": "mamba"}  # policy type -> configs/<name>_<space>.json prefix
DECISION_DT = 0.01  # s: the env's default decision period (5 ticks of 2 ms) = the policies' frame_stride 5
EVAL_SEED = 1000  # initial-pose noise of the evaluation episodes, unseen in training (demos use seeds 0..n-1)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, required=True, help="output folder (datasets, checkpoints, results)")
    p.add_argument("--small", action="store_true",
                   help="a quick smoke run: 2 demos of 6 s, 200 / 100 steps, offset 0 only")
    p.add_argument("--duration", type=float, default=8.0, help="demonstration (and evaluation episode) length, s")
    p.add_argument("--episodes", type=int, default=6, help="demonstrations")
    p.add_argument("--steps-ilbit", type=int, default=1500, help="lerobot-train optimizer steps, ILBiT")
    p.add_argument("--steps-mamba", type=int, default=1000, help="lerobot-train optimizer steps, Mamba")
    p.add_argument("--batch-size-ilbit", type=int, default=32, help="ILBiT windows per batch (one chunk each)")
    p.add_argument("--batch-size-mamba", type=int, default=8, help="Mamba windows per batch (a chunk at each of 64 steps)")
    p.add_argument("--num-workers", type=int, default=2, help="lerobot-train data loader workers")
    p.add_argument("--offsets", type=float, nargs="+", default=[-0.06, 0.0, 0.06], help="board offsets, m")
    p.add_argument("--dagger-rounds", type=int, default=2, help="DAgger rounds for the EP policies (0: none)")
    p.add_argument("--train-args", action="append", default=[], metavar="ARG",
                   help="extra lerobot-train arguments for every training, e.g. --train-args=--policy.chunk_size=1 "
                        "--train-args=--policy.n_action_steps=1 (trainings whose checkpoint exists are skipped: "
                        "use a fresh --out or --force)")
    p.add_argument("--policies", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    p.add_argument("--action-spaces", nargs="+", default=["trajectory", "ep"], choices=["trajectory", "ep"])
    p.add_argument("--seed", type=int, default=0, help="demo seeds seed..seed+episodes-1; training seed")
    p.add_argument("--force", action="store_true", help="redo steps whose output exists")
    args = p.parse_args(argv)
    if args.small:
        args.episodes, args.duration, args.steps_ilbit, args.steps_mamba, args.offsets = 2, 6.0, 200, 100, [0.0]
        args.dagger_rounds = min(args.dagger_rounds, 1)
    return args


def run(cmd: list[str], done: Path, force: bool) -> None:
    """Run `cmd` unless `done` exists (and not `force`); fail loudly with the command's output tail."""
    if done.exists() and not force:
        print(f"skip (exists): {done}")
        return
    print("$ " + " ".join(cmd), flush=True)
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
           "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1")}  # docs/policies.md: 2 threads thrash here
    result = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"failed ({result.returncode}): {' '.join(cmd)}\n{result.stdout[-2000:]}\n{result.stderr[-4000:]}")


def record_and_annotate(args: argparse.Namespace) -> tuple[Path, Path]:
    demos, ep = args.out / "data" / "wipe_demos", args.out / "data" / "wipe_demos_ep"
    run([str(BIN / "impclone-record"), "--task", "wipe", "--episodes", str(args.episodes), "--duration",
         str(args.duration), "--seed", str(args.seed), "--repo-id", "local/wipe_demos", "--root", str(demos),
         "--overwrite"], demos / "meta" / "info.json", args.force)
    run([str(BIN / "impclone-annotate"), "--src-repo-id", "local/wipe_demos", "--src-root", str(demos),
         "--dst-repo-id", "local/wipe_demos_ep", "--dst-root", str(ep), "--seed", str(args.seed), "--overwrite",
         "--no-progress"], ep / "meta" / "info.json", args.force)
    return demos, ep


def train(args: argparse.Namespace, policy: str, space: str, dataset: Path, name: str | None = None) -> Path:
    """lerobot-train one (backbone, action space) on `dataset` into train/`name` (default `<policy>_<space>`);
    returns its last checkpoint's pretrained_model folder."""
    out = args.out / "train" / (name or f"{policy}_{space}")
    steps, batch = (args.steps_ilbit, args.batch_size_ilbit) if policy == "ilbit" else (args.steps_mamba,
                                                                                         args.batch_size_mamba)
    checkpoint = out / "checkpoints" / "last" / "pretrained_model"
    if args.force and out.exists():
        shutil.rmtree(out)  # lerobot-train refuses an existing output_dir
    run([str(BIN / "lerobot-train"), f"--config_path={REPO / 'configs' / f'{CONFIGS[policy]}_{space}.json'}",
         f"--dataset.repo_id=local/{dataset.name}", f"--dataset.root={dataset}", f"--steps={steps}",
         f"--batch_size={batch}", f"--num_workers={args.num_workers}", f"--save_freq={steps}",
         f"--log_freq={max(1, steps // 10)}", f"--seed={args.seed}", f"--output_dir={out}", *args.train_args],
        checkpoint / "model.safetensors", force=False)
    return checkpoint


def dagger(args: argparse.Namespace, policy: str, checkpoint: Path, dataset: Path) -> dict[str, Path]:
    """`--dagger-rounds` rounds of impclone-dagger + lerobot-train from an EP checkpoint trained on `dataset`;
    returns {f"{policy}_ep_dagger{r}": checkpoint}."""
    out = {}
    for r in range(1, args.dagger_rounds + 1):
        aggregate = args.out / "data" / f"wipe_demos_ep_{policy}_dagger{r}"
        run([str(BIN / "impclone-dagger"), "--policy-path", str(checkpoint), "--src-repo-id", f"local/{dataset.name}",
             "--src-root", str(dataset), "--dst-repo-id", f"local/{aggregate.name}", "--dst-root", str(aggregate),
             "--seed", str(100 * r), "--overwrite", "--no-progress"], aggregate / "meta" / "info.json", args.force)
        name = f"{policy}_ep_dagger{r}"
        checkpoint, dataset = train(args, policy, "ep", aggregate, name), aggregate
        out[name] = checkpoint
    return out


def motion_copy(args: argparse.Namespace, space: str, dataset: Path) -> Path:
    """Save Motion Copy of demonstration 0 of `dataset` with its processors, as impclone-eval loads policies."""
    out = args.out / "train" / f"motion_copy_{space}"
    if (out / "model.safetensors").exists() and not args.force:
        return out
    from lerobot.datasets import LeRobotDataset
    from lerobot.policies.factory import make_policy, make_pre_post_processors

    from lerobot_impclone.policies import MotionCopyConfig

    ds = LeRobotDataset(f"local/{dataset.name}", root=dataset)
    cfg = MotionCopyConfig(device="cpu", push_to_hub=False, dataset_repo_id=ds.repo_id, dataset_root=str(dataset))
    policy = make_policy(cfg, ds_meta=ds.meta)
    for part in (policy, *make_pre_post_processors(cfg, dataset_stats=ds.meta.stats)):
        part.save_pretrained(out)
    return out


def evaluate(args: argparse.Namespace, name: str, checkpoint: Path, demos: Path) -> list[dict]:
    out = args.out / "eval" / f"{name}.json"
    run([str(BIN / "impclone-eval"), "--policy-path", str(checkpoint), "--board-offset",
         *[str(o) for o in args.offsets], "--episode-length", str(round(args.duration / DECISION_DT)), "--seed",
         str(EVAL_SEED), "--reference-repo-id", "local/wipe_demos", "--reference-root", str(demos), "--out",
         str(out)], out, args.force)
    return json.loads(out.read_text())["episodes"]


def demo_f_avg(demos: Path) -> float:
    """Mean over the demonstrations of F_avg (N) with the env's contact window (whole episode, > 0.5 N)."""
    from lerobot.datasets import LeRobotDataset

    from lerobot_impclone.constants import TRUTH_FORCE
    from lerobot_impclone.datasets.columns import episode_arrays
    from lerobot_impclone.metrics.force import f_avg

    ds = LeRobotDataset("local/wipe_demos", root=demos)
    return float(np.mean([f_avg(force.reshape(-1)) for force in episode_arrays(ds, TRUTH_FORCE)]))


def write_results(out: Path, rows: list[dict], demo: float) -> None:
    with open(out / "results.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    offsets = sorted({r["board_offset_m"] for r in rows})
    names = list(dict.fromkeys(r["policy"] for r in rows))
    cell = {(r["policy"], r["board_offset_m"]): r for r in rows}
    head = "| policy | " + " | ".join(f"{o * 100:+.0f} cm" for o in offsets) + " |\n|" + "---|" * (len(offsets) + 1)
    lines = [f"Demonstrations (0 cm): F_avg = {demo:.2f} N.", "", "F_avg [N] (success):", "", head]
    for name in names:
        lines.append(f"| {name} | " + " | ".join(
            f"{cell[name, o]['f_avg_N']:.2f} ({'ok' if cell[name, o]['success'] else 'fail'})" for o in offsets) + " |")
    lines += ["", "DTW-RMSE of the follower torque vs the demonstrations' mean (Nm, mean of 8 joints / gripper):", "",
              head]
    for name in names:
        lines.append(f"| {name} | " + " | ".join(
            f"{cell[name, o]['dtw_rmse_mean_Nm']:.3f} / {cell[name, o]['dtw_rmse_gripper_Nm']:.3f}" for o in offsets)
            + " |")
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(out / "f_avg_vs_offset.png", rows, names, offsets, demo)


def plot(path: Path, rows: list[dict], names: list[str], offsets: list[float], demo: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for i, name in enumerate(names):
        f = [next(r["f_avg_N"] for r in rows if r["policy"] == name and r["board_offset_m"] == o) for o in offsets]
        style = "s--" if name.endswith("_trajectory") else "o-"
        ax.plot([o * 100 for o in offsets], f, style, color=f"C{i}", label=name)
    ax.axhline(demo, color="k", ls=":", lw=1, label="demonstrations (0 cm)")
    ax.set_xlabel("board offset [cm]")
    ax.set_ylabel("F_avg [N]")
    ax.set_title("Closed-loop wiping force vs board height")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    demos, ep = record_and_annotate(args)
    datasets = {"trajectory": demos, "ep": ep}
    checkpoints = {f"motion_copy_{s}": motion_copy(args, s, datasets[s]) for s in args.action_spaces}
    for policy in args.policies:
        for space in args.action_spaces:
            checkpoints[f"{policy}_{space}"] = train(args, policy, space, datasets[space])
        if "ep" in args.action_spaces:
            checkpoints.update(dagger(args, policy, checkpoints[f"{policy}_ep"], ep))
    rows = []
    for name, checkpoint in checkpoints.items():
        for r in evaluate(args, name, checkpoint, demos):
            rows.append({"policy": name, "board_offset_m": r["board_offset"], "seed": r["seed"],
                         "f_avg_N": r["f_avg"], "success": r["success"],
                         "dtw_rmse_mean_Nm": float(np.mean(r["dtw_rmse"])), "dtw_rmse_gripper_Nm": r["dtw_rmse"][-1]})
    write_results(args.out, rows, demo_f_avg(demos))


if __name__ == "__main__":
    main()
