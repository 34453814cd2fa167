"""`impclone-annotate`: write the EP-action dataset of a LeRobot dataset of bilateral demonstrations.

Example:
    impclone-annotate --src-repo-id local/wipe_demos --src-root data/wipe_demos \
        --dst-repo-id local/wipe_demos_ep --dst-root data/wipe_demos_ep --seed 0 --pf-n-particles 1000

`--space task` writes the task-space action [x_eq, K_x, ...] instead (PF defaults: PFConfig.task_space()).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys

from lerobot_impclone.datasets.annotate import (
    FPS_MISMATCH_POLICIES,
    SPACES,
    AnnotationError,
    SignalSpec,
    annotate_dataset,
)
from lerobot_impclone.ep import PFConfig


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="impclone-annotate", description=__doc__.split("\n\n")[0])
    p.add_argument("--src-repo-id", required=True, help="source dataset repo id")
    p.add_argument("--src-root", default=None, help="local folder of the source dataset")
    p.add_argument("--dst-repo-id", required=True, help="repo id of the EP dataset to write")
    p.add_argument("--dst-root", default=None, help="folder to write it to (default: LeRobot's cache for the id)")
    spec = SignalSpec()
    p.add_argument("--theta-feature", default=spec.theta_feature, help="feature holding the leader's θ (rad)")
    p.add_argument("--tau-feature", default=spec.tau_feature, help="feature holding the leader's τ̂ (Nm)")
    p.add_argument("--theta-names", default=",".join(spec.theta_names), help="comma-separated θ entry names")
    p.add_argument("--tau-names", default=",".join(spec.tau_names), help="comma-separated τ̂ entry names")
    p.add_argument("--space", choices=SPACES, default="joint",
                   help="joint: [θ_eq, K_eq] per joint; task: tool position and stiffness in N/m, plus the gripper")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fps-mismatch", choices=FPS_MISMATCH_POLICIES, default="error")
    p.add_argument("--overwrite", action="store_true", help="replace an existing destination")
    p.add_argument("--push-to-hub", action="store_true", help="push the result with LeRobot's own Hub API")
    p.add_argument("--no-progress", action="store_true")
    pf = p.add_argument_group(
        "particle filter (PFConfig; defaults: the paper's Table pf, or PFConfig.task_space() with --space task)"
    )
    for f in dataclasses.fields(PFConfig):
        kind = type(f.default)
        pf.add_argument(f"--pf-{f.name.replace('_', '-')}", dest=f"pf_{f.name}", type=kind, default=None)
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(message)s")
    base = PFConfig.task_space() if args.space == "task" else PFConfig()
    given = {f.name: getattr(args, f"pf_{f.name}") for f in dataclasses.fields(PFConfig)}
    config = dataclasses.replace(base, **{k: v for k, v in given.items() if v is not None})
    signals = SignalSpec(
        theta_feature=args.theta_feature,
        tau_feature=args.tau_feature,
        theta_names=tuple(args.theta_names.split(",")),
        tau_names=tuple(args.tau_names.split(",")),
    )
    try:
        ds = annotate_dataset(
            args.src_repo_id,
            args.dst_repo_id,
            src_root=args.src_root,
            dst_root=args.dst_root,
            signals=signals,
            space=args.space,
            config=config,
            seed=args.seed,
            fps_mismatch=args.fps_mismatch,
            overwrite=args.overwrite,
            push_to_hub=args.push_to_hub,
            progress=not args.no_progress,
        )
    except (AnnotationError, FileExistsError) as err:
        print(f"impclone-annotate: error: {err}", file=sys.stderr)
        return 2
    print(f"wrote {ds.meta.total_episodes} episodes, {ds.meta.total_frames} frames to {ds.root}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
