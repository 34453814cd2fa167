"""Experiment 1: validity of the EP parameter estimation, on simulated wiping demonstrations with a known operator.

The paper ran this on its pick-and-place demonstrations; we have the wiping operator, whose K_h and θ_h_eq are known,
so next to the paper's checks (torque reconstruction, sensitivity, γ-β sweep, ESS) every estimate is also scored
against the truth, which the paper could not do.

1. Table pf (`PFConfig()`): torque-reconstruction NRMSE per joint over whole episodes (range-normalised, the project's
   convention; std-normalised beside), ESS, and the estimate against the operator's truth over the wiping phase
   (`recovery.recovery_table`).
2. Sensitivity: N_p, σ_K and the initial values (K_init range, θ_eq init std) varied one at a time around Table pf,
   each with `n_seeds` seeds. Per joint, the spread of the estimated mean K_eq (over the wiping phase of every demo)
   across all these runs: coefficient of variation (std / mean) and relative range ((max - min) / mean). The paper
   reports a "spread" of 14 % (J3) to 40 % (J7) without defining it.
3. γ-β sweep: 7 x 7 log-spaced settings over γ ∈ [0.002, 0.1], β ∈ [0.2, 50], each averaged over `n_seeds` seeds:
   NRMSE, mean K_eq per joint, its max/min ratio over the grid for J1, J3, J7, the same over the settings whose
   NRMSE is within 5 % of the best, and the K and θ_eq errors against the truth.

The headline NRMSE is the mean over the arm joints J1-J7 (the paper's joints); the gripper, which squeezes the
cleaner's handle with a nearly constant torque, has a small torque range that inflates its range-normalised value,
and the mean over all eight is reported beside it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from lerobot_impclone.constants import JOINTS
from lerobot_impclone.ep import PFConfig, estimate_ep, nrmse, reconstruct_torque
from lerobot_impclone.experiments.demos import record_wipe_demos, stack
from lerobot_impclone.experiments.report import markdown_table, write_csv
from lerobot_impclone.metrics.force import WIPE_PHASE
from lerobot_impclone.recovery import plot_recovery, recovery_table

ARM = slice(0, 7)  # J1..J7
GAMMAS = np.geomspace(0.002, 0.1, 7)
BETAS = np.geomspace(0.2, 50.0, 7)
BAND = 0.05  # settings within 5 % of the best NRMSE
RATIO_JOINTS = (0, 2, 6)  # J1, J3, J7: the paper's max/min ratios
SENSITIVITY = {  # one-at-a-time variations around Table pf (label -> PFConfig overrides)
    "Table pf": {},
    "N_p 250": {"n_particles": 250},
    "N_p 500": {"n_particles": 500},
    "N_p 2000": {"n_particles": 2000},
    "σ_K 0.01": {"sigma_k": 0.01},
    "σ_K 0.04": {"sigma_k": 0.04},
    "K_init 0.01-1": {"k_init_low": 0.01, "k_init_high": 1.0},
    "K_init 1-100": {"k_init_low": 1.0, "k_init_high": 100.0},
    "θ_eq init std 0.2 rad": {"theta_eq_init_std": 0.2},
}
PAPER = {"nrmse": "0.071", "ess": "526-959", "spread": "14 % (J3) - 40 % (J7)", "best": "0.071",
         "pullback": "0.275", "ratio": "4.5 (J1) - 5.9 (J7)", "band_ratio": "≤ 1.6"}


@dataclass(frozen=True)
class Demos:
    """The estimator's inputs and the truth: theta (E, T, 8) rad and tau (E, T, 8) Nm of the leader, the operator's
    k (E, T, 8) Nm/rad and theta_eq (E, T, 8) rad, and wipe (E, T) bool, the wiping phase."""

    theta: np.ndarray
    tau: np.ndarray
    k: np.ndarray
    theta_eq: np.ndarray
    wipe: np.ndarray

    @classmethod
    def record(cls, n_demos: int, duration: float, seed: int, progress: bool = True) -> "Demos":
        demos = record_wipe_demos(n_demos, seed=seed, duration=duration, progress=progress)
        return cls(stack(demos, "leader_theta"), stack(demos, "leader_tau"), stack(demos, "truth_k"),
                   stack(demos, "truth_theta_eq"), stack(demos, "phase") == WIPE_PHASE)


@dataclass(frozen=True)
class Run:
    """One estimator run scored: nrmse and nrmse_std (8,) per joint over whole episodes; mean_k (8,) Nm/rad over the
    wiping phase; ess (E, 8) mean ESS per episode and joint; k_rel_err (median over joints of the median relative K
    error) and theta_eq_rmse rad (mean over joints), over the wiping phase."""

    nrmse: np.ndarray
    nrmse_std: np.ndarray
    mean_k: np.ndarray
    ess: np.ndarray
    k_rel_err: float
    theta_eq_rmse: float

    @property
    def nrmse_arm(self) -> float:
        return float(self.nrmse[ARM].mean())


def mean_runs(runs: list[Run]) -> Run:
    """The seed average of several runs of one setting (every field averaged)."""
    return Run(*(np.mean([getattr(r, f) for r in runs], axis=0) for f in Run.__dataclass_fields__))


def score(demos: Demos, est) -> tuple[Run, list[str]]:
    """Score an EPEstimate of every demo: the Run and recovery_table's per-joint lines (wiping phase)."""
    rec = reconstruct_torque(est.k_eq, est.theta_eq, demos.theta)
    per_joint = [[nrmse(rec[..., d], demos.tau[..., d], axis=1, normalise=n) for d in range(len(JOINTS))]
                 for n in ("range", "std")]
    lines, summary = recovery_table(est.k_eq, est.theta_eq, demos.k, demos.theta_eq, demos.theta, demos.tau,
                                    demos.wipe)
    run = Run(np.array(per_joint[0]), np.array(per_joint[1]), est.k_eq[demos.wipe].mean(axis=0),
              est.ess.mean(axis=1), summary["k_rel_err"], summary["theta_eq_rmse"])
    return run, lines


