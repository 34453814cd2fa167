"""Physics checks of the simulated bilateral pair (short episodes; tolerances stated in each test)."""

import os
import subprocess
import sys

import numpy as np
import pytest

from lerobot_impclone.metrics.force import wipe_force
from lerobot_impclone.sim import BilateralSim, SimConfig, WipeOperator, record_demo
from lerobot_impclone.sim.kinematics import solve_ik, tool_down_rotation
from lerobot_impclone.sim.operator import K_PRESS, hand_torque
from lerobot_impclone.sim.scene import BOARD_HEIGHT, BOARD_X, CLEANER_FACE, home_pose

DEMO_S = 5.0  # s, a short wiping demo (the default plan scaled down)


@pytest.fixture(scope="module")
def demo():
    return record_demo(BilateralSim(SimConfig(), seed=0), WipeOperator(seed=0, duration=DEMO_S))


def press_pose(depth):
    """Joint angles (8,) rad putting the cleaner face depth m below the board surface, tool down, gripper closed."""
    arm = solve_ik(np.array([BOARD_X, 0.0, BOARD_HEIGHT - depth]), tool_down_rotation(0.0), home_pose()[:7],
                   tool_offset=CLEANER_FACE)
    return np.append(arm, 0.05)


def settle(mode, target, seconds=1.6, kp_scale=1.0, ep_injection="hand"):
    """Ramp the command from home to target over half the run, hold, return time-averaged states (last 0.2 s)."""
    sim = BilateralSim(SimConfig(kp_scale=kp_scale, ep_injection=ep_injection), seed=0)
    home, n, rows = home_pose(), int(seconds / 0.002), []
    zero = np.zeros(8)
    for k in range(n):
        s = min(k / (0.5 * n), 1.0)
        cmd = home + s * s * (3 - 2 * s) * (target - home)
        if mode == "trajectory":
            sim.tick_trajectory(cmd, zero, zero)
        elif mode == "ep":
            sim.tick_ep(cmd, K_PRESS)
        else:
            sim.tick_demo(hand_torque(K_PRESS, cmd, *sim.true_leader_state()))
        if k >= n - 100:
            rows.append(np.concatenate([*sim.leader_state(), *sim.follower_state(), [sim.contact_force()]]))
    a = np.mean(rows, axis=0)
    return dict(theta_l=a[:8], tau_l=a[16:24], theta_f=a[24:32], tau_f=a[40:48], force=a[48])


def test_board_offset_moves_the_board():
    for offset in (-0.1, 0.0, 0.07):
        sim = BilateralSim(SimConfig(board_offset=offset))
        assert sim.data.site("board_surface").xpos[2] == pytest.approx(BOARD_HEIGHT + offset)


def test_leader_never_touches_anything():
    sim = BilateralSim(SimConfig())
    leader = [i for i in range(sim.model.ngeom) if sim.model.geom(i).name.startswith("leader/")]
    assert leader and all(sim.model.geom_contype[i] == 0 and sim.model.geom_conaffinity[i] == 0 for i in leader)


def test_push_on_leader_moves_both_arms_the_same_way():
    sim = BilateralSim(SimConfig())
    theta0 = sim.leader_state()[0]
    tau = np.zeros(8)
    tau[0] = 0.2  # Nm on J1
    for _ in range(150):
        sim.tick_demo(tau)
    dl, df = sim.leader_state()[0] - theta0, sim.follower_state()[0] - theta0
    assert dl[0] > 0.05 and df[0] > 0.05
    assert abs(dl[0] - df[0]) < 0.01  # rad
    assert sim.leader_state()[2][0] > 0.1  # the RFOB sees the push with its sign


def test_follower_tracks_leader_in_free_motion(demo):
    reach = demo["phase"] == 0
    err = np.abs(demo["leader_theta"] - demo["follower_theta"])
    assert err[reach].max() < 0.005  # rad, during the reach (free motion)
    assert err.max() < 0.03  # rad, over the whole demo including the contact transients


def test_steady_contact_is_transparent_and_the_rfob_reads_the_operator():
    s = settle("demo", press_pose(0.06))
    tau_h = K_PRESS * (press_pose(0.06) - s["theta_l"])  # at rest, the operator's torque
    assert s["force"] > 1.0
    # tau_l + tau_f = 0 within 0.02 Nm on every joint
    np.testing.assert_allclose(s["tau_l"] + s["tau_f"], 0, atol=0.02)
    # the leader's RFOB reads the operator torque within 0.1 Nm (its model has +4 % mass, -20 % friction error)
    np.testing.assert_allclose(s["tau_l"], tau_h, atol=0.1)
    assert s["tau_f"][1] == pytest.approx(-tau_h[1], abs=0.1)  # follower feels minus the operator torque (J2)


def test_rfob_follows_the_operator_torque_after_its_lag(demo):
    tau_h = hand_torque(demo["truth_k"], demo["truth_theta_eq"], demo["leader_theta"], demo["leader_omega"])
    lag = 8  # ticks, ~1 / g_r = 16 ms
    err = demo["leader_tau"][lag:] - tau_h[:-lag]
    rms = np.sqrt(np.mean(err**2, axis=0))
    assert np.all(rms[[1, 3]] < 0.25)  # Nm on J2, J4 (inertia and friction not in the RFOB model)
    assert np.all(rms < 0.25)


