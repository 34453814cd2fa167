"""The demonstration writer: layout, round trip, ground truth, atomic output, hub push up to the network boundary."""

import numpy as np
import pytest
import torch
from lerobot.datasets import LeRobotDataset
from lerobot.datasets import lerobot_dataset as lerobot_dataset_module
from lerobot.utils.feature_utils import dataset_to_policy_features

from lerobot_impclone.constants import ACTION, OBS_STATE, TRAJECTORY_NAMES, TRUTH_FORCE, TRUTH_K, TRUTH_THETA_EQ
from lerobot_impclone.datasets.demos import TRUTH_PHASE, load_sim_settings, write_demo_dataset

STATE_KEYS = ("theta", "omega", "tau")


def fake_episode(n_frames: int, seed: int) -> dict:
    """An episode dict of `record_demo`'s shape with distinguishable random content."""
    rng = np.random.default_rng(seed)
    ep = {f"{arm}_{q}": rng.normal(size=(n_frames, 8)) for arm in ("leader", "follower") for q in STATE_KEYS}
    ep["truth_k"] = rng.uniform(0.1, 10.0, size=(n_frames, 8))
    ep["truth_theta_eq"] = rng.normal(size=(n_frames, 8))
    ep["contact_force"] = rng.uniform(0.0, 10.0, size=n_frames)
    ep["phase"] = np.arange(n_frames) // 7
    ep["time"] = np.arange(n_frames) * 0.002
    return ep


def frames(ds: LeRobotDataset, key: str, episode: int) -> np.ndarray:
    ep = ds.meta.episodes[episode]
    rows = ds.hf_dataset[ep["dataset_from_index"] : ep["dataset_to_index"]][key]
    return torch.stack(rows).numpy().reshape(len(rows), -1)  # LeRobot stores (1,)-shaped features as scalars