def evaluate(demos: Demos, config: PFConfig, seed: int) -> Run:
    """Run the filter over every demo and score it."""
    return score(demos, estimate_ep(demos.theta, demos.tau, config=config, seed=seed))[0]


@dataclass(frozen=True)
class GridCell:
    """One γ-β setting, seed-averaged."""

    gamma: float
    beta: float
    run: Run


def gamma_beta_sweep(demos: Demos, n_particles: int, seeds: list[int], progress: bool = True) -> list[GridCell]:
    """Every (γ, β) of GAMMAS x BETAS with the other settings from Table pf, averaged over seeds."""
    base = PFConfig(n_particles=n_particles)
    cells = []
    for gamma in tqdm(GAMMAS, desc="γ-β sweep (rows of γ)", disable=not progress):
        for beta in BETAS:
            config = replace(base, gamma=float(gamma), beta=float(beta))
            cells.append(GridCell(float(gamma), float(beta), mean_runs([evaluate(demos, config, s) for s in seeds])))
    return cells


def sensitivity(demos: Demos, seeds: list[int], progress: bool = True) -> dict[str, list[Run]]:
    """SENSITIVITY's settings, each run with every seed."""
    jobs = [(label, s) for label in SENSITIVITY for s in seeds]
    runs: dict[str, list[Run]] = {label: [] for label in SENSITIVITY}
    for label, s in tqdm(jobs, desc="sensitivity runs", disable=not progress):
        runs[label].append(evaluate(demos, PFConfig(**SENSITIVITY[label]), s))
    return runs


def spread(runs: dict[str, list[Run]]) -> tuple[np.ndarray, np.ndarray]:
    """Per joint (8,): coefficient of variation and relative range of mean K_eq over all sensitivity runs."""
    k = np.array([r.mean_k for rs in runs.values() for r in rs])
    return k.std(axis=0) / k.mean(axis=0), np.ptp(k, axis=0) / k.mean(axis=0)


def band(cells: list[GridCell]) -> list[GridCell]:
    """The settings whose NRMSE (J1-J7) lies within BAND of the best."""
    best = min(c.run.nrmse_arm for c in cells)
    return [c for c in cells if c.run.nrmse_arm <= (1 + BAND) * best]


def k_ratio(cells: list[GridCell]) -> np.ndarray:
    """Per joint (8,): max / min of the seed-averaged mean K_eq over the given settings."""
    k = np.array([c.run.mean_k for c in cells])
    return k.max(axis=0) / k.min(axis=0)


@dataclass(frozen=True)
class EstimationResult:
    """Everything Experiment 1 measured; truth_k (8,) is the operator's mean K_h over the wiping phase."""

    table_pf: Run
    recovery_lines: list[str]
    truth_k: np.ndarray
    sensitivity: dict[str, list[Run]]
    grid: list[GridCell]


def _pct(x: float) -> str:
    return f"{100 * x:.0f} %"


def _ratio_text(ratio: np.ndarray) -> str:
    return ", ".join(f"{JOINTS[d].upper()} {ratio[d]:.1f}" for d in RATIO_JOINTS)


