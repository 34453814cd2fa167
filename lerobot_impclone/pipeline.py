"""The small end-to-end sim pipeline: wiping demos -> EP dataset -> Motion Copy replays at other board heights.

1. Record `n_demos` wiping demonstrations with the virtual EP operator at the nominal board height (500 Hz), and
   write them as a LeRobot dataset.
2. Annotate it with the particle filter (action = [θ_eq, K_eq]) and score the estimate against the operator's known
   K_h, θ_h_eq over the wiping phase (printed table, PNG).
3. Replay demonstration 0 on the simulated pair at each board offset, twice: the EP action through the leader's
   human-torque reconstruction (Impedance Cloning), and the trajectory [θ, ω, τ̂] through the follower's
   fixed-impedance loop (Motion Copy baseline).
4. Report F_avg over the wiping phase's contact window for each (method, offset) beside the demonstration's, as a
   printed table, a CSV and a PNG.

`space="task"`: the same steps in task space (the paper's Cartesian condition): the operator's hand is a
Cartesian spring at the tool (TaskSpaceWipeOperator), the annotation writes [x_eq, K_xyz] plus the gripper
(PFConfig.task_space()), and EP replays run through the leader's task-space reconstruction (tick_ep_task). The
recovery report (step 2) is per joint and is skipped; the demo dataset's truth columns hold the Cartesian
operator's [x, y, z, gripper] truth (`datasets.demos.demo_features("task")`).
Outputs are named `wipe_*` (joint) or `wipe_task_*` (task).

Whatever the physics gives is reported; the sim parameters are fixed in `lerobot_impclone.sim` before comparing.
"""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lerobot_impclone.constants import ACTION, N_JOINTS
from lerobot_impclone.datasets.columns import episode_arrays

METHODS = ("demo", "ep", "trajectory")
SPACES = ("joint", "task")


@dataclass(frozen=True)
class ReplayResult:
    """One replay: method ("ep" or "trajectory"), board offset (m), tool-board normal force (T,) N, F_avg N."""

    method: str
    board_offset: float
    contact_force: np.ndarray
    f_avg: float


def replay(sim, method: str, actions: np.ndarray, seed: int, space: str = "joint") -> np.ndarray:
    """Replay `actions`, one per 2 ms tick, from the demo's initial state: (T, 24) trajectory, or EP actions of
    `space`: (T, 16) joint [θ_eq, K_eq], (T, 8) task [x_eq (3), gripper θ_eq, K_xyz (3), gripper K].

    Returns the true tool-board normal force per tick, (T,) N.
    """
    from lerobot_impclone.envs.crane_x7_env import execute_tick

    if method not in ("ep", "trajectory"):
        raise ValueError(f"method must be 'ep' or 'trajectory', got {method!r}")
    if space not in SPACES:
        raise ValueError(f"space must be one of {SPACES}, got {space!r}")
    mode = "ep_task" if (method, space) == ("ep", "task") else method
    sim.reset(seed=seed)
    force = np.empty(len(actions))
    for t, a in enumerate(actions):
        execute_tick(sim, mode, a)
        force[t] = sim.contact_force()
    return force


def run_sim_pipeline(
    out: Path,
    n_demos: int = 2,
    offsets: tuple[float, ...] = (-0.06, 0.0, 0.06),
    n_particles: int = 1000,
    seed: int = 0,
    duration: float = 15.0,
    space: str = "joint",
) -> list[ReplayResult]:
    """Run steps 1-4 (module docstring) under `out`; returns one result per (method, offset) plus the demo's."""
    from lerobot_impclone.datasets.annotate import annotate_dataset
    from lerobot_impclone.datasets.demos import write_demo_dataset
    from lerobot_impclone.ep import PFConfig
    from lerobot_impclone.metrics.force import f_avg
    from lerobot_impclone.sim import BilateralSim, SimConfig, WipeOperator, record_demo
    from lerobot_impclone.sim.operator import TaskSpaceWipeOperator

    if space not in SPACES:
        raise ValueError(f"space must be one of {SPACES}, got {space!r}")
    task = space == "task"
    operator, name = (TaskSpaceWipeOperator, "wipe_task") if task else (WipeOperator, "wipe")
    config = dataclasses.replace(PFConfig.task_space() if task else PFConfig(), n_particles=n_particles)
    sim = BilateralSim(SimConfig(task="wipe", board_offset=0.0), seed=seed)
    episodes = []
    for i in range(n_demos):
        sim.reset(seed=seed + i)
        episodes.append(record_demo(sim, operator(seed=seed + i, duration=duration), reset=False))
    settings = {"task": "wipe", "board_offset": 0.0, "seeds": [seed + i for i in range(n_demos)], "space": space}
    demos = write_demo_dataset(episodes, f"local/{name}_demos", out / f"{name}_demos", sim_settings=settings,
                               overwrite=True, space=space)
    ep_ds = annotate_dataset(f"local/{name}_demos", f"local/{name}_demos_ep", src_root=demos.root,
                             dst_root=out / f"{name}_demos_ep", space=space, config=config, seed=seed,
                             overwrite=True)

    if not task:
        _report_recovery(episodes, ep_ds, out)
    demo0 = episodes[0]
    phase = np.asarray(demo0["phase"])
    actions = {"ep": episode_arrays(ep_ds, ACTION)[0], "trajectory": episode_arrays(demos, ACTION)[0]}
    results = [ReplayResult("demo", 0.0, np.asarray(demo0["contact_force"]),
                            f_avg(np.asarray(demo0["contact_force"]), phase=phase))]
    for offset in offsets:
        sim = BilateralSim(SimConfig(task="wipe", board_offset=offset), seed=seed)
        for method in ("ep", "trajectory"):
            force = replay(sim, method, actions[method], seed=seed, space=space)
            results.append(ReplayResult(method, offset, force, f_avg(force, phase=phase)))
    _report(results, out, name)
    return results


