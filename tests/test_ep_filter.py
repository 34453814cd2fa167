"""The batched EP particle filter: accuracy against synthetic truth, determinism, batching, validation, parts."""

import numpy as np
import pytest

from lerobot_impclone.ep import EPInputError, PFConfig, estimate_ep, nrmse, reconstruct_torque
from lerobot_impclone.ep import resampling, rng, vmath
from lerobot_impclone.ep.synthetic import make_synthetic_episodes

SMALL = PFConfig(n_particles=200)
WARMUP = 500  # steps (1 s) before scoring, while the filter leaves its prior


@pytest.fixture(scope="module")
def identifiable():
    """3 s of two episodes x 3 DOF, no wall, a strong reflected disturbance moving theta against theta_eq."""
    return make_synthetic_episodes(n_episodes=2, n_steps=1500, n_dof=3, seed=0, wall_dofs=(), disturbance=1.0)


@pytest.fixture(scope="module")
def estimate(identifiable):
    return estimate_ep(identifiable.theta, identifiable.tau, SMALL, seed=0)


def test_recovers_k_and_theta_eq(identifiable, estimate):
    s, r, sl = identifiable, estimate, slice(WARMUP, None)
    k_err = np.median(np.abs(r.k_eq[:, sl] - s.k_true[:, sl]) / s.k_true[:, sl])
    k_err_constant = np.median(np.abs(1.0 - s.k_true[:, sl]) / s.k_true[:, sl])  # guessing K = 1 Nm/rad
    assert k_err < 0.35 and k_err < 0.5 * k_err_constant
    eq_err = np.median(np.abs(r.theta_eq[:, sl] - s.theta_eq_true[:, sl]))
    eq_err_theta = np.median(np.abs(s.theta[:, sl] - s.theta_eq_true[:, sl]))  # guessing theta_eq = theta
    assert eq_err < 0.4 * eq_err_theta
    # The truth lies within 3 posterior stds most of the time.
    assert np.mean(np.abs(r.k_eq[:, sl] - s.k_true[:, sl]) < 3 * r.k_std[:, sl]) > 0.6


def test_torque_reconstruction_well_under_paper_nrmse(identifiable, estimate):
    tau_rec = reconstruct_torque(estimate.k_eq, estimate.theta_eq, identifiable.theta)
    assert nrmse(tau_rec, identifiable.tau) < 0.05  # the paper reports 0.071 on real data


def test_output_shapes_and_ess_range(identifiable, estimate):
    for a in (estimate.k_eq, estimate.theta_eq, estimate.k_std, estimate.theta_eq_std, estimate.ess):
        assert a.shape == identifiable.theta.shape and np.all(np.isfinite(a))
    assert estimate.k_eq.min() >= SMALL.k_min and estimate.k_std.min() >= 0
    assert estimate.ess.min() >= 1 - 1e-6 and estimate.ess.max() <= SMALL.n_particles * (1 + 1e-6)


def test_same_seed_same_output_other_seed_differs(identifiable, estimate):
    again = estimate_ep(identifiable.theta, identifiable.tau, SMALL, seed=0)
    np.testing.assert_array_equal(again.k_eq, estimate.k_eq)
    np.testing.assert_array_equal(again.ess, estimate.ess)
    other = estimate_ep(identifiable.theta, identifiable.tau, SMALL, seed=1)
    assert not np.array_equal(other.k_eq, estimate.k_eq)


def test_batch_equals_episodes_one_by_one(identifiable, estimate):
    for e in range(identifiable.theta.shape[0]):
        single = estimate_ep(identifiable.theta[e], identifiable.tau[e], SMALL, seed=0, first_episode_index=e)
        assert single.k_eq.shape == identifiable.theta[e].shape
        for name in ("k_eq", "theta_eq", "k_std", "theta_eq_std", "ess"):
            np.testing.assert_array_equal(getattr(single, name), getattr(estimate, name)[e])


def test_list_of_unequal_episodes(identifiable):
    theta = [identifiable.theta[0, :1200], identifiable.theta[1, :700]]
    tau = [identifiable.tau[0, :1200], identifiable.tau[1, :700]]
    out = estimate_ep(theta, tau, SMALL, seed=3)
    assert isinstance(out.k_eq, list) and [a.shape for a in out.ess] == [(1200, 3), (700, 3)]
    second = estimate_ep(theta[1], tau[1], SMALL, seed=3, first_episode_index=1)
    np.testing.assert_array_equal(out.theta_eq[1], second.theta_eq)


def test_all_schemes_and_truncations_track_the_torque(identifiable):
    th, tq = identifiable.theta[:1, :800], identifiable.tau[:1, :800]
    for scheme in ("systematic", "stratified", "multinomial", "residual"):
        for mode in ("likelihood", "relative", "ess", "none"):
            r = estimate_ep(th, tq, PFConfig(n_particles=100, resampling=scheme, truncation=mode))
            assert nrmse(reconstruct_torque(r.k_eq, r.theta_eq, th), tq) < 0.08, (scheme, mode)


