"""`impclone-eval` / `evaluate()`: closed-loop episodes of a small trained policy, torque reference, metrics JSON."""

import json

import numpy as np
import pytest
from lerobot.datasets import LeRobotDataset

from lerobot_impclone.constants import ACTION, JOINTS, N_JOINTS
from lerobot_impclone.evaluate import evaluate, main, torque_reference
from policy_data import make_dataset, tiny_checkpoint

EPISODE_LENGTH = 6  # decisions: plumbing, not performance


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("evaluate")
    return {space: make_dataset(root / space, space, repo_id=f"local/eval_{space}") for space in ("trajectory", "ep")}


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory, data):
    root = tmp_path_factory.mktemp("checkpoints")
    return {
        "ilbit_ep": tiny_checkpoint("ilbit", data["ep"], root / "ilbit_ep"),
        "mamba_trajectory": tiny_checkpoint("mamba_bilateral", data["trajectory"], root / "mamba_trajectory"),
    }


def test_torque_reference_is_the_mean_of_resampled_leader_torques(data):
    ds = data["trajectory"]
    reference = torque_reference(ds.repo_id, ds.root)
    assert reference.shape == (500, N_JOINTS)
    action = np.stack(LeRobotDataset(ds.repo_id, root=ds.root).hf_dataset.with_format("numpy")[ACTION])
    taus = action[:, 2 * N_JOINTS :].reshape(3, 200, N_JOINTS)  # 3 episodes of 200 frames (policy_data)
    grid = np.linspace(0, 199, 500)
    expected = np.mean([[np.interp(grid, np.arange(200), tau[:, j]) for j in range(N_JOINTS)] for tau in taus], 0)
    np.testing.assert_allclose(reference, expected.T, rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="not a leader"):
        torque_reference(data["ep"].repo_id, data["ep"].root)


def test_cli_writes_metrics_json(checkpoints, data, tmp_path):
    out = tmp_path / "metrics.json"
    ref = data["trajectory"]
    rc = main(["--policy-path", str(checkpoints["ilbit_ep"]), "--board-offset", "0.06", "--episode-length",
               str(EPISODE_LENGTH), "--seed", "3", "--reference-repo-id", ref.repo_id, "--reference-root",
               str(ref.root), "--out", str(out)])
    assert rc == 0
    metrics = json.loads(out.read_text())
    assert metrics["joints"] == list(JOINTS)
    (episode,) = metrics["episodes"]  # one offset: an exact DTW of 8 joints at N = 500 takes seconds
    assert (episode["board_offset"], episode["seed"]) == (0.06, 3)
    assert len(episode["dtw_rmse"]) == N_JOINTS and np.isfinite(episode["dtw_rmse"]).all()
    assert episode["f_avg"] >= 0 and isinstance(episode["success"], bool)


@pytest.mark.parametrize(("name", "action_dim"), [("ilbit_ep", 16), ("mamba_trajectory", 24)])
def test_action_space_follows_the_policy_and_runs_are_deterministic(name, action_dim, checkpoints, monkeypatch):
    import gymnasium as gym

    made = []
    make = gym.make
    monkeypatch.setattr(gym, "make", lambda *a, **kw: made.append(kw) or make(*a, **kw))
    first = evaluate(checkpoints[name], [0.0, 0.06], episode_length=EPISODE_LENGTH, seed=1)
    assert [kw["board_offset"] for kw in made] == [0.0, 0.06]
    assert made[0]["action_space"] == {16: "ep", 24: "trajectory"}[action_dim]
    assert made[0]["decision_period_ticks"] == 2  # the policy's frame_stride (policy_data.SMALL_CONFIGS)
    assert [(r.board_offset, r.seed, r.dtw_rmse) for r in first] == [(0.0, 1, []), (0.06, 1, [])]
    assert first == evaluate(checkpoints[name], [0.0, 0.06], episode_length=EPISODE_LENGTH, seed=1)