def estimation_tables(r: EstimationResult) -> str:
    """The Markdown of Experiment 1: the summary beside the paper, then the per-joint and grid tables."""
    tp, cells = r.table_pf, r.grid
    cv, rel_range = spread(r.sensitivity)
    inband = band(cells)
    best = min(cells, key=lambda c: c.run.nrmse_arm)
    strongest = next(c for c in cells if c.gamma == GAMMAS[-1] and c.beta == BETAS[0])
    worst = max(cells, key=lambda c: c.run.nrmse_arm)
    best_k = min(cells, key=lambda c: c.run.k_rel_err)
    ess_ep = tp.ess.mean(axis=1)
    arm_cv = cv[ARM]
    summary = [
        ["torque NRMSE, Table pf (range-normalised)", PAPER["nrmse"],
         f"{tp.nrmse_arm:.3f} (J1-J7), {tp.nrmse.mean():.3f} (all 8); std-normalised {tp.nrmse_std[ARM].mean():.3f}"],
        ["effective particles (mean ESS per trial)", PAPER["ess"],
         f"{ess_ep.min():.0f}-{ess_ep.max():.0f} (per trial and joint: {tp.ess.min():.0f}-{tp.ess.max():.0f})"],
        ["sensitivity spread of mean K_eq (N_p, σ_K, init, seeds)", PAPER["spread"],
         f"CV {_pct(arm_cv.min())} ({JOINTS[int(arm_cv.argmin())].upper()}) - {_pct(arm_cv.max())} "
         f"({JOINTS[int(arm_cv.argmax())].upper()}); J3 {_pct(cv[2])}, J7 {_pct(cv[6])}; relative range "
         f"{_pct(rel_range[ARM].min())} - {_pct(rel_range[ARM].max())}"],
        ["γ-β grid: best NRMSE", PAPER["best"], f"{best.run.nrmse_arm:.3f} at γ {best.gamma:.3g}, β {best.beta:.3g}"],
        ["γ-β grid: excessive pull-back NRMSE", PAPER["pullback"],
         f"{strongest.run.nrmse_arm:.3f} at the strongest (γ 0.1, β 0.2); worst {worst.run.nrmse_arm:.3f} at "
         f"γ {worst.gamma:.3g}, β {worst.beta:.3g}"],
        ["γ-β grid: max/min mean K_eq, all 49", PAPER["ratio"], _ratio_text(k_ratio(cells))],
        [f"γ-β grid: max/min mean K_eq, {len(inband)} settings within 5 % of best NRMSE", PAPER["band_ratio"],
         _ratio_text(k_ratio(inband))],
        ["Table pf inside the 5 % band", "yes",
         f"{'yes' if tp.nrmse_arm <= (1 + BAND) * best.run.nrmse_arm else 'no'} "
         f"(NRMSE {tp.nrmse_arm:.3f} vs band edge {(1 + BAND) * best.run.nrmse_arm:.3f})"],
        ["K error vs the operator's truth (median rel.), not in the paper", "—",
         f"Table pf {tp.k_rel_err:.2f}; at best NRMSE {best.run.k_rel_err:.2f}; best in grid "
         f"{best_k.run.k_rel_err:.2f} (γ {best_k.gamma:.3g}, β {best_k.beta:.3g}, NRMSE {best_k.run.nrmse_arm:.3f})"],
        ["θ_eq RMSE vs the truth [rad], not in the paper", "—",
         f"Table pf {tp.theta_eq_rmse:.3f}; at best NRMSE {best.run.theta_eq_rmse:.3f}"],
    ]
    joints = [[j, f"{tp.nrmse[d]:.3f}", f"{tp.nrmse_std[d]:.3f}", f"{tp.mean_k[d]:.2f}", f"{r.truth_k[d]:.2f}",
               f"{tp.mean_k[d] / r.truth_k[d]:.2f}", _pct(cv[d]), _pct(rel_range[d])] for d, j in enumerate(JOINTS)]
    grid = [[f"{g:.3g}"] + [f"{c.run.nrmse_arm:.3f}" for c in cells if c.gamma == g] for g in GAMMAS]
    return "\n\n".join([
        "Beside the paper (ours: simulated wiping demos, the paper: real pick-and-place demos)\n\n"
        + markdown_table(["quantity", "paper", "ours"], summary),
        "Per joint, Table pf (NRMSE over whole episodes; mean K over the wiping phase of every demo; spread over the "
        "sensitivity runs)\n\n"
        + markdown_table(["joint", "NRMSE (range)", "NRMSE (std)", "mean K_eq [Nm/rad]", "truth mean K_h [Nm/rad]",
                          "est / truth", "spread CV", "spread rel. range"], joints),
        "Table pf against the operator's truth, wiping phase (recovery_table)\n\n```\n"
        + "\n".join(r.recovery_lines) + "\n```",
        "NRMSE (J1-J7) over the γ-β grid, seed-averaged (rows γ, columns β)\n\n"
        + markdown_table(["γ \\ β"] + [f"{b:.3g}" for b in BETAS], grid),
    ])


