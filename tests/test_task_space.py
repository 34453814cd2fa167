"""The task-space variant: (x, F) signals, the PF preset, task-space annotation, EP execution and the Cartesian
wiping operator, and the loop closing in task space (demo -> task-space EP dataset -> EP vs trajectory replays)."""

import dataclasses

import numpy as np
import pytest

from lerobot_impclone.constants import ACTION, EP_THETA_EQ_STD
from lerobot_impclone.datasets.annotate import AnnotationError, SignalSpec, annotate_dataset, load_annotation_meta
from lerobot_impclone.datasets.cli import main as cli_main
from lerobot_impclone.datasets.demos import write_demo_dataset
from lerobot_impclone.demo import synthetic_demos
from lerobot_impclone.ep import PFConfig, estimate_ep
from lerobot_impclone.ep.config import TASK_SPACE_LEVER_ARM
from lerobot_impclone.ep.task_space import TASK_EP_ACTION_NAMES, task_space_signals
from lerobot_impclone.sim import BilateralSim, SimConfig, record_demo
from lerobot_impclone.sim.kinematics import forward_kinematics
from lerobot_impclone.sim.operator import TaskSpaceWipeOperator
from lerobot_impclone.sim.scene import BOARD_HEIGHT, BOARD_X, CLEANER_FACE, home_pose

PF = dataclasses.replace(PFConfig.task_space(), n_particles=200)
N_STEPS = 400