def _report_recovery(episodes: list[dict], ep_ds, out: Path) -> None:
    """Print and plot the PF estimate against the operator's truth over the wiping phase of every demo."""
    from lerobot_impclone.metrics.force import WIPE_PHASE
    from lerobot_impclone.recovery import plot_recovery, recovery_table

    n = N_JOINTS
    action = np.stack(episode_arrays(ep_ds, ACTION))
    stack = {key: np.stack([ep[key] for ep in episodes]) for key in
             ("truth_k", "truth_theta_eq", "leader_theta", "leader_tau", "phase")}
    lines, _ = recovery_table(action[..., n:], action[..., :n], stack["truth_k"], stack["truth_theta_eq"],
                              stack["leader_theta"], stack["leader_tau"], stack["phase"] == WIPE_PHASE)
    print("\nEP estimate vs the virtual operator's K_h, θ_h_eq (wiping phase of every demo):")
    print("\n".join(lines))
    png = out / "wipe_ep_recovery.png"
    plot_recovery(action[..., n:], action[..., :n], stack["truth_k"], stack["truth_theta_eq"], stack["leader_theta"],
                  png, title="Wiping demo 0: PF estimate vs the virtual operator's truth")
    print(f"plot: {png}")


def _report(results: list[ReplayResult], out: Path, name: str = "wipe") -> None:
    from lerobot_impclone.metrics.force import force_height_slope

    demo = results[0]
    rows = [(r.method, r.board_offset, r.f_avg) for r in results]
    with open(out / f"{name}_replay.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["method", "board_offset_m", "f_avg_N"])
        writer.writerows(rows)
    print(f"\nF_avg over the wiping contact window (demonstration at 0 cm: {demo.f_avg:.2f} N)")
    offsets = sorted({r.board_offset for r in results[1:]})
    print(f"{'offset [cm]':>12s} " + " ".join(f"{m:>12s}" for m in ("ep", "trajectory")))
    for off in offsets:
        vals = {r.method: r.f_avg for r in results[1:] if r.board_offset == off}
        print(f"{off * 100:12.1f} " + " ".join(f"{vals[m]:12.2f}" for m in ("ep", "trajectory")))
    if len(offsets) > 1:
        slopes = [force_height_slope([r.board_offset for r in results[1:] if r.method == m],
                                     [r.f_avg for r in results[1:] if r.method == m]) for m in ("ep", "trajectory")]
        print(f"{'slope N/cm':>12s} " + " ".join(f"{v:12.3f}" for v in slopes))
    _plot(results, out / f"{name}_replay.png")
    print(f"table: {out / f'{name}_replay.csv'}\nplot: {out / f'{name}_replay.png'}")


def _plot(results: list[ReplayResult], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    demo, replays = results[0], results[1:]
    fig, (ax_f, ax_t) = plt.subplots(1, 2, figsize=(12, 4.2))
    colors = {"ep": "C1", "trajectory": "C0"}
    for method, style in (("ep", "o-"), ("trajectory", "s-")):
        rs = sorted((r for r in replays if r.method == method), key=lambda r: r.board_offset)
        label = "EP replay [θ_eq, K_eq]" if method == "ep" else "trajectory replay [θ, ω, τ]"
        ax_f.plot([r.board_offset * 100 for r in rs], [r.f_avg for r in rs], style, color=colors[method], label=label)
    ax_f.axhline(demo.f_avg, color="k", ls="--", lw=1, label="demonstration (0 cm)")
    ax_f.set_xlabel("board offset [cm]")
    ax_f.set_ylabel("F_avg [N]")
    ax_f.legend()
    ax_f.set_title("Motion Copy replay of demo 0 vs board height")
    t = np.arange(len(demo.contact_force)) * 0.002
    ax_t.plot(t, demo.contact_force, "k", lw=1, label="demonstration, 0 cm")
    for r in replays:
        if r.board_offset == min(x.board_offset for x in replays):
            ax_t.plot(t[: len(r.contact_force)], r.contact_force, lw=0.8, color=colors[r.method],
                      label=f"{r.method} replay, {r.board_offset * 100:+.0f} cm")
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel("tool-board normal force [N]")
    ax_t.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