def test_likelihood_truncation_lowers_ess_at_resampling_steps(identifiable):
    th, tq = identifiable.theta, identifiable.tau
    # A strict threshold (keep |residual| < 0.014 Nm) must visibly cut the particles at resampling steps only.
    cut = estimate_ep(th, tq, PFConfig(n_particles=200, truncation="likelihood", likelihood_threshold=0.99)).ess
    plain = estimate_ep(th, tq, PFConfig(n_particles=200, truncation="none")).ess
    steps = slice(9, None, 10)  # the resampling steps, (t + 1) % 10 == 0
    assert cut[:, steps].mean() < 0.7 * plain[:, steps].mean()
    assert cut[:, steps].mean() < 0.7 * cut[:, 8::10].mean()  # the step before each resampling


@pytest.mark.parametrize(
    "theta, tau, message",
    [
        (np.zeros(50), np.zeros(50), "ndim=1"),
        (np.zeros((50, 2)), np.zeros((50, 3)), r"shape \(50, 2\) != tau shape \(50, 3\)"),
        (np.zeros((2, 5, 2)), np.zeros((2, 5, 2)), "episode 0: 5 frames, shorter than resample_interval=10"),
        ([np.zeros((50, 2)), np.zeros((40, 3))], [np.zeros((50, 2)), np.zeros((40, 3))], "episode 1: 3 DOFs"),
        ([np.zeros((50, 2))], np.zeros((50, 2)), "both be lists"),
    ],
)
def test_input_validation(theta, tau, message):
    with pytest.raises(EPInputError, match=message):
        estimate_ep(theta, tau, SMALL)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_input_names_episode_frame_dof(bad):
    theta, tau = np.zeros((3, 40, 4)), np.zeros((3, 40, 4))
    tau[1, 17, 2] = bad
    with pytest.raises(EPInputError, match="episode 1: tau is not finite at frame 17, DOF 2"):
        estimate_ep(theta, tau, SMALL)
    assert issubclass(EPInputError, ValueError)


def test_normals_have_gaussian_moments_and_fresh_draws():
    n = 200_000
    z1, z2, nxt, scratch = (np.empty(n, np.float32) for _ in range(4))
    rng.fill_normals(rng.stream_key(0, 0, 0, rng.PROPAGATE), 0, z1, z2, scratch)
    z = np.concatenate([z1, z2]).astype(np.float64)
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1) < 0.01
    assert abs(np.mean(z**4) - 3) < 0.08 and abs(np.mean(np.abs(z) > 1.96) - 0.05) < 0.003
    assert abs(np.corrcoef(z1, z2)[0, 1]) < 0.01
    rng.fill_normals(rng.stream_key(0, 0, 0, rng.PROPAGATE), n, nxt, z2, scratch)
    assert abs(np.corrcoef(z1, nxt)[0, 1]) < 0.01 and not np.array_equal(z1, nxt)


def test_vmath_matches_numpy():
    x = np.geomspace(1e-7, 1.0, 10_001).astype(np.float32)
    y = x.copy()
    vmath.log_inplace(y, np.empty_like(y))
    np.testing.assert_allclose(y, np.log(x.astype(np.float64)), rtol=0, atol=3e-6)
    x = np.linspace(-80.0, 5.0, 10_001).astype(np.float32)
    y = x.copy()
    vmath.exp_inplace(y, np.empty(x.size, np.int32))
    np.testing.assert_allclose(y, np.exp(x.astype(np.float64)), rtol=3e-6)
    for u in np.linspace(0.0, 0.999, 37, dtype=np.float32):
        s, c = vmath.sincos_turns(u)
        assert abs(s - np.sin(2 * np.pi * float(u))) < 2e-6 and abs(c - np.cos(2 * np.pi * float(u))) < 2e-6


@pytest.mark.parametrize("scheme", ["systematic", "stratified", "multinomial", "residual"])
def test_resampling_counts_follow_weights(scheme):
    w = np.array([0.5, 0.0, 0.3, 0.15, 0.05])
    code = resampling.SCHEME_CODES[scheme]
    out = np.empty(w.size * 200, np.int64)
    wide = np.repeat(w, 200) / 200  # 1000 particles, 200 copies of each weight
    counts = np.zeros(w.size)
    for trial in range(40):
        resampling.resample(wide, code, np.uint64(trial + 1), 0, out)
        counts += np.bincount(out // 200, minlength=w.size)
        copies = np.bincount(out, minlength=wide.size)
        if scheme == "systematic":  # each particle gets floor(N w) or ceil(N w) copies
            assert np.all(np.abs(copies - wide.size * wide) < 1 + 1e-9)
        if scheme == "residual":  # at least floor(N w) copies
            assert np.all(copies >= np.floor(wide.size * wide + 1e-9))
    assert counts[1] == 0
    np.testing.assert_allclose(counts / counts.sum(), w, atol=0.01)
