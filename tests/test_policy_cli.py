"""`lerobot-train` finds the policies by prefix discovery (no flag), trains a few steps, and the checkpoint loads."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from lerobot.policies.factory import get_policy_class, make_pre_post_processors
from lerobot.utils.constants import OBS_STATE

import lerobot_impclone.plugin  # noqa: F401
from policy_data import make_dataset

REPO = Path(__file__).resolve().parents[1]
LEROBOT_TRAIN = Path(sys.executable).with_name("lerobot-train")


@pytest.fixture(scope="module")
def ep_dataset(tmp_path_factory):
    return make_dataset(tmp_path_factory.mktemp("cli_data") / "ep", "ep", repo_id="local/cli_ep")


@pytest.mark.parametrize(
    ("policy_type", "args"),
    [
        ("ilbit", ["--policy.type=ilbit", "--policy.push_to_hub=false", "--policy.n_obs_steps=4"]),
        ("mamba_bilateral", [f"--config_path={REPO / 'configs' / 'mamba_ep.json'}", "--policy.sequence_length=8"]),
    ],
)
def test_lerobot_train_a_few_steps(policy_type, args, ep_dataset, tmp_path):
    out = tmp_path / "train"
    cmd = [
        str(LEROBOT_TRAIN), *args,
        f"--dataset.repo_id={ep_dataset.repo_id}", f"--dataset.root={ep_dataset.root}",
        "--policy.device=cpu", "--steps=3", "--save_freq=3", "--batch_size=4", "--num_workers=0",
        f"--output_dir={out}",
    ]  # fmt: skip
    env = {**os.environ, "OMP_NUM_THREADS": "1", "HF_HUB_OFFLINE": "1"}
    result = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, result.stderr[-3000:]

    checkpoint = out / "checkpoints" / "last" / "pretrained_model"
    assert "impclone_log_stiffness" in (checkpoint / "policy_postprocessor.json").read_text()
    policy = get_policy_class(policy_type).from_pretrained(checkpoint)
    assert policy.config.type == policy_type and policy.config.log_k_indices == list(range(8, 16))
    pre, post = make_pre_post_processors(policy.config, pretrained_path=str(checkpoint))
    policy.reset()
    action = post(policy.select_action(pre({OBS_STATE: ep_dataset[0][OBS_STATE]})))
    assert action.shape == (1, 16) and (action[:, 8:] > 0).all()