def grid_csv(path: Path, cells: list[GridCell]) -> None:
    """One row per γ-β setting: NRMSE, errors vs truth, mean ESS and mean K_eq per joint."""
    write_csv(path, ["gamma", "beta", "nrmse_arm", "nrmse_all", "k_rel_err", "theta_eq_rmse_rad", "ess_mean"]
              + [f"{j}.mean_k_eq" for j in JOINTS],
              [[f"{c.gamma:.5g}", f"{c.beta:.5g}", f"{c.run.nrmse_arm:.5f}", f"{c.run.nrmse.mean():.5f}",
                f"{c.run.k_rel_err:.4f}", f"{c.run.theta_eq_rmse:.5f}", f"{c.run.ess.mean():.1f}"]
               + [f"{k:.4f}" for k in c.run.mean_k] for c in cells])


def plot_grid(cells: list[GridCell], table_pf: Run, path: Path) -> None:
    """Heat maps over γ-β of the NRMSE (J1-J7) and of the K error vs truth; the 5 % band outlined (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shape = (len(GAMMAS), len(BETAS))
    nrmse_grid = np.array([c.run.nrmse_arm for c in cells]).reshape(shape)
    panels = [("torque NRMSE (J1-J7)", nrmse_grid, "{:.3f}"),
              ("K_eq median rel. error vs truth", np.array([c.run.k_rel_err for c in cells]).reshape(shape), "{:.2f}")]
    in_band = nrmse_grid <= (1 + BAND) * nrmse_grid.min()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, (title, grid, fmt) in zip(axes, panels):
        im = ax.imshow(grid, origin="lower", cmap="viridis", aspect="auto")
        for i in range(shape[0]):
            for j in range(shape[1]):
                ax.text(j, i, fmt.format(grid[i, j]), ha="center", va="center", fontsize=7,
                        color="w" if grid[i, j] < np.median(grid) else "k")
                if in_band[i, j]:
                    ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, ec="r", lw=1.5))
        # Table pf (γ 0.02, β 5) in grid coordinates (the grid is log-spaced)
        ax.plot(np.interp(np.log(5.0), np.log(BETAS), np.arange(len(BETAS))),
                np.interp(np.log(0.02), np.log(GAMMAS), np.arange(len(GAMMAS))), "r*", ms=12)
        ax.set_xticks(range(len(BETAS)), [f"{b:.3g}" for b in BETAS])
        ax.set_yticks(range(len(GAMMAS)), [f"{g:.3g}" for g in GAMMAS])
        ax.set_xlabel("β [rad/Nm]")
        ax.set_ylabel("γ")
        ax.set_title(title)
        fig.colorbar(im, ax=ax)
    fig.suptitle(f"γ-β sweep, seed-averaged (red boxes: NRMSE within 5 % of the best; star: Table pf, NRMSE "
                 f"{table_pf.nrmse_arm:.3f})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def run_estimation(out: Path, n_demos: int = 10, duration: float = 15.0, n_particles: int = 1000, n_seeds: int = 3,
                   seed: int = 0, progress: bool = True) -> EstimationResult:
    """Parts 1-3 of the module docstring under `out`: estimation.{md,csv}, estimation_grid.png,
    estimation_recovery.png (Table pf, demo 0 vs the truth). Sensitivity varies N_p around PFConfig()'s 1000
    whatever n_particles is; n_particles sets the γ-β sweep's and part 1's."""
    out.mkdir(parents=True, exist_ok=True)
    demos = Demos.record(n_demos, duration, seed, progress)
    seeds = list(range(n_seeds))
    est = estimate_ep(demos.theta, demos.tau, config=PFConfig(n_particles=n_particles), seed=seed)
    table_pf, lines = score(demos, est)
    plot_recovery(est.k_eq, est.theta_eq, demos.k, demos.theta_eq, demos.theta, out / "estimation_recovery.png",
                  title="Experiment 1: Table-pf estimate of wiping demo 0 vs the operator's truth")
    result = EstimationResult(table_pf, lines, demos.k[demos.wipe].mean(axis=0), sensitivity(demos, seeds, progress),
                              gamma_beta_sweep(demos, n_particles, seeds, progress))
    (out / "estimation.md").write_text(estimation_tables(result) + "\n")
    grid_csv(out / "estimation.csv", result.grid)
    plot_grid(result.grid, table_pf, out / "estimation_grid.png")
    return result
