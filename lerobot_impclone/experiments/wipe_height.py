"""Experiment 2 in joint space: wiping force against board height, EP execution vs fixed-impedance replay.

Protocol (the paper's, on the simulated CRANE-X7 pair):

1. Record `n_demos` wiping demonstrations (three strokes, `duration` s) at the nominal board height (demos.py).
2. Run the particle filter (`PFConfig`, Table pf, `n_particles`) over demonstration 0's leader θ and τ̂ (the filter
   is independent per episode, so this equals episode 0 of the annotated dataset).
3. Motion Copy of demonstration 0 at every board offset, `n_trials` trials each. Trial k starts from the reset seed
   TRIAL_SEED + k: the initial-pose noise N(0, SimConfig.init_noise = 0.01 rad) on J1-J7, unseen in the demos. The
   replayed actions are the same in every trial, so the spread over trials is what the physics makes of a
   different start. Methods:
   - "ep": the estimated [θ_eq, K_eq] through EP execution (BilateralSim.tick_ep);
   - "oracle": the operator's true [θ_h_eq, K_h] through EP execution (separates estimator error from execution);
   - "trajectory <s> Kp": the leader's [θ, ω, τ̂] through the follower's fixed-impedance loop, Kp scaled by s.
4. Per trial: F_avg over the wiping phase's contact window and the contact-lost flag (metrics.force); per method:
   force-height slopes of per-trial linear fits over SLOPE_RANGE, mean ± SD over trials (the paper's statistic).

The operator-stiffness sweep (`run_stiffness_sweep`) repeats 1-4 with the operator's press stiffness scaled
(WipeOperator k_press_scale: K_PRESS x s, press depth / s, so the demos press with about the same force) at
SWEEP_OFFSETS, slopes over 0 ... +6 cm. Sim parameters are fixed.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from lerobot_impclone.control.bilateral import BilateralGains
from lerobot_impclone.ep import PFConfig, estimate_ep
from lerobot_impclone.experiments.demos import record_wipe_demos
from lerobot_impclone.experiments.report import markdown_table, mean_std, sample_std, write_csv
from lerobot_impclone.metrics.force import force_height_slope, wipe_force
from lerobot_impclone.pipeline import replay
from lerobot_impclone.sim import BilateralSim, SimConfig
from lerobot_impclone.sim.operator import K_PRESS

OFFSETS = (-0.10, -0.08, -0.06, -0.04, -0.02, -0.01, 0.0, 0.01, 0.02, 0.04, 0.06, 0.08, 0.10)  # m, the paper's
SLOPE_RANGE = (0.0, 0.08)  # m, the paper's 0 ... +8 cm
KP_SCALES = (1.0, 0.75, 0.5)
TRIAL_SEED = 1000  # reset seed of trial 0 (demos use seeds 0 ... n_demos - 1)
STIFFNESS_SCALES = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
SWEEP_OFFSETS = (-0.06, 0.0, 0.06)  # m
SWEEP_SLOPE_RANGE = (0.0, 0.06)  # m
# The paper's force-height slopes, N/cm, absolute values, mean ± SD of per-trial fits over 0 ... +8 cm. CARTESIAN
# space (its joint-space slopes are not given); keyed by our method labels.
PAPER_CARTESIAN_SLOPES = {"ep": "0.13 ± 0.03", "trajectory 1 Kp": "0.83 ± 0.05", "trajectory 0.75 Kp": "0.52 ± 0.09",
                          "trajectory 0.5 Kp": "0.34 ± 0.06"}
METHOD_COLORS = {"ep": "C1", "oracle": "C2"}  # trajectory replays: shades of blue by Kp scale


@dataclass(frozen=True)
class Method:
    """A replayed action and its execution: kind "ep" or "oracle" (EP execution) or "trajectory" at kp_scale."""

    kind: str
    kp_scale: float = 1.0

    @property
    def label(self) -> str:
        return f"trajectory {self.kp_scale:g} Kp" if self.kind == "trajectory" else self.kind


def methods_for(kp_scales: tuple[float, ...]) -> list[Method]:
    """EP, oracle and one trajectory replay per Kp scale."""
    return [Method("ep"), Method("oracle")] + [Method("trajectory", s) for s in kp_scales]


@dataclass(frozen=True)
class Trial:
    """One replay: method label, board offset m, trial index, F_avg N, contact lost."""

    label: str
    board_offset: float
    trial: int
    f_avg: float
    contact_lost: bool


@dataclass(frozen=True)
class CloneResult:
    """One cloned demonstration replayed everywhere.

    k_press_scale: the operator's press-stiffness scale. demo_f_avg: (n_demos,) F_avg of every demonstration, N
    (demo 0 is the one replayed). trials: every replay. methods: the replayed methods, in order.
    """

    k_press_scale: float
    demo_f_avg: np.ndarray
    trials: list[Trial]
    methods: list[Method]

    def select(self, label: str, lo: float = -np.inf, hi: float = np.inf) -> list[Trial]:
        """The trials of one method with lo <= board offset <= hi (m)."""
        return [t for t in self.trials if t.label == label and lo - 1e-9 <= t.board_offset <= hi + 1e-9]

    def offsets(self) -> list[float]:
        return sorted({t.board_offset for t in self.trials})

    def slopes(self, label: str, lo: float, hi: float) -> np.ndarray:
        """Per-trial force-height slopes (n_trials,) N/cm of one method, linear fits over lo ... hi m."""
        trials = self.select(label, lo, hi)
        return np.array([force_height_slope([t.board_offset for t in trials if t.trial == k],
                                            [t.f_avg for t in trials if t.trial == k])
                         for k in sorted({t.trial for t in trials})])


def clone_actions(demo: dict[str, np.ndarray], n_particles: int, seed: int) -> dict[str, np.ndarray]:
    """The replayable actions of one demo: "ep" and "oracle" (T, 16) [θ_eq, K_eq], "trajectory" (T, 24) [θ, ω, τ̂]."""
    est = estimate_ep(demo["leader_theta"], demo["leader_tau"], config=PFConfig(n_particles=n_particles), seed=seed)
    return {"ep": np.concatenate([est.theta_eq, est.k_eq], axis=1),
            "oracle": np.concatenate([demo["truth_theta_eq"], demo["truth_k"]], axis=1),
            "trajectory": np.concatenate([demo["leader_theta"], demo["leader_omega"], demo["leader_tau"]], axis=1)}


def replay_trials(actions: dict[str, np.ndarray], phase: np.ndarray, methods: list[Method],
                  offsets: tuple[float, ...], n_trials: int, progress: bool = True) -> list[Trial]:
    """Every method at every board offset (m), n_trials trials from reset seeds TRIAL_SEED + k."""
    trials = []
    jobs = [(offset, m) for offset in offsets for m in methods]
    for offset, m in tqdm(jobs, desc="replays", disable=not progress):
        sim = BilateralSim(SimConfig(task="wipe", board_offset=offset, kp_scale=m.kp_scale), seed=TRIAL_SEED)
        mode = "trajectory" if m.kind == "trajectory" else "ep"
        for k in range(n_trials):
            wf = wipe_force(replay(sim, mode, actions[m.kind], seed=TRIAL_SEED + k), phase=phase)
            trials.append(Trial(m.label, offset, k, wf.f_avg, wf.contact_lost))
    return trials


def clone_and_replay(n_demos: int = 10, duration: float = 15.0, n_particles: int = 1000,
                     offsets: tuple[float, ...] = OFFSETS, kp_scales: tuple[float, ...] = KP_SCALES,
                     n_trials: int = 5, seed: int = 0, k_press_scale: float = 1.0,
                     progress: bool = True) -> CloneResult:
    """Steps 1-4 of the module docstring for one operator stiffness."""
    demos = record_wipe_demos(n_demos, seed=seed, duration=duration, k_press_scale=k_press_scale, progress=progress)
    demo_f_avg = np.array([wipe_force(d["contact_force"], phase=d["phase"]).f_avg for d in demos])
    methods = methods_for(kp_scales)
    trials = replay_trials(clone_actions(demos[0], n_particles, seed), demos[0]["phase"], methods, offsets, n_trials,
                           progress)
    return CloneResult(k_press_scale, demo_f_avg, trials, methods)


def _cell(trials: list[Trial]) -> str:
    lost = sum(t.contact_lost for t in trials)
    return mean_std([t.f_avg for t in trials]) + (f" (lost {lost}/{len(trials)})" if lost else "")


def _lost_offsets(result: CloneResult, label: str) -> str:
    lost = [(o, sum(t.contact_lost for t in result.select(label, o, o)), len(result.select(label, o, o)))
            for o in result.offsets()]
    lost = [f"{o * 100:+g} ({k}/{n})" for o, k, n in lost if k]
    return ", ".join(lost) + " cm" if lost else "never"


def _ep_range(result: CloneResult, label: str, lo: float, hi: float) -> str:
    means = [np.mean([t.f_avg for t in result.select(label, o, o)]) for o in result.offsets() if lo <= o <= hi]
    return f"{min(means):.2f} ... {max(means):.2f} N" if means else "n/a"


def wipe_height_tables(result: CloneResult) -> str:
    """The Markdown tables of the main experiment: F_avg per offset, slopes, the paper's joint-space statements."""
    labels = [m.label for m in result.methods]
    n = len({t.trial for t in result.trials})
    f_rows = [[f"{o * 100:+g}"] + [_cell(result.select(lab, o, o)) for lab in labels] for o in result.offsets()]
    lo, hi = SLOPE_RANGE
    s_rows = [[lab, mean_std(result.slopes(lab, lo, hi), 3), PAPER_CARTESIAN_SLOPES.get(lab, "—")] for lab in labels]
    traj = f"trajectory {max(m.kp_scale for m in result.methods):g} Kp"
    below = [o for o in result.offsets() if o < -0.06 + 1e-9]
    claims = [
        ["demonstration F_avg (0 cm)", "the operator's ~4-5 N",
         f"demo 0 (replayed): {result.demo_f_avg[0]:.2f} N; all {len(result.demo_f_avg)}: "
         f"{mean_std(result.demo_f_avg)} N"],
        [f"{traj}: contact lost (trials lost / {n}) at", "≤ -6 cm (force almost disappears)",
         _lost_offsets(result, traj)],
        ["EP F_avg (trial means) over -6 ... +10 cm", "≈ 4-5 N", _ep_range(result, "ep", -0.06 - 1e-9, 0.10)],
        ["EP below -6 cm", "decreases gradually",
         ", ".join(f"{o * 100:+g} cm: {np.mean([t.f_avg for t in result.select('ep', o, o)]):.2f} N" for o in below)
         or "n/a"],
        ["EP: contact lost at", "—", _lost_offsets(result, "ep")],
        ["oracle (true K_h, θ_h_eq) over -6 ... +10 cm", "—", _ep_range(result, "oracle", -0.06 - 1e-9, 0.10)],
    ]
    return "\n\n".join([
        f"F_avg [N] over the wiping contact window, mean ± SD over {n} trials (lost: contact in < 50 % of the "
        "wiping phase; F_avg is 0 without contact)\n\n"
        + markdown_table(["offset [cm]"] + labels, f_rows),
        f"Force-height slope over {lo * 100:+g} ... {hi * 100:+g} cm [N/cm], per-trial linear fits, mean ± SD "
        "(ours: JOINT space, signed, positive = more force on a higher board; paper: CARTESIAN space, absolute)\n\n"
        + markdown_table(["method", "ours (joint space)", "paper (Cartesian space)"], s_rows),
        "Beside the paper's joint-space statements (its Fig. force_result is missing from the source; the text "
        "gives these)\n\n" + markdown_table(["quantity", "paper (joint space)", "ours (joint space)"], claims),
    ])


