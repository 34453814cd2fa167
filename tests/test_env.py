"""The crane_x7 gymnasium env (EP and trajectory actions) and its LeRobot config."""

import gymnasium as gym
import numpy as np
import pytest
from lerobot.envs.factory import make_env
from lerobot.envs.utils import env_to_policy_features, preprocess_observation
from lerobot.utils.constants import ACTION, OBS_STATE

from lerobot_impclone.envs import ENV_IDS, CraneX7EnvConfig
from lerobot_impclone.envs.crane_x7_env import ContactWindow
from lerobot_impclone.sim import BilateralSim, SimConfig, WipeOperator, record_demo

ENV_ID = ENV_IDS["wipe"]
J1 = 0  # the base yaw: gravity does not act on it, so a command on it shows cleanly


def test_contact_window_success_rule():
    window = ContactWindow(min_contact_s=0.01, min_contact_fraction=0.9, force_min=1.0, force_max=20.0)
    for force in [0.0] * 3 + [5.0] * 10 + [0.0] * 4:  # 10 ticks (20 ms) at 5 N, then lifted
        window.update(force)
    assert window.f_avg == pytest.approx(5.0) and window.is_success  # the lift after the window does not count
    window.reset()
    for force in [5.0, 0.0, 0.0, 5.0] * 5:  # contact only half the time inside the window
        window.update(force)
    assert not window.is_success
    window.reset()
    for force in [30.0] * 10:  # pressing too hard
        window.update(force)
    assert window.f_avg == pytest.approx(30.0) and not window.is_success
    window.reset()
    for force in [5.0] * 4:  # too short (8 ms < 10 ms)
        window.update(force)
    assert not window.is_success


def test_demo_and_its_ep_replay_pass_the_success_test():
    """The success rule accepts a recorded demonstration, and EP execution of the operator's true plan."""
    sim = BilateralSim(SimConfig(), seed=0)
    sim.reset(seed=0)
    demo = record_demo(sim, WipeOperator(seed=0), reset=False)  # the default 15 s wipe
    window = ContactWindow(1.0, 0.9, 1.0, 20.0)  # CraneX7EnvConfig's defaults
    for force in demo["contact_force"]:
        window.update(force)
    assert window.is_success

    env = gym.make(ENV_ID, decision_period_ticks=5)  # default episode: 1500 steps = 15 s
    env.reset(seed=0)
    for k in range(0, len(demo["time"]), 5):
        _, _, _, truncated, info = env.step(np.r_[demo["truth_theta_eq"][k], demo["truth_k"][k]].astype(np.float32))
    assert truncated and info["is_success"] and info["f_avg"] > 1.0


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    states = [obs["agent_pos"]]
    for action in actions:
        obs, *_ = env.step(action)
        states.append(obs["agent_pos"])
    return np.array(states)


def test_ep_action_pulls_toward_the_equilibrium_point():
    env = gym.make(ENV_ID, action_space="ep", decision_period_ticks=5)
    obs, info = env.reset(seed=0)
    assert obs["agent_pos"].shape == (24,) and obs["agent_pos"].dtype == np.float32
    assert env.action_space.shape == (16,)
    assert {"is_success", "contact_force", "f_avg"} <= set(info)
    theta0 = obs["agent_pos"][:8].copy()
    theta_eq = theta0.copy()
    theta_eq[J1] += 0.3
    action = np.r_[theta_eq, np.full(8, 3.0)].astype(np.float32)
    for _ in range(50):  # 0.5 s
        obs, reward, terminated, truncated, info = env.step(action)
        assert {"is_success", "contact_force", "f_avg"} <= set(info) and not terminated
    assert env.unwrapped._sim.time == pytest.approx(50 * 5 * 0.002)
    assert obs["agent_pos"][J1] - theta0[J1] > 0.05  # the follower turned toward θ_eq on J1


def test_trajectory_action_tracks_the_reference():
    env = gym.make(ENV_ID, action_space="trajectory", decision_period_ticks=2)
    obs, _ = env.reset(seed=0)
    assert env.action_space.shape == (24,)
    target = obs["agent_pos"][:8].copy()
    target[J1] += 0.1
    action = np.r_[target, np.zeros(16)].astype(np.float32)
    for _ in range(250):  # 1 s
        obs, *_ = env.step(action)
    assert abs(obs["agent_pos"][J1] - target[J1]) < 0.03


def test_determinism_and_time_limit():
    env = gym.make(ENV_ID, max_episode_steps=4)
    rng = np.random.default_rng(0)
    home = env.reset(seed=0)[0]["agent_pos"][:8]
    actions = [np.r_[home + rng.normal(0, 0.05, 8), np.full(8, 2.0)].astype(np.float32) for _ in range(4)]
    a, b = rollout(env, 3, actions), rollout(env, 3, actions)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[0], rollout(env, 4, actions)[0])  # the seed draws the initial-pose noise
    env.reset(seed=0)
    truncations = [env.step(actions[0])[3] for _ in range(4)]
    assert truncations == [False, False, False, True]


def test_render_offscreen():
    env = gym.make(ENV_ID, render_width=64, render_height=48)
    env.reset(seed=0)
    try:
        frame = env.render()
    except Exception as e:  # no GL backend on this machine
        pytest.skip(f"offscreen rendering unavailable: {e}")
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 0


def test_lerobot_make_env_sync():
    cfg = CraneX7EnvConfig(action_space="trajectory", decision_period_ticks=10, episode_length=3)
    assert cfg.fps == 50
    assert env_to_policy_features(cfg) == {
        ACTION: cfg.features[ACTION], OBS_STATE: cfg.features["agent_pos"]
    } and cfg.features[ACTION].shape == (24,)
    envs = make_env(cfg, n_envs=1)
    vec = envs["crane_x7"][0]
    obs, info = vec.reset(seed=[0])
    assert set(preprocess_observation(obs)) == {OBS_STATE}
    assert preprocess_observation(obs)[OBS_STATE].shape == (1, 24)
    assert vec.call("_max_episode_steps")[0] == 3
    assert list(vec.call("task_description")) == ["wipe the board"]
    action = np.r_[obs["agent_pos"][0, :8], np.zeros(16)][None].astype(np.float32)
    for _ in range(3):
        obs, reward, terminated, truncated, info = vec.step(action)
        assert info["is_success"].shape == (1,) and info["contact_force"].shape == (1,)
    assert truncated[0]
    vec.close()


def test_lerobot_make_env_async_forkserver():
    cfg = CraneX7EnvConfig(episode_length=2)
    vec = make_env(cfg, n_envs=2, use_async_envs=True)["crane_x7"][0]
    assert isinstance(vec, gym.vector.AsyncVectorEnv)
    obs, _ = vec.reset(seed=[0, 1])
    assert obs["agent_pos"].shape == (2, 24) and not np.array_equal(obs["agent_pos"][0], obs["agent_pos"][1])
    action = np.concatenate([obs["agent_pos"][:, :8], np.full((2, 8), 2.0)], axis=1).astype(np.float32)
    obs, _, _, truncated, info = vec.step(action)
    assert info["is_success"].shape == (2,)
    vec.close()
