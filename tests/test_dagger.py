"""`impclone-dagger`: rollouts are the env's closed loop, labels are the paired demonstration's EP, bad input."""

import hashlib
import json

import gymnasium as gym
import numpy as np
import pytest
import torch
from lerobot.datasets import LeRobotDataset
from lerobot.envs.utils import preprocess_observation

from lerobot_impclone.constants import ACTION, OBS_STATE
from lerobot_impclone.dagger import DAGGER_META_FILE, aggregate_dataset, main
from lerobot_impclone.datasets.columns import episode_arrays
from lerobot_impclone.envs import CraneX7EnvConfig
from lerobot_impclone.evaluate import load_policy
from policy_data import make_dataset, tiny_checkpoint

N_FRAMES = 60  # 0.12 s episodes: plumbing, not performance


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("dagger")
    ep = make_dataset(root / "ep", "ep", n_episodes=2, n_frames=N_FRAMES, repo_id="local/dagger_ep")
    return {
        "ep": ep,
        "trajectory": make_dataset(root / "traj", "trajectory", n_episodes=1, n_frames=N_FRAMES,
                                   repo_id="local/dagger_traj"),
        "policy": tiny_checkpoint("ilbit", ep, root / "policy"),
        "root": root,
    }


def _hash_tree(root):
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        digest.update(path.relative_to(root).as_posix().encode() + path.read_bytes())
    return digest.hexdigest()


def test_aggregate_holds_sources_then_rollouts_labelled_by_their_demo(data, tmp_path):
    src = data["ep"]
    before = _hash_tree(src.root)
    out = aggregate_dataset(data["policy"], src.repo_id, src.root, "local/dagger_out", tmp_path / "out",
                            rollouts_per_episode=2, seed=7, progress=False)
    assert _hash_tree(src.root) == before  # the source is never modified
    assert out.meta.total_episodes == 2 + 4 and out.meta.total_frames == 6 * N_FRAMES
    assert out.meta.features[ACTION]["names"] == src.meta.features[ACTION]["names"]
    src_states, src_actions = episode_arrays(src, OBS_STATE), episode_arrays(src, ACTION)
    states, actions = episode_arrays(out, OBS_STATE), episode_arrays(out, ACTION)
    for e in range(2):  # the source episodes come first, unchanged
        np.testing.assert_array_equal(states[e], src_states[e])
        np.testing.assert_array_equal(actions[e], src_actions[e])
    meta = json.loads((out.root / DAGGER_META_FILE).read_text())
    assert [r["label_episode"] for r in meta["rollouts"]] == [0, 1, 0, 1]
    assert [r["sim_seed"] for r in meta["rollouts"]] == [7, 8, 9, 10]
    for r in meta["rollouts"]:
        np.testing.assert_array_equal(actions[r["episode_index"]], src_actions[r["label_episode"]])
    assert out.meta.tasks.index.tolist() == src.meta.tasks.index.tolist() == ["wipe the board"]
    assert out.meta.fps == src.meta.fps == 500


def test_rollout_is_the_env_closed_loop(data, tmp_path):
    """Every decision's state in a rollout equals the crane_x7 env's observation when the same policy drives it
    with decision period = frame_stride from the same seed (the rollout records the ticks in between too)."""
    src = data["ep"]
    out = aggregate_dataset(data["policy"], src.repo_id, src.root, "local/dagger_env", tmp_path / "out",
                            seed=11, progress=False)
    rollout = episode_arrays(out, OBS_STATE)[2]  # rollout of source episode 0, sim seed 11
    policy, pre, post = load_policy(data["policy"])
    stride = policy.config.frame_stride
    cfg = CraneX7EnvConfig(action_space="ep", decision_period_ticks=stride, seed=11)
    env = gym.make(cfg.gym_id, disable_env_checker=True, **cfg.gym_kwargs)
    obs, _ = env.reset(seed=11)
    policy.reset()
    for k in range(N_FRAMES // stride):
        np.testing.assert_allclose(rollout[k * stride], obs["agent_pos"], rtol=0, atol=1e-6)
        with torch.inference_mode():
            action = post(policy.select_action(pre(preprocess_observation({"agent_pos": obs["agent_pos"][None]}))))
        obs, *_ = env.step(action[0].numpy())
    env.close()
    assert np.abs(rollout[-1] - rollout[0]).max() > 1e-4  # the arm did move


def test_refuses_trajectory_actions_and_existing_output(data, tmp_path, capsys):
    traj = data["trajectory"]
    with pytest.raises(ValueError, match="local/dagger_traj.*EP action"):
        aggregate_dataset(data["policy"], traj.repo_id, traj.root, "local/x", tmp_path / "x", progress=False)
    assert not (tmp_path / "x").exists()
    src = data["ep"]
    (tmp_path / "taken").mkdir()
    rc = main(["--policy-path", str(data["policy"]), "--src-repo-id", src.repo_id, "--src-root", str(src.root),
               "--dst-repo-id", "local/taken", "--dst-root", str(tmp_path / "taken"), "--no-progress"])
    assert rc == 2 and "already exists" in capsys.readouterr().err
    assert LeRobotDataset(src.repo_id, root=src.root).meta.total_episodes == 2