def test_trajectory_replay_is_a_spring_j_kp_over_kf():
    depths = (0.01, 0.02, 0.03)
    results = [settle("trajectory", press_pose(d)) for d in depths]
    forces = [r["force"] for r in results]
    assert forces[0] > 0.5 and np.all(np.diff(forces) > 0.5)  # presses harder the deeper theta_cmd is
    dtheta = np.array([press_pose(d)[1] - r["theta_f"][1] for d, r in zip(depths, results)])
    tau = np.array([-r["tau_f"][1] for r in results])
    slope = np.polyfit(dtheta, tau, 1)[0]
    assert slope == pytest.approx(0.113 * 196, rel=0.05)  # J2: J Kp / Kf = 22.1 Nm/rad


def test_replay_spring_scales_with_kp():
    target = press_pose(0.02)
    f_half = settle("trajectory", target, kp_scale=0.5)["force"]
    f_full = settle("trajectory", target, kp_scale=1.0)["force"]
    assert 0.3 < f_half / f_full < 0.7


def test_ep_execution_is_a_spring_k_eq_around_theta_eq():
    """Default injection: tau_human_est acts where the hand did, so the pair settles as in a demonstration."""
    target = press_pose(0.06)
    s = settle("ep", target, seconds=3.0)
    assert s["force"] > 0.5
    tau_human = K_PRESS * (target - s["theta_l"])
    np.testing.assert_allclose(s["theta_l"], s["theta_f"], atol=0.003)  # no leader-follower offset
    np.testing.assert_allclose(s["tau_l"] + s["tau_f"], 0.0, atol=0.03)  # the follower presses with what the leader feels
    # which is the reconstructed hand torque, up to the RFOB's deliberately wrong gravity model (+4 % mass)
    np.testing.assert_allclose(s["tau_l"][[1, 3]], tau_human[[1, 3]], rtol=0.15)
    demo = settle("demo", target, seconds=3.0)
    assert s["force"] == pytest.approx(demo["force"], rel=0.2)  # same theta_eq, K: the demonstration's force


def test_ep_execution_reference_injection_is_a_series_spring():
    """The paper's law read literally: tau_human_est in the leader's tau_ref alone."""
    target = press_pose(0.06)
    s = settle("ep", target, ep_injection="reference")
    assert s["force"] > 0.5
    # unheld leader: tau_human_est + Kf (tau_l + tau_f) = 0 at rest, i.e. the follower presses with K_eq (theta_eq - theta_l)
    tau_human = K_PRESS * (target - s["theta_l"])
    np.testing.assert_allclose(-(s["tau_l"] + s["tau_f"]), tau_human, atol=0.03)
    # the human term enters the leader alone, so the leader leads the follower by tau_human / (J Kp): a series spring
    gains = BilateralSim(SimConfig()).gains
    np.testing.assert_allclose(s["theta_l"] - s["theta_f"], tau_human / (gains.inertia * gains.kp), atol=0.005)


def test_wiping_demo_makes_contact_with_a_plausible_force(demo):
    m = wipe_force(demo["contact_force"], phase=demo["phase"])
    assert not m.contact_lost
    assert 1.0 < m.f_avg < 10.0
    assert np.all(demo["contact_force"][demo["phase"] == 0] == 0)  # no contact while reaching
    assert set(np.unique(demo["phase"])) == {0, 1, 2}
    assert demo["time"][1] - demo["time"][0] == pytest.approx(0.002)


def test_same_seed_same_demo_other_seed_differs(demo):
    again = record_demo(BilateralSim(SimConfig(), seed=0), WipeOperator(seed=0, duration=DEMO_S))
    for key, value in demo.items():
        np.testing.assert_array_equal(value, again[key], err_msg=key)
    other = record_demo(BilateralSim(SimConfig(), seed=1), WipeOperator(seed=1, duration=DEMO_S))
    assert np.abs(other["leader_theta"] - demo["leader_theta"]).max() > 1e-3
    assert not np.allclose(other["truth_k"], demo["truth_k"])


def test_render_offscreen():
    """MuJoCo picks its GL backend at import, so render in a fresh process with MUJOCO_GL set (egl, else osmesa)."""
    code = ("from lerobot_impclone.sim import BilateralSim, SimConfig; im = BilateralSim(SimConfig()).render(64, 48); "
            "assert im.shape == (48, 64, 3) and im.dtype.name == 'uint8' and im.std() > 0")
    errors = []
    for backend in ("egl", "osmesa"):
        run = subprocess.run([sys.executable, "-c", code], env={**os.environ, "MUJOCO_GL": backend},
                             capture_output=True, text=True, timeout=120)
        if run.returncode == 0:
            return
        errors.append(f"{backend}: {run.stderr.strip().splitlines()[-1:]}")
    pytest.skip(f"no offscreen GL backend works: {errors}")


def test_task_space_hand_pulls_the_tool_toward_its_equilibrium():
    from lerobot_impclone.sim.kinematics import forward_kinematics
    from lerobot_impclone.sim.operator import task_space_hand_torque

    sim = BilateralSim(SimConfig())
    x0, _ = forward_kinematics(sim.leader_state()[0][:7], CLEANER_FACE)
    x_eq = x0 + np.array([0.0, 0.03, 0.0])
    for _ in range(400):
        sim.tick_demo(task_space_hand_torque(np.full(3, 80.0), x_eq, *sim.true_leader_state()))
    x1, _ = forward_kinematics(sim.follower_state()[0][:7], CLEANER_FACE)
    assert x1[1] - x0[1] > 0.01  # m: the follower's tool moved toward the equilibrium with the leader