def _fd_jacobian(theta: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central finite differences of forward_kinematics, (3, 7) m/rad."""
    cols = []
    for i in range(7):
        dt = np.zeros(7)
        dt[i] = h
        cols.append((forward_kinematics(theta + dt)[0] - forward_kinematics(theta - dt)[0]) / (2 * h))
    return np.array(cols).T


def test_signals_recover_a_known_tool_force_through_finite_difference_jacobians():
    rng = np.random.default_rng(0)
    theta = home_pose()[None, :] + rng.uniform(-0.6, 0.6, (5, 8))
    force = rng.normal(0.0, 5.0, (5, 3))  # N at the tool
    tau = np.zeros((5, 8))
    for t in range(5):
        tau[t, :7] = _fd_jacobian(theta[t, :7]).T @ force[t]
    tau[:, 7] = 0.3  # the gripper's torque is no tool force
    x, f = task_space_signals(theta, tau)
    np.testing.assert_allclose(x, [forward_kinematics(th[:7])[0] for th in theta], atol=1e-12)
    np.testing.assert_allclose(f, force, atol=1e-6)


def test_signals_are_least_squares_for_torques_no_tool_force_explains():
    """A torque outside the range of J_v^T (here: pure J7 roll about the tool axis) gives no force."""
    theta = home_pose()[None, :]
    tau = np.zeros((1, 8))
    tau[0, 6] = 1.0
    _, f = task_space_signals(theta, tau)
    assert np.abs(f).max() < 1e-9


def test_task_preset_treats_a_tool_axis_as_the_table_pf_treats_a_joint():
    """Through the lever arm r the preset is a change of units: the filter's output changes by units alone."""
    _, syn = synthetic_demos(n_episodes=1, n_steps=600, seed=3)
    theta, tau = syn.theta[0][:, 1:2], syn.tau[0][:, 1:2]
    r = TASK_SPACE_LEVER_ARM
    joint = estimate_ep(theta, tau, dataclasses.replace(PFConfig(), n_particles=200), seed=1)
    task = estimate_ep(theta * r, tau / r, PF, seed=1)
    assert np.median(np.abs(task.k_eq * r**2 / joint.k_eq - 1)) < 1e-3
    assert np.median(np.abs(task.theta_eq / r - joint.theta_eq)) < 1e-5


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    demos, _ = synthetic_demos(n_episodes=2, n_steps=N_STEPS, seed=3)
    root = tmp_path_factory.mktemp("src") / "demos"
    write_demo_dataset(demos, "local/demos", root)
    return root, demos


def test_task_space_annotation_layout_and_values(source, tmp_path):
    root, demos = source
    ds = annotate_dataset("local/demos", "local/demos_task", src_root=root, dst_root=tmp_path / "task",
                          space="task", config=PF, seed=7, progress=False)
    feats = ds.meta.features
    assert feats[ACTION]["names"] == TASK_EP_ACTION_NAMES and feats[ACTION]["shape"] == (8,)
    assert feats[EP_THETA_EQ_STD]["names"][0] == "tool_x.x_eq_std"
    meta = load_annotation_meta(tmp_path / "task")
    assert meta["space"] == "task" and meta["pf_config"]["sigma_k"] == PF.sigma_k
    action = np.stack(ds.hf_dataset.with_format("numpy")[ACTION]).reshape(2, N_STEPS, 8)
    r = TASK_SPACE_LEVER_ARM
    for e, ep in enumerate(demos):
        x, f = task_space_signals(ep["leader_theta"].astype(np.float32), ep["leader_tau"].astype(np.float32))
        est = estimate_ep(x, f, config=PF, seed=7, first_episode_index=e)
        np.testing.assert_allclose(action[e, :, :3], est.theta_eq, rtol=1e-4, atol=1e-5)
        np.testing.assert_allclose(action[e, :, 4:7], est.k_eq, rtol=1e-4, atol=1e-4)
        # the gripper (DOF 3, its random streams), run in task units, comes back in joint units with the estimate
        # of the joint settings
        grip = estimate_ep(np.column_stack([x, ep["leader_theta"][:, 7]]), np.column_stack([f, ep["leader_tau"][:, 7]]),
                           dataclasses.replace(PFConfig(), n_particles=200), seed=7, first_episode_index=e)
        assert np.median(np.abs(action[e, :, 7] / grip.k_eq[:, 3] - 1)) < 1e-3
        assert np.median(np.abs(action[e, :, 3] - grip.theta_eq[:, 3])) < 1e-3 * r


def test_task_space_cli_uses_the_preset_and_refuses_other_dofs(source, tmp_path):
    root, _ = source
    dst = tmp_path / "cli"
    assert cli_main(["--src-repo-id", "local/demos", "--src-root", str(root), "--dst-repo-id", "local/cli",
                     "--dst-root", str(dst), "--space", "task", "--pf-n-particles", "100", "--no-progress"]) == 0
    meta = load_annotation_meta(dst)
    assert meta["pf_config"] == {**PFConfig.task_space().to_dict(), "n_particles": 100}
    spec = SignalSpec(theta_names=("j1.pos", "j2.pos"), tau_names=("j1.tau", "j2.tau"))
    with pytest.raises(AnnotationError, match="space='task' needs"):
        annotate_dataset("local/demos", "local/x", src_root=root, dst_root=tmp_path / "x", signals=spec,
                         space="task", config=PF, progress=False)


def _hold(sim: BilateralSim, x_eq: np.ndarray, k_xyz: np.ndarray, seconds: float) -> np.ndarray:
    """Drive tick_ep_task from the current tool position to x_eq over 1 s, hold it; contact force (T,) N."""
    x0 = forward_kinematics(sim.leader_state()[0][:7])[0]
    n, n_ramp = int(seconds / 0.002), 500
    force = np.empty(n)
    for t in range(n):
        s = min(t / n_ramp, 1.0)
        sim.tick_ep_task(x0 + s * (x_eq - x0), k_xyz, 0.05, 0.3)
        force[t] = sim.contact_force()
    return force


def test_task_space_ep_execution_is_a_cartesian_spring_in_contact():
    """Pressing 4 cm past the board: the force follows K_z (z - z_eq) as K_z changes (joint friction of the two arms
    holds back a constant ~0.7 N of it)."""
    surface_tc = BOARD_HEIGHT + CLEANER_FACE - 0.07  # tool_center height with the cleaner face on the board
    x_eq = np.array([BOARD_X, 0.0, surface_tc - 0.04])
    spring, force = [], []
    for k_z in (50.0, 120.0):
        sim = BilateralSim(SimConfig(), seed=0)
        force.append(_hold(sim, x_eq, np.array([100.0, 100.0, k_z]), 2.5)[-150:].mean())
        z = forward_kinematics(sim.leader_state()[0][:7])[0][2]
        assert z == pytest.approx(surface_tc, abs=0.005)  # held on the board, not pushed through
        spring.append(k_z * (z - x_eq[2]))  # N, the spring's pressing force
    np.testing.assert_allclose(force, spring, atol=1.0)
    assert (force[1] - force[0]) / (spring[1] - spring[0]) == pytest.approx(1.0, abs=0.15)


def test_task_space_operator_wipes_with_a_level_tool():
    sim = BilateralSim(SimConfig(), seed=0)
    op = TaskSpaceWipeOperator(seed=0, duration=6.0)
    ep = record_demo(sim, op)
    from lerobot_impclone.metrics.force import wipe_force

    wf = wipe_force(ep["contact_force"], phase=ep["phase"])
    assert 3.0 < wf.f_avg < 6.0 and wf.contact_fraction > 0.55
    assert ep["truth_k"].shape == (len(ep["time"]), 4)
    wiping = np.flatnonzero(ep["phase"] == 1)[::100]
    y = np.array([forward_kinematics(th[:7])[0][1] for th in ep["follower_theta"][wiping]])
    assert np.ptp(y) > 0.08  # m: the strokes sweep the board along y
    tilt = [np.arccos(-forward_kinematics(th[:7])[1][2, 2]) for th in ep["follower_theta"][wiping]]
    assert np.degrees(max(tilt)) < 5.0


def test_env_ep_task_action_space_pulls_the_tool_toward_x_eq():
    from lerobot_impclone.constants import ACTION as ACTION_KEY
    from lerobot_impclone.envs.configs import CraneX7EnvConfig
    from lerobot_impclone.envs.crane_x7_env import CraneX7Env

    assert CraneX7EnvConfig(action_space="ep_task").features[ACTION_KEY].shape == (8,)
    env = CraneX7Env(action_space="ep_task", seed=0)
    env.reset(seed=0)
    x0 = forward_kinematics(env._sim.leader_state()[0][:7])[0]
    action = np.r_[x0 + [0.0, 0.04, 0.0], 0.05, 100.0, 100.0, 100.0, 0.3].astype(np.float32)
    assert env.action_space.shape == (8,) and env.action_space.contains(action)
    for _ in range(100):  # 1 s
        env.step(action)
    x1 = forward_kinematics(env._sim.follower_state()[0][:7])[0]
    assert x1[1] - x0[1] > 0.02 and abs(x1[2] - x0[2]) < 0.02  # m: toward x_eq, along y


@pytest.fixture(scope="module")
def task_pipeline(tmp_path_factory):
    from lerobot_impclone.pipeline import run_sim_pipeline

    out = tmp_path_factory.mktemp("task_pipeline")
    res = run_sim_pipeline(out, n_demos=1, offsets=(-0.06, 0.0, 0.06), n_particles=200, seed=0, duration=6.0,
                           space="task")
    return out, {(r.method, r.board_offset): r.f_avg for r in res}


def test_task_space_loop_closes_and_ep_force_varies_less_with_height(task_pipeline):
    from lerobot_impclone.metrics.force import force_height_slope

    out, f = task_pipeline
    assert f[("ep", 0.0)] == pytest.approx(f[("demo", 0.0)], rel=0.25)
    assert f[("trajectory", 0.0)] == pytest.approx(f[("demo", 0.0)], rel=0.25)
    offsets = [-0.06, 0.0, 0.06]
    slope = {m: force_height_slope(offsets, [f[(m, o)] for o in offsets]) for m in ("ep", "trajectory")}
    assert 0 < slope["ep"] < 0.7 * slope["trajectory"]
    assert f[("ep", -0.06)] > f[("trajectory", -0.06)]
    rows = (out / "wipe_task_replay.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + 1 + 2 * 3


def test_task_space_demo_dataset_keeps_the_cartesian_operators_truth(task_pipeline):
    from lerobot.datasets import LeRobotDataset

    from lerobot_impclone.constants import TRUTH_K, TRUTH_THETA_EQ

    out, _ = task_pipeline
    ds = LeRobotDataset("local/wipe_task_demos", root=out / "wipe_task_demos")
    assert ds.meta.features[TRUTH_K]["names"] == ["tool_x.k_h", "tool_y.k_h", "tool_z.k_h", "gripper.k_h"]
    assert ds.meta.features[TRUTH_THETA_EQ]["names"][2] == "tool_z.x_h_eq"
    k = np.stack(ds.hf_dataset.with_format("numpy")[TRUTH_K])
    assert k.shape[1] == 4 and np.all(np.isfinite(k)) and np.all(k[:, :3] > 10.0)  # N/m, the operator's hand
