"""`lerobot-eval` runs our policies on the registered `crane_x7` env as a subprocess, found by discovery (no flag)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from lerobot.policies.factory import make_policy, make_pre_post_processors

from lerobot_impclone.policies import MotionCopyConfig
from policy_data import make_dataset, tiny_checkpoint

LEROBOT_EVAL = Path(sys.executable).with_name("lerobot-eval")
EPISODE_LENGTH = 8  # decisions (80 ms): plumbing, not performance


@pytest.fixture(scope="module")
def ep_dataset(tmp_path_factory):
    return make_dataset(tmp_path_factory.mktemp("eval_data") / "ep", "ep", repo_id="local/eval_ep")


def motion_copy_checkpoint(dataset, path):
    cfg = MotionCopyConfig(device="cpu", push_to_hub=False, dataset_repo_id=dataset.repo_id,
                           dataset_root=str(dataset.root), frame_stride=5)
    policy = make_policy(cfg, ds_meta=dataset.meta)
    for part in (policy, *make_pre_post_processors(cfg, dataset_stats=dataset.meta.stats)):
        part.save_pretrained(path)
    return path


@pytest.mark.parametrize("policy_type", ["ilbit", "motion_copy"])
def test_lerobot_eval_one_episode(policy_type, ep_dataset, tmp_path):
    if policy_type == "motion_copy":
        checkpoint = motion_copy_checkpoint(ep_dataset, tmp_path / "policy")
    else:
        checkpoint = tiny_checkpoint(policy_type, ep_dataset, tmp_path / "policy", frame_stride=5)
    out = tmp_path / "eval"
    cmd = [
        str(LEROBOT_EVAL), f"--policy.path={checkpoint}", "--policy.device=cpu", "--env.type=crane_x7",
        "--env.task=wipe", "--env.board_offset=0.0", f"--env.episode_length={EPISODE_LENGTH}",
        "--eval.n_episodes=1", "--eval.batch_size=1", f"--output_dir={out}",
    ]  # fmt: skip
    env = {**os.environ, "OMP_NUM_THREADS": "1", "HF_HUB_OFFLINE": "1", "MUJOCO_GL": "egl"}
    result = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stderr[-3000:]
    info = json.loads((out / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 1
    (task,) = info["per_task"]
    assert task["task_group"] == "crane_x7" and len(task["metrics"]["sum_rewards"]) == 1
    assert Path(task["metrics"]["video_paths"][0]).stat().st_size > 0  # rendered through the env's offscreen MuJoCo
