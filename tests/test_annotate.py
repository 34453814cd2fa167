"""The EP-action dataset transform: layout, agreement with the estimator, untouched source, clear errors."""

import hashlib
from pathlib import Path

import numpy as np
import pytest

from lerobot_impclone.constants import ACTION, EP_ACTION_NAMES, EP_ESS, EP_K_STD, EP_SOURCE_ACTION, OBS_STATE, TRUTH_K, names
from lerobot_impclone.datasets.annotate import AnnotationError, SignalSpec, annotate_dataset, load_annotation_meta
from lerobot_impclone.datasets.cli import main as cli_main
from lerobot_impclone.datasets.demos import write_demo_dataset
from lerobot_impclone.demo import synthetic_demos
from lerobot_impclone.ep import PFConfig, estimate_ep

N_STEPS = 400
PF = PFConfig(n_particles=200)


def _tree_digest(root: Path) -> str:
    h = hashlib.sha256()
    for f in sorted(p for p in root.rglob("*") if p.is_file()):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


@pytest.fixture(scope="module")
def demos():
    return synthetic_demos(n_episodes=2, n_steps=N_STEPS, seed=3)


@pytest.fixture(scope="module")
def source(tmp_path_factory, demos):
    root = tmp_path_factory.mktemp("src") / "demos"
    write_demo_dataset(demos[0], "local/demos", root)
    return root


@pytest.fixture(scope="module")
def annotated(tmp_path_factory, source):
    digest = _tree_digest(source)
    dst = tmp_path_factory.mktemp("dst") / "demos_ep"
    ds = annotate_dataset("local/demos", "local/demos_ep", src_root=source, dst_root=dst, config=PF, seed=7,
                          progress=False)
    return ds, digest


def _column(ds, key) -> np.ndarray:
    return np.stack(ds.hf_dataset.with_format("numpy")[key])


def test_layout_and_kept_features(annotated, source):
    ds, _ = annotated
    feats = ds.meta.features
    assert feats[ACTION]["shape"] == (16,) and feats[ACTION]["names"] == EP_ACTION_NAMES
    assert feats[EP_SOURCE_ACTION]["shape"] == (24,)
    for key in (EP_K_STD, EP_ESS, OBS_STATE, TRUTH_K):
        assert key in feats
    from lerobot.datasets import LeRobotDataset

    src = LeRobotDataset("local/demos", root=source)
    np.testing.assert_array_equal(_column(ds, EP_SOURCE_ACTION), _column(src, ACTION))
    np.testing.assert_array_equal(_column(ds, OBS_STATE), _column(src, OBS_STATE))
    assert ds.meta.total_episodes == 2 and ds.meta.total_frames == 2 * N_STEPS
    assert ds[0][ACTION].shape == (16,)


def test_action_is_the_estimators_output(annotated, demos):
    """Independent path: run estimate_ep on the raw synthetic arrays with the documented per-episode seed."""
    ds, _ = annotated
    _, syn = demos
    action = _column(ds, ACTION).reshape(2, N_STEPS, 16)
    ess = _column(ds, EP_ESS).reshape(2, N_STEPS, 8)
    for e in range(2):
        est = estimate_ep(syn.theta[e].astype(np.float32), syn.tau[e].astype(np.float32), config=PF,
                          seed=7, first_episode_index=e)
        np.testing.assert_allclose(action[e, :, :8], est.theta_eq, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(action[e, :, 8:], est.k_eq, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(ess[e], est.ess, rtol=1e-5)
    assert np.all(action[..., 8:] >= PF.k_min)
    assert np.all((ess > 0) & (ess <= PF.n_particles + 1e-3))


def test_stats_are_recomputed_for_the_new_action(annotated):
    ds, _ = annotated
    action = _column(ds, ACTION)
    np.testing.assert_allclose(ds.meta.stats[ACTION]["mean"], action.mean(axis=0), rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(ds.meta.stats[ACTION]["min"], action.min(axis=0), rtol=1e-6)


def test_metadata_records_settings_and_source_is_untouched(annotated, source):
    ds, digest = annotated
    meta = load_annotation_meta(ds.root)
    assert meta["seed"] == 7 and PFConfig.from_dict(meta["pf_config"]) == PF
    assert meta["source"]["repo_id"] == "local/demos"
    assert _tree_digest(source) == digest
    assert not [p for p in Path(ds.root).parent.iterdir() if p.name.startswith(".")]  # no temporary folders left


def test_deterministic(annotated, source, tmp_path):
    ds, _ = annotated
    again = annotate_dataset("local/demos", "local/again", src_root=source, dst_root=tmp_path / "again", config=PF,
                             seed=7, progress=False)
    np.testing.assert_array_equal(_column(again, ACTION), _column(ds, ACTION))


@pytest.fixture()
def bad_source(tmp_path, demos):
    """A copy of the demos with one NaN torque at episode 1, frame 37, J3."""
    episodes = [dict(ep) for ep in demos[0]]
    tau = episodes[1]["leader_tau"].copy()
    tau[37, 2] = np.nan
    episodes[1]["leader_tau"] = tau
    root = tmp_path / "nan_demos"
    write_demo_dataset(episodes, "local/nan", root)
    return root


def test_nan_names_episode_frame_and_entry_and_writes_nothing(bad_source, tmp_path):
    dst = tmp_path / "out"
    with pytest.raises(AnnotationError, match=r"episode 1, frame 37: τ 'action' entry 'j3.tau' is nan"):
        annotate_dataset("local/nan", "local/out", src_root=bad_source, dst_root=dst, config=PF, progress=False)
    assert not dst.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"signals_kw": {"theta_feature": "observation.missing"}}, "feature 'observation.missing' is missing"),
        ({"signals_kw": {"tau_names": ("j1.tau", "j2.torque", *names("tau")[2:])}}, r"no entries named \['j2.torque'\]"),
        ({"signals_kw": {"tau_names": ("j1.tau",)}}, "DOF counts must match"),
        ({"config": PFConfig(n_particles=50, resample_interval=N_STEPS + 1)}, "fewer than the resampling interval"),
        ({"config": PFConfig(n_particles=50, dt=0.01)}, "fps 500 disagrees"),
    ],
)
def test_bad_input_errors(source, tmp_path, kwargs, match):
    signals = SignalSpec(**kwargs.get("signals_kw", {}))
    with pytest.raises(AnnotationError, match=match):
        annotate_dataset("local/demos", "local/x", src_root=source, dst_root=tmp_path / "x", signals=signals,
                         config=kwargs.get("config", PF), progress=False)
    assert not (tmp_path / "x").exists()