def trials_csv(path: Path, results: list[CloneResult]) -> None:
    """Every trial of every result as one CSV row."""
    write_csv(path, ["k_press_scale", "method", "board_offset_m", "trial", "f_avg_N", "contact_lost"],
              [[r.k_press_scale, t.label, t.board_offset, t.trial, f"{t.f_avg:.4f}", int(t.contact_lost)]
               for r in results for t in r.trials])


def _save(fig, ax, path: Path) -> None:
    import matplotlib.pyplot as plt

    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_wipe_height(result: CloneResult, path: Path) -> None:
    """F_avg vs board offset per method (mean ± SD error bars) and the replayed demonstration's F_avg (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.8))
    offsets = np.array(result.offsets())
    for i, m in enumerate(result.methods):
        f = [[t.f_avg for t in result.select(m.label, o, o)] for o in offsets]
        ax.errorbar(offsets * 100 + 0.12 * (i - 2), [np.mean(v) for v in f], yerr=[sample_std(v) for v in f],
                    fmt="s--" if m.kind == "trajectory" else "o-", ms=4, capsize=3, label=m.label,
                    color=plt.cm.Blues(0.3 + 0.7 * m.kp_scale) if m.kind == "trajectory" else METHOD_COLORS[m.kind])
    ax.axhline(result.demo_f_avg[0], color="k", ls=":", lw=1, label="demonstration 0 (0 cm)")
    ax.set_xlabel("board offset [cm] (positive = higher)")
    ax.set_ylabel("F_avg [N] (pressing force)")
    ax.set_title("Experiment 2, joint space: Motion Copy of one wiping demo vs board height")
    _save(fig, ax, path)


def run_wipe_height(out: Path, **kwargs) -> CloneResult:
    """The main experiment (clone_and_replay's kwargs) under `out`: wipe_height.{md,csv,png}; returns the result."""
    out.mkdir(parents=True, exist_ok=True)
    result = clone_and_replay(**kwargs)
    (out / "wipe_height.md").write_text(wipe_height_tables(result) + "\n")
    trials_csv(out / "wipe_height.csv", [result])
    plot_wipe_height(result, out / "wipe_height.png")
    return result


def stiffness_sweep_tables(results: list[CloneResult]) -> str:
    """Markdown: per press-stiffness scale, F_avg per method and offset, and slopes over SWEEP_SLOPE_RANGE."""
    spring = BilateralGains().replay_stiffness(1.0)
    labels = [m.label for m in results[0].methods]
    lo, hi = SWEEP_SLOPE_RANGE
    slope_rows, f_rows = [], []
    for r in results:
        k_j2, k_j4 = K_PRESS[1] * r.k_press_scale, K_PRESS[3] * r.k_press_scale
        slope_rows.append([f"{r.k_press_scale:g}", f"{k_j2:.1f} ({k_j2 / spring[1]:.2f})",
                           f"{k_j4:.1f} ({k_j4 / spring[3]:.2f})", mean_std(r.demo_f_avg)]
                          + [mean_std(r.slopes(lab, lo, hi), 3) for lab in labels])
        f_rows += [[f"{r.k_press_scale:g}", lab] + [_cell(r.select(lab, o, o)) for o in r.offsets()] for lab in labels]
    return "\n\n".join([
        f"Force-height slope over {lo * 100:+g} ... {hi * 100:+g} cm [N/cm] vs the operator's press stiffness "
        "(K_PRESS x s, press depth / s; in brackets K / (J Kp / Kf), the fixed-impedance replay spring at 1 Kp: "
        f"J2 {spring[1]:.1f}, J4 {spring[3]:.1f} Nm/rad; per-trial fits, mean ± SD)\n\n"
        + markdown_table(["s", "K_press J2 [Nm/rad]", "K_press J4 [Nm/rad]", "demos' F_avg [N]"] + labels,
                         slope_rows),
        "F_avg [N] per board offset, mean ± SD over trials\n\n"
        + markdown_table(["s", "method"] + [f"{o * 100:+g} cm" for o in results[0].offsets()], f_rows),
    ])


def plot_stiffness_sweep(results: list[CloneResult], path: Path) -> None:
    """Force-height slope (mean ± SD over trials) vs the operator's press-stiffness scale, per method (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lo, hi = SWEEP_SLOPE_RANGE
    scales = np.array([r.k_press_scale for r in results])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for m in results[0].methods:
        s = [r.slopes(m.label, lo, hi) for r in results]
        ax.errorbar(scales, [v.mean() for v in s], yerr=[sample_std(v) for v in s], fmt="o-", capsize=3,
                    label=m.label, color=METHOD_COLORS.get(m.kind, "C0"))
    spring = BilateralGains().replay_stiffness(1.0)[1]
    ax.axvline(spring / K_PRESS[1], color="gray", ls=":", lw=1, label="J2: K_press = J Kp / Kf")
    ax.set_xscale("log")
    ax.set_xticks(scales, [f"{x:g}" for x in scales])
    ax.minorticks_off()
    ax.set_xlabel("operator press-stiffness scale s (K_PRESS x s, press depth / s)")
    ax.set_ylabel(f"force-height slope {lo * 100:+g}...{hi * 100:+g} cm [N/cm]")
    ax.set_title("Where EP wins: slope vs operator stiffness (joint space)")
    _save(fig, ax, path)


def run_stiffness_sweep(out: Path, scales: tuple[float, ...] = STIFFNESS_SCALES,
                        offsets: tuple[float, ...] = SWEEP_OFFSETS, **kwargs) -> list[CloneResult]:
    """The operator-stiffness sweep under `out`: stiffness_sweep.{md,csv,png} (kwargs: clone_and_replay's)."""
    out.mkdir(parents=True, exist_ok=True)
    results = [clone_and_replay(offsets=offsets, k_press_scale=s, **kwargs) for s in scales]
    (out / "stiffness_sweep.md").write_text(stiffness_sweep_tables(results) + "\n")
    trials_csv(out / "stiffness_sweep.csv", results)
    plot_stiffness_sweep(results, out / "stiffness_sweep.png")
    return results
