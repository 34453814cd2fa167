"""The experiments' core functions on tiny settings: table structure, and the physics DESIGN.md predicts
("Physics the simulator must get right"): fixed impedance is a spring J Kp / Kf, so a trajectory replay's force
grows with board height with a slope that scales with Kp and it loses contact once the board drops far; EP
execution with the operator's own [θ_h_eq, K_h] is the operator's softer spring, which stiffens with the operator
and stops pressing once the board is past θ_h_eq."""

import numpy as np
import pytest

from lerobot_impclone.experiments.wipe_height import run_stiffness_sweep, run_wipe_height

TINY = dict(n_demos=1, duration=8.0, n_particles=200, n_trials=1, seed=0, progress=False)


@pytest.fixture(scope="module")
def wipe(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp2")
    return out, run_wipe_height(out, offsets=(-0.10, 0.0, 0.06), kp_scales=(1.0, 0.5), **TINY)


def _mean(result, label, offset):
    return np.mean([t.f_avg for t in result.select(label, offset, offset)])


def test_wipe_height_outputs(wipe):
    out, result = wipe
    assert [m.label for m in result.methods] == ["ep", "oracle", "trajectory 1 Kp", "trajectory 0.5 Kp"]
    assert len(result.trials) == 4 * 3
    md = (out / "wipe_height.md").read_text()
    assert "| offset [cm] | ep | oracle | trajectory 1 Kp | trajectory 0.5 Kp |" in md
    assert "0.83 ± 0.05" in md  # the paper's Cartesian slope beside ours
    assert len((out / "wipe_height.csv").read_text().strip().splitlines()) == 1 + 12
    assert (out / "wipe_height.png").stat().st_size > 0


def test_replays_at_the_demo_height_press_like_the_demo(wipe):
    _, result = wipe
    demo = result.demo_f_avg[0]
    assert 1.0 < demo < 10.0
    for label in ("oracle", "trajectory 1 Kp", "trajectory 0.5 Kp"):
        assert _mean(result, label, 0.0) == pytest.approx(demo, rel=0.2)


def test_trajectory_replay_is_a_stiff_spring_scaling_with_kp(wipe):
    _, result = wipe
    for label in ("trajectory 1 Kp", "trajectory 0.5 Kp"):
        assert _mean(result, label, -0.10) < _mean(result, label, 0.0) < _mean(result, label, 0.06)
        assert all(t.contact_lost for t in result.select(label, -0.10, -0.10))
    slope = {label: result.slopes(label, 0.0, 0.06).mean() for label in ("trajectory 1 Kp", "trajectory 0.5 Kp",
                                                                         "ep", "oracle")}
    assert 1.3 < slope["trajectory 1 Kp"] / slope["trajectory 0.5 Kp"] < 3.0
    assert 0 < slope["oracle"] < slope["trajectory 1 Kp"]  # K_h (8 Nm/rad on J2) < J Kp / Kf (22 Nm/rad)
    assert slope["ep"] < slope["trajectory 1 Kp"]


def test_ep_execution_stops_pressing_past_the_operators_equilibrium(wipe):
    _, result = wipe
    assert all(t.contact_lost for t in result.select("oracle", -0.10, -0.10))  # θ_h_eq ~6 cm below the board


def test_operator_stiffness_sweep(tmp_path):
    results = run_stiffness_sweep(tmp_path, scales=(0.5, 4.0), offsets=(0.0, 0.06), kp_scales=(1.0,), **TINY)
    soft, stiff = (r.slopes("oracle", 0.0, 0.06).mean() for r in results)
    assert stiff > 2 * soft > 0  # the operator's spring stiffens with K_press
    md = (tmp_path / "stiffness_sweep.md").read_text()
    assert md.count("| 0.5 |") >= 1 and md.count("| 4 |") >= 1
    assert len((tmp_path / "stiffness_sweep.csv").read_text().strip().splitlines()) == 1 + 2 * 2 * 3
    assert (tmp_path / "stiffness_sweep.png").stat().st_size > 0


@pytest.fixture(scope="module")
def estimation(tmp_path_factory):
    from lerobot_impclone.experiments.estimation import run_estimation

    out = tmp_path_factory.mktemp("exp1")
    return out, run_estimation(out, n_demos=1, duration=8.0, n_particles=200, n_seeds=1, seed=0, progress=False)


def test_estimation_table_pf_reconstructs_the_torque(estimation):
    _, r = estimation
    assert r.table_pf.nrmse.shape == (8,) and np.all(np.isfinite(r.table_pf.nrmse))
    assert r.table_pf.nrmse_arm < 0.3
    assert np.all((r.table_pf.ess > 0) & (r.table_pf.ess <= 200))
    assert np.all(r.table_pf.mean_k > 0) and np.all(r.truth_k > 0)


def test_estimation_excessive_pull_back_degrades_the_reconstruction(estimation):
    from lerobot_impclone.experiments.estimation import BETAS, GAMMAS, band, k_ratio

    _, r = estimation
    assert len(r.grid) == 49
    best = min(c.run.nrmse_arm for c in r.grid)
    strongest = next(c for c in r.grid if c.gamma == GAMMAS[-1] and c.beta == BETAS[0])
    assert strongest.run.nrmse_arm > 1.5 * best  # θ_eq pulled onto θ cannot explain the torque
    inband = band(r.grid)
    assert 1 <= len(inband) <= 49 and min(c.run.nrmse_arm for c in inband) == best
    assert np.all(k_ratio(inband) <= k_ratio(r.grid)) and np.all(k_ratio(r.grid) >= 1)


def test_estimation_outputs(estimation):
    from lerobot_impclone.experiments.estimation import SENSITIVITY

    out, r = estimation
    assert set(r.sensitivity) == set(SENSITIVITY) and all(len(v) == 1 for v in r.sensitivity.values())
    md = (out / "estimation.md").read_text()
    assert "| torque NRMSE, Table pf (range-normalised) | 0.071 |" in md and "| γ \\ β |" in md
    assert len((out / "estimation.csv").read_text().strip().splitlines()) == 1 + 49
    for png in ("estimation_grid.png", "estimation_recovery.png"):
        assert (out / png).stat().st_size > 0
