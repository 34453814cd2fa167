"""The crane_x7_bilateral_sim robot and the ep_operator teleop, alone and under lerobot-record."""

import os
import subprocess
import sys

import numpy as np
import pytest
from lerobot.datasets import LeRobotDataset
from lerobot.robots.utils import make_robot_from_config
from lerobot.teleoperators.utils import make_teleoperator_from_config

from lerobot_impclone.constants import ACTION, EP_ACTION_NAMES, OBS_STATE, TRAJECTORY_NAMES, names
from lerobot_impclone.robots import CraneX7BilateralSimConfig
from lerobot_impclone.robots.crane_x7_bilateral_sim import SIMS
from lerobot_impclone.sim import BilateralSim, SimConfig, WipeOperator, record_demo
from lerobot_impclone.teleoperators import EPOperatorConfig

TAU_H = names("tau_h")


@pytest.fixture
def make_pair(tmp_path):
    devices = []

    def make(mode="record", fps=500, seed=0, duration=None):
        robot = make_robot_from_config(
            CraneX7BilateralSimConfig(mode=mode, fps=fps, seed=seed, calibration_dir=tmp_path / "robot")
        )
        teleop = make_teleoperator_from_config(
            EPOperatorConfig(seed=seed, duration=duration, calibration_dir=tmp_path / "teleop")
        )
        devices.extend([teleop, robot])
        return robot, teleop

    yield make
    for device in devices:
        if device.is_connected:
            device.disconnect()
    assert not SIMS


def drive(robot, teleop, n_frames):
    """lerobot-record's loop: observe, ask the teleop, act; returns observation.state and action arrays."""
    states, actions = [], []
    for _ in range(n_frames):
        obs = robot.get_observation()
        act = teleop.get_action()
        robot.send_action(act)
        states.append([obs[k] for k in robot.observation_features])
        actions.append([act[k] for k in robot.action_features])
    return np.array(states), np.array(actions)


def test_record_mode_reproduces_record_demo(make_pair):
    robot, teleop = make_pair("record", duration=1.0)
    teleop.connect()  # lerobot-record's order: teleop first, so the sim is looked up lazily
    with pytest.raises(RuntimeError, match="sim_key"):
        teleop.get_action()
    robot.connect()
    assert list(robot.observation_features) == TRAJECTORY_NAMES
    assert list(robot.action_features) == TRAJECTORY_NAMES
    assert set(teleop.action_features) == set(TRAJECTORY_NAMES) | set(TAU_H)
    states, actions = drive(robot, teleop, 50)

    reference = BilateralSim(SimConfig(), seed=0)
    reference.reset(seed=0)
    demo = record_demo(reference, WipeOperator(seed=0, duration=1.0), reset=False)
    follower = np.concatenate([demo[f"follower_{q}"] for q in ("theta", "omega", "tau")], axis=1)
    leader = np.concatenate([demo[f"leader_{q}"] for q in ("theta", "omega", "tau")], axis=1)
    np.testing.assert_allclose(states, follower[:50], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(actions, leader[:50], rtol=1e-6, atol=1e-9)
    assert np.abs(actions[-1, 16:] - actions[0, 16:]).max() > 1e-3  # the operator's torque did act on the leader
    with pytest.raises(KeyError, match="tau_h"):
        robot.send_action({k: 0.0 for k in TRAJECTORY_NAMES})


def test_operator_starts_a_new_trial_when_its_plan_ends(make_pair):
    robot, teleop = make_pair("record", duration=0.1)
    teleop.connect()
    robot.connect()
    sim = SIMS["default"]
    drive(robot, teleop, 50)  # exactly one 0.1 s trial
    assert teleop.trial == 0 and sim.time == pytest.approx(0.1)
    teleop.get_action()
    assert teleop.trial == 1 and sim.time == 0.0


@pytest.mark.parametrize(
    ("mode", "action_names", "fps"), [("ep", EP_ACTION_NAMES, 500), ("trajectory", TRAJECTORY_NAMES, 100)]
)
def test_execution_modes(make_pair, mode, action_names, fps):
    robot, _ = make_pair(mode, fps=fps)
    robot.connect()
    sim = SIMS["default"]
    assert list(robot.action_features) == action_names
    obs = robot.get_observation()
    theta = np.array([obs[k] for k in names("pos")])
    values = np.r_[theta, np.full(8, 2.0)] if mode == "ep" else np.r_[theta, np.zeros(16)]
    sent = robot.send_action(dict(zip(action_names, values, strict=True)))
    np.testing.assert_allclose(list(sent.values()), values)
    assert sim.time == pytest.approx(0.002 * 500 / fps)  # fps 100: each action is held for 5 ticks
    with pytest.raises(KeyError):
        robot.send_action({})


def test_lerobot_record_subprocess(tmp_path, make_pair):
    """lerobot-record with our robot and teleop, discovered by prefix, headless; compared frame by frame with
    the same loop run in-process (the simulation is deterministic)."""
    root = tmp_path / "rec"
    env = {**os.environ, "HF_LEROBOT_HOME": str(tmp_path / "home"), "HF_HUB_OFFLINE": "1"}
    cmd = [
        sys.executable, "-m", "lerobot.scripts.lerobot_record",
        "--robot.type=crane_x7_bilateral_sim", "--teleop.type=ep_operator",
        "--dataset.repo_id=local/rec", f"--dataset.root={root}", "--dataset.fps=500",
        "--dataset.single_task=wipe the board", "--dataset.num_episodes=1", "--dataset.episode_time_s=1",
        "--dataset.reset_time_s=0", "--dataset.push_to_hub=false", "--dataset.no_stamp=true",
        "--dataset.video=false", "--play_sounds=false",
    ]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=150)
    assert proc.returncode == 0, proc.stderr[-3000:]

    ds = LeRobotDataset("local/rec", root=root)
    assert ds.fps == 500 and ds.meta.robot_type == "crane_x7_bilateral_sim"
    assert ds.features[OBS_STATE]["names"] == TRAJECTORY_NAMES and ds.features[ACTION]["names"] == TRAJECTORY_NAMES
    n = ds.meta.total_frames
    assert n >= 20  # the loop is paced in wall-clock time; a slow machine records fewer frames per second

    robot, teleop = make_pair("record")
    teleop.connect()
    robot.connect()
    states, actions = drive(robot, teleop, n)
    np.testing.assert_allclose(np.stack(ds.hf_dataset[OBS_STATE]), states, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(np.stack(ds.hf_dataset[ACTION]), actions, rtol=1e-5, atol=1e-6)