def test_refuses_existing_destination_and_ep_dataset_as_source(annotated, source, tmp_path):
    ds, _ = annotated
    with pytest.raises(FileExistsError):
        annotate_dataset("local/demos", "local/demos_ep", src_root=source, dst_root=ds.root, config=PF,
                         progress=False)
    with pytest.raises(AnnotationError, match="EP dataset already"):
        annotate_dataset("local/demos_ep", "local/twice", src_root=ds.root, dst_root=tmp_path / "twice",
                         signals=SignalSpec(theta_feature=EP_SOURCE_ACTION, tau_feature=EP_SOURCE_ACTION),
                         config=PF, progress=False)


def test_cli_and_push_to_hub_up_to_the_network(source, tmp_path, monkeypatch):
    calls = []

    class FakeApi:
        def __init__(self, *a, **k):
            pass

        def create_repo(self, **kw):
            calls.append(("create_repo", kw["repo_id"]))

        def upload_folder(self, **kw):
            calls.append(("upload_folder", kw["repo_id"], Path(kw["folder_path"])))

        def delete_tag(self, *a, **k):
            pass

        def create_tag(self, *a, **k):
            calls.append(("create_tag",))

    import lerobot.datasets.lerobot_dataset as lds

    monkeypatch.setattr(lds, "HfApi", FakeApi)
    monkeypatch.setattr(lds, "create_lerobot_dataset_card", lambda **kw: type("C", (), {"push_to_hub": lambda *a, **k: None})())
    dst = tmp_path / "cli_out"
    rc = cli_main(["--src-repo-id", "local/demos", "--src-root", str(source), "--dst-repo-id", "me/demos_ep",
                   "--dst-root", str(dst), "--pf-n-particles", "100", "--seed", "1", "--push-to-hub", "--no-progress"])
    assert rc == 0
    assert load_annotation_meta(dst)["pf_config"]["n_particles"] == 100
    assert ("create_repo", "me/demos_ep") in calls and ("upload_folder", "me/demos_ep", dst) in calls
    rc = cli_main(["--src-repo-id", "local/demos", "--src-root", str(source), "--dst-repo-id", "me/demos_ep",
                   "--dst-root", str(dst), "--no-progress"])
    assert rc == 2  # destination exists


def test_the_ep_dataset_trains_with_lerobot_train(annotated, tmp_path):
    """The transform's output is a dataset lerobot-train accepts as it is (no discovery flag, no conversion)."""
    import os
    import subprocess
    import sys

    ds, _ = annotated
    cmd = [str(Path(sys.executable).with_name("lerobot-train")), "--policy.type=ilbit", "--policy.push_to_hub=false",
           "--policy.n_obs_steps=2", f"--dataset.repo_id={ds.repo_id}", f"--dataset.root={ds.root}",
           "--policy.device=cpu", "--steps=2", "--save_freq=2", "--batch_size=4", "--num_workers=0",
           f"--output_dir={tmp_path / 'train'}"]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "HF_HUB_OFFLINE": "1"}
    result = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert (tmp_path / "train" / "checkpoints" / "last" / "pretrained_model" / "model.safetensors").exists()
