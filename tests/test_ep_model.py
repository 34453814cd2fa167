"""EP model, NRMSE, PFConfig and the synthetic generator, against hand-computed values."""

import dataclasses
import json

import numpy as np
import pytest

from lerobot_impclone.ep import PFConfig, nrmse, reconstruct_torque
from lerobot_impclone.ep.synthetic import make_synthetic_episodes


def test_reconstruct_torque_known_values_and_broadcast():
    k = np.array([[2.0, 0.5]])  # (1, D)
    theta_eq = np.array([[0.3, -0.1]])
    theta = np.array([[0.1, 0.1], [0.3, -0.3]])  # (T=2, D=2)
    expected = np.array([[0.4, -0.1], [0.0, 0.1]])
    np.testing.assert_allclose(reconstruct_torque(k, theta_eq, theta), expected)


def test_nrmse_range_and_std_by_hand():
    meas = np.array([[0.0, 1.0], [2.0, 1.0], [4.0, 4.0]])  # (T=3, D=2): ranges 4 and 3
    rec = meas + np.array([[1.0, 0.0], [-1.0, 0.0], [1.0, 3.0]])
    rmse = np.array([1.0, np.sqrt(3.0)])  # sqrt(3/3), sqrt(9/3)
    assert nrmse(rec, meas) == pytest.approx(np.mean(rmse / np.array([4.0, 3.0])))
    assert nrmse(rec, meas, normalise="std") == pytest.approx(np.mean(rmse / meas.std(axis=0)))
    assert nrmse(meas, meas) == 0.0


def test_nrmse_batch_is_mean_over_episode_joints():
    rng = np.random.default_rng(0)
    meas, rec = rng.normal(size=(2, 50, 3)), rng.normal(size=(2, 50, 3))
    per_episode = [nrmse(rec[e], meas[e]) for e in range(2)]
    assert nrmse(rec, meas) == pytest.approx(np.mean(per_episode))


def test_nrmse_rejects_bad_input():
    with pytest.raises(ValueError, match="shape"):
        nrmse(np.zeros((3, 2)), np.zeros((3, 1)))
    with pytest.raises(ValueError, match="normalise"):
        nrmse(np.zeros(3), np.arange(3.0), axis=0, normalise="max")


def test_pfconfig_defaults_are_table_pf():
    c = PFConfig()
    assert (c.n_particles, c.dt, c.sigma_theta, c.sigma_k, c.sigma) == (1000, 0.002, 0.005, 0.02, 0.1)
    assert (c.gamma, c.beta, c.likelihood_threshold, c.resample_interval, c.k_min) == (0.02, 5.0, 0.8, 10, 0.01)
    assert (c.resampling, c.truncation) == ("systematic", "likelihood")


def test_pfconfig_dict_round_trip_through_json():
    c = PFConfig(n_particles=64, resampling="residual", truncation="ess")
    d = json.loads(json.dumps(dataclasses.asdict(c)))
    assert PFConfig.from_dict(d) == c
    assert c.to_dict() == dataclasses.asdict(c)
    with pytest.raises(ValueError, match="unknown PFConfig keys"):
        PFConfig.from_dict({**d, "n_partikles": 3})


@pytest.mark.parametrize(
    "kwargs, field",
    [({"sigma": 0.0}, "sigma"), ({"sigma_k": -1.0}, "sigma_k"), ({"n_particles": 0}, "n_particles"),
     ({"n_particles": 10.5}, "n_particles"), ({"resample_interval": 0}, "resample_interval"),
     ({"likelihood_threshold": 1.5}, "likelihood_threshold"), ({"resampling": "stratifed"}, "resampling"),
     ({"truncation": "best"}, "truncation"), ({"k_init_low": 5.0, "k_init_high": 1.0}, "k_init_high"),
     ({"gamma": -0.1}, "gamma")],
)
def test_pfconfig_validation_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        PFConfig(**kwargs)


def test_synthetic_torque_is_the_ep_model_when_noise_free():
    s = make_synthetic_episodes(n_episodes=2, n_steps=300, n_dof=3, seed=1, operator_damping=0.0,
                                theta_noise=0.0, tau_noise=0.0, omega_noise=0.0)
    assert s.theta.shape == s.tau.shape == s.k_true.shape == s.theta_eq_true.shape == s.omega.shape == (2, 300, 3)
    np.testing.assert_allclose(s.tau, s.k_true * (s.theta_eq_true - s.theta), atol=1e-12)
    assert s.k_true.min() >= 0.1 and s.k_true.max() <= 10.0


def test_synthetic_wall_holds_contact_and_is_seeded():
    a = make_synthetic_episodes(n_episodes=1, n_steps=1500, n_dof=3, seed=2, wall_dofs=(1,))
    b = make_synthetic_episodes(n_episodes=1, n_steps=1500, n_dof=3, seed=2, wall_dofs=(1,))
    np.testing.assert_array_equal(a.theta, b.theta)
    assert a.in_contact[..., 1].any() and not a.in_contact[..., [0, 2]].any()
    # In contact the stiff wall stops the joint short of theta_eq, so the operator pushes (tau > 0) and theta < theta_eq.
    c = a.in_contact[0, :, 1]
    assert np.mean(a.tau[0, c, 1] > 0) > 0.95
    with pytest.raises(ValueError, match="wall_dofs"):
        make_synthetic_episodes(n_dof=3, wall_dofs=(3,))


def test_estimator_modules_import_only_numpy_numba_and_stdlib():
    """The EP estimator and DTW metric must stay usable without torch, LeRobot or gymnasium.

    The task-space signals use the analytic kinematics, itself checked here to import NumPy only.
    """
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "lerobot_impclone"
    allowed = {"numpy", "numba", "dtaidistance", "dataclasses", "statistics", "time", "math"}
    internal = {"lerobot_impclone.sim.kinematics"}
    files = sorted((root / "ep").glob("*.py")) + [root / "metrics" / "__init__.py", root / "metrics" / "dtw.py",
                                                   root / "sim" / "kinematics.py"]
    for path in files:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            else:
                continue
            assert {n.split(".")[0] for n in names if n not in internal} <= allowed, (path.name, names)
