import numpy as np
import pytest

from lerobot_impclone.constants import D_EQ
from lerobot_impclone.control import (
    BilateralGains,
    DisturbanceObserver,
    LowPass,
    PseudoDifferentiator,
    ReactionForceObserver,
    four_channel,
    replay,
    tau_human_est,
)

DT = 0.002


def test_low_pass_step_response_is_first_order():
    g = 2 * np.pi * 10
    lp = LowPass(g, DT, 1)
    y = [lp.update(np.ones(1))[0] for _ in range(500)]
    assert y[-1] == pytest.approx(1.0, abs=1e-6)
    k = int(round(1 / g / DT))  # one time constant
    assert y[k - 1] == pytest.approx(1 - np.exp(-1), abs=0.03)


def test_pseudo_differentiation_of_a_ramp():
    pd = PseudoDifferentiator(2 * np.pi * 40, DT, 2)
    pd.reset(np.zeros(2))
    for k in range(1, 200):
        omega = pd.update(np.array([0.5, -2.0]) * k * DT)
    np.testing.assert_allclose(omega, [0.5, -2.0], rtol=1e-6)


def _plant_run(external, steps=1500, inertia_true=0.05, gravity=0.7):
    """One joint J_true theta'' = tau_m - gravity + external, DOB-compensated, tau_ref = 0."""
    j_nom = np.array([0.04])
    dob = DisturbanceObserver(j_nom, 2 * np.pi * 20, DT)
    rfob = ReactionForceObserver(j_nom, 2 * np.pi * 10, DT)
    pd = PseudoDifferentiator(2 * np.pi * 40, DT, 1)
    theta = omega = 0.0
    pd.reset(np.zeros(1))
    tau_m = np.zeros(1)
    for _ in range(steps):
        for _ in range(2):  # 1 ms physics
            omega += (tau_m[0] - gravity + external) / inertia_true * 0.001
            theta += omega * 0.001
        w = pd.update(np.array([theta]))
        dis = dob.update(tau_m, w)
        tau_hat = rfob.update(tau_m, w, np.array([gravity]))
        tau_m = 0.0 + dis.copy()
    return theta, tau_hat[0], dis[0]


def test_dob_cancels_gravity_and_rfob_reports_the_external_torque():
    theta0, tau0, dis0 = _plant_run(external=0.0)
    assert abs(tau0) < 1e-3 and dis0 == pytest.approx(0.7, abs=1e-3)
    _, tau1, dis1 = _plant_run(external=0.3)
    assert tau1 == pytest.approx(0.3, abs=0.01)  # RFOB: positive along the axis, like the torque applied
    assert dis1 == pytest.approx(0.4, abs=0.01)  # DOB: gravity minus the external torque


def test_four_channel_signs_and_steady_contact():
    g = BilateralGains()
    z = np.zeros(8)
    push = np.full(8, 0.5)
    ref_l, ref_f = four_channel(g, z, z, push, z, z, z)
    assert np.all(ref_l > 0) and np.all(ref_f > 0)  # a push on the leader accelerates both arms the same way
    ref_l, ref_f = four_channel(g, z, z, push, z, z, -push)
    np.testing.assert_allclose(ref_l, 0) and np.testing.assert_allclose(ref_f, 0)  # tau_l + tau_f = 0 balances
    lag = np.full(8, 0.01)
    ref_l, ref_f = four_channel(g, z, z, z, lag, z, z)
    assert np.all(ref_l > 0) and np.all(ref_f < 0)  # position error pulls the arms together


def test_replay_is_a_spring_of_stiffness_j_kp_over_kf():
    g = BilateralGains()
    z = np.zeros(8)
    for s in (0.5, 0.75, 1.0):
        dtheta = np.full(8, 0.02)
        # steady state: tau_ref_f = 0 solved for the follower's external torque
        tau_f = -(np.zeros(8) + g.replay_stiffness(s) * dtheta)
        np.testing.assert_allclose(replay(g, dtheta, z, z, z, z, tau_f, s), 0, atol=1e-12)
    np.testing.assert_allclose(g.replay_stiffness()[1], 0.113 * 196, rtol=1e-12)


def test_tau_human_est_uses_d_eq():
    theta_eq, k, theta, omega = np.ones(8), np.full(8, 2.0), np.zeros(8), np.ones(8)
    np.testing.assert_allclose(tau_human_est(theta_eq, k, theta, omega), 2.0 - np.array(D_EQ))