def test_layout_round_trip_and_settings(tmp_path):
    episodes = [fake_episode(60, 0), fake_episode(45, 1)]
    root = tmp_path / "demos"
    write_demo_dataset(episodes, "local/demos", root, sim_settings={"board_offset": -0.06, "seeds": [0, 1]})

    ds = LeRobotDataset("local/demos", root=root)  # a fresh load, as a user would do it
    assert ds.fps == 500 and ds.meta.total_episodes == 2 and len(ds) == 105
    assert ds.meta.video_keys == [] and ds.meta.robot_type == "crane_x7_bilateral_sim"
    assert ds.features[OBS_STATE]["names"] == TRAJECTORY_NAMES
    assert ds.features[ACTION]["names"] == TRAJECTORY_NAMES
    assert ds.features[TRUTH_K]["names"][0] == "j1.k_h" and ds.features[TRUTH_K]["shape"] == (8,)
    assert ds.features[TRUTH_THETA_EQ]["shape"] == (8,) and ds.features[TRUTH_FORCE]["shape"] == (1,)
    assert ds.features[TRUTH_PHASE]["dtype"] == "int64"
    # Ground truth never reaches a policy: only state in, action out.
    assert set(dataset_to_policy_features(ds.features)) == {OBS_STATE, ACTION}

    for i, ep in enumerate(episodes):
        follower = np.concatenate([ep[f"follower_{q}"] for q in STATE_KEYS], axis=1)
        leader = np.concatenate([ep[f"leader_{q}"] for q in STATE_KEYS], axis=1)
        np.testing.assert_allclose(frames(ds, OBS_STATE, i), follower, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(frames(ds, ACTION, i), leader, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(frames(ds, TRUTH_K, i), ep["truth_k"], rtol=1e-6)
        np.testing.assert_allclose(frames(ds, TRUTH_THETA_EQ, i), ep["truth_theta_eq"], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(frames(ds, TRUTH_FORCE, i)[:, 0], ep["contact_force"], rtol=1e-6)
        np.testing.assert_array_equal(frames(ds, TRUTH_PHASE, i)[:, 0], ep["phase"])
        np.testing.assert_allclose(frames(ds, "timestamp", i)[:, 0], ep["time"], atol=1e-6)
    assert ds[0]["task"] == "wipe the board"
    assert load_sim_settings(ds) == {"board_offset": -0.06, "seeds": [0, 1]}


def test_existing_target_needs_overwrite(tmp_path):
    root = tmp_path / "demos"
    write_demo_dataset([fake_episode(10, 0)], "local/demos", root)
    with pytest.raises(FileExistsError, match="overwrite"):
        write_demo_dataset([fake_episode(20, 1)], "local/demos", root)
    assert LeRobotDataset("local/demos", root=root).meta.total_frames == 10
    write_demo_dataset([fake_episode(20, 1)], "local/demos", root, overwrite=True)
    assert LeRobotDataset("local/demos", root=root).meta.total_frames == 20


def test_failure_leaves_no_output(tmp_path):
    bad = fake_episode(30, 1)
    bad["contact_force"] = bad["contact_force"][:-1]  # one frame short: fails after episode 0 was written
    with pytest.raises(ValueError, match="number of frames"):
        write_demo_dataset([fake_episode(30, 0), bad], "local/demos", tmp_path / "demos")
    assert list(tmp_path.iterdir()) == []  # neither the target nor the temporary build folder is left


def test_push_to_hub_goes_through_lerobot(tmp_path, monkeypatch):
    calls = []

    class FakeApi:
        def __getattr__(self, name):
            return lambda *args, **kwargs: calls.append((name, kwargs))

    class FakeCard:
        def push_to_hub(self, **kwargs):
            calls.append(("card.push_to_hub", kwargs))

    monkeypatch.setattr(lerobot_dataset_module, "HfApi", FakeApi)
    monkeypatch.setattr(lerobot_dataset_module, "create_lerobot_dataset_card", lambda **kw: FakeCard())
    root = tmp_path / "demos"
    write_demo_dataset([fake_episode(10, 0)], "someone/wipe_demos", root, push_to_hub=True)

    uploads = [kw for name, kw in calls if name == "upload_folder"]
    assert len(uploads) == 1
    assert uploads[0]["repo_id"] == "someone/wipe_demos" and uploads[0]["repo_type"] == "dataset"
    assert uploads[0]["folder_path"] == root
    assert ("create_repo", {"repo_id": "someone/wipe_demos", "private": None, "repo_type": "dataset",
                            "exist_ok": True}) in calls


def test_record_cli_ground_truth_matches_the_operator(tmp_path):
    from lerobot_impclone.datasets.record_cli import main
    from lerobot_impclone.sim import WipeOperator

    root = tmp_path / "wipe"
    main(["--episodes", "2", "--duration", "0.4", "--seed", "5", "--board-offset", "-0.02",
          "--repo-id", "local/wipe", "--root", str(root)])
    ds = LeRobotDataset("local/wipe", root=root)
    assert ds.meta.total_episodes == 2 and ds.meta.total_frames == 2 * 200
    settings = load_sim_settings(ds)
    assert settings["episode_seeds"] == [5, 6] and settings["sim_config"]["board_offset"] == -0.02
    assert settings["duration_s"] == pytest.approx(0.4) and len(settings["bilateral_gains"]["kp"]) == 8

    for i, seed in enumerate((5, 6)):
        operator = WipeOperator(seed=seed, duration=0.4, board_offset=-0.02)  # rebuilt independently
        times = frames(ds, "frame_index", i)[:, 0] * 0.002
        plans = [operator.plan(t) for t in times]
        np.testing.assert_allclose(frames(ds, TRUTH_K, i), [k for k, _ in plans], rtol=1e-5)
        np.testing.assert_allclose(frames(ds, TRUTH_THETA_EQ, i), [eq for _, eq in plans], rtol=1e-5, atol=1e-6)
        phase = frames(ds, TRUTH_PHASE, i)[:, 0]
        # the sim clock sums 1 ms steps, so a frame exactly on a phase boundary may fall on either side of it
        on_either_side = [p in (operator.phase(t - 1e-9), operator.phase(t + 1e-9)) for p, t in zip(phase, times)]
        assert all(on_either_side) and set(phase) == {0, 1, 2}
    # the two trials differ (seeded plan variation and initial-pose noise)
    assert not np.allclose(frames(ds, ACTION, 0), frames(ds, ACTION, 1))
