"""ILBiT, Mamba and Motion Copy: configs, training signal, save/load, recurrent = parallel, log-K processors."""

import shutil
from types import SimpleNamespace

import pytest
import torch
from lerobot.configs.policies import PreTrainedConfig
from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.policies.factory import get_policy_class, make_policy, make_pre_post_processors
from lerobot.utils.constants import ACTION, OBS_STATE

import lerobot_impclone.plugin  # noqa: F401  (registers the policies)
from lerobot_impclone.constants import CONTROL_DT
from lerobot_impclone.policies import ILBiTConfig, MambaBilateralConfig, MotionCopyConfig
from lerobot_impclone.policies.common import chunked, log_space_stats
from policy_data import SMALL_CONFIGS, batches, build, make_dataset, train

torch.set_num_threads(1)

@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    root = tmp_path_factory.mktemp("policy_data")
    return {space: make_dataset(root / space, space, repo_id=f"local/{space}") for space in ("trajectory", "ep")}


def mean_loss(policy, fixed_batches):
    policy.eval()
    with torch.no_grad():
        return sum(policy.forward(b)[0].item() for b in fixed_batches) / len(fixed_batches)


def rollout(policy, pre, post, states):
    """Actions for single-step observations (B, 24), as lerobot-eval feeds them."""
    policy.reset()
    return torch.stack([post(policy.select_action(pre({OBS_STATE: s}))) for s in states])


@pytest.mark.parametrize("policy_type", ["ilbit", "mamba_bilateral"])
def test_config_round_trip(policy_type, tmp_path):
    cfg = SMALL_CONFIGS[policy_type]()
    cfg.log_k_indices = [8, 9]
    cfg.save_pretrained(tmp_path)
    loaded = PreTrainedConfig.from_pretrained(tmp_path)
    assert type(loaded) is type(cfg) and loaded.type == policy_type
    assert loaded.log_k_indices == [8, 9] and loaded.frame_stride == cfg.frame_stride
    assert loaded.observation_delta_indices == cfg.observation_delta_indices
    assert loaded.action_delta_indices == cfg.action_delta_indices
    assert get_policy_class(policy_type).name == policy_type


def test_windows_are_strided_and_chunks_start_one_decision_ahead():
    one = {"chunk_size": 1, "n_action_steps": 1}
    ilbit = ILBiTConfig(n_obs_steps=3, frame_stride=5, **one)
    mamba = MambaBilateralConfig(sequence_length=3, frame_stride=5, **one)
    assert ilbit.observation_delta_indices == [-10, -5, 0] and ilbit.action_delta_indices == [5]
    assert mamba.observation_delta_indices == [-10, -5, 0] and mamba.action_delta_indices == [-5, 0, 5]
    chunks = {"chunk_size": 3, "n_action_steps": 2}
    assert ILBiTConfig(n_obs_steps=3, frame_stride=5, **chunks).action_delta_indices == [5, 10, 15]
    # step i of a Mamba window (offsets -10, -5, 0) needs the chunk [o_i + 5, o_i + 10, o_i + 15]
    assert MambaBilateralConfig(sequence_length=3, frame_stride=5, **chunks).action_delta_indices == [-5, 0, 5, 10, 15]
    assert MambaBilateralConfig().optimizer_lr == ILBiTConfig().optimizer_lr == 1e-3
    assert MambaBilateralConfig().dropout == 0.25
    with pytest.raises(ValueError, match="n_action_steps"):
        ILBiTConfig(chunk_size=4, n_action_steps=5)


def test_chunked_targets_are_the_actions_after_each_step(datasets):
    """The chunk the loss compares with step i of a Mamba window is the dataset's actions 1..chunk_size decisions
    after that step's frame (read back from the dataset by absolute index, not through the windowing)."""
    policy, pre, _, windowed = build("mamba_bilateral", datasets["ep"])
    cfg = policy.config
    frame = 60  # inside episode 0, far enough from its ends that nothing is padded
    targets = chunked(windowed[frame][ACTION][None], cfg.chunk_size)[0]  # (L, H, 16)
    assert targets.shape == (cfg.sequence_length, cfg.chunk_size, 16)
    for i, offset in enumerate(cfg.observation_delta_indices):
        for j in range(cfg.chunk_size):
            expected = datasets["ep"][frame + offset + cfg.frame_stride * (j + 1)][ACTION]
            torch.testing.assert_close(targets[i, j], expected)
    torch.testing.assert_close(chunked(torch.arange(5.0)[None], 3)[0], torch.tensor([[0.0, 1, 2], [1, 2, 3], [2, 3, 4]]))


@pytest.mark.parametrize("action_space", ["trajectory", "ep"])
@pytest.mark.parametrize("policy_type", ["ilbit", "mamba_bilateral"])
def test_loss_falls(policy_type, action_space, datasets):
    torch.manual_seed(0)
    policy, pre, _, windowed = build(policy_type, datasets[action_space])
    assert policy.config.log_k_indices == (list(range(8, 16)) if action_space == "ep" else [])
    fixed = batches(windowed, pre)
    before = mean_loss(policy, fixed)
    assert isinstance(train(policy, fixed, steps=60)["mse"], float)
    assert mean_loss(policy, fixed) < 0.5 * before


class _ZeroChunks(torch.nn.Module):
    """Stands in for a model: zero chunks (B, T, H, A), so the loss is the mean of target² over the counted terms."""

    def __init__(self, steps, chunk_size, action_dim):
        super().__init__()
        self.shape = (steps, chunk_size, action_dim)

    def forward(self, states, times, real=None):
        return states.new_zeros(len(states), *self.shape)


@pytest.mark.parametrize("policy_type", ["ilbit", "mamba_bilateral"])
def test_loss_counts_targets_inside_the_episode_from_real_steps_only(policy_type, datasets):
    """At an episode's start (frame 200 = episode 1's first) and near an episode's end (frame 195 of 200), a
    target counts iff the step it belongs to observes a frame of the episode and its own frame is in the episode,
    recomputed here from frame arithmetic alone."""
    policy, pre, _, windowed = build(policy_type, datasets["ep"])
    cfg = policy.config
    stride, chunk, n_frames = cfg.frame_stride, cfg.chunk_size, 200  # policy_data: 200 frames per episode
    obs = cfg.observation_delta_indices
    steps = len(obs) if policy_type == "mamba_bilateral" else 1
    policy.model = _ZeroChunks(steps, chunk, 16)
    for frame, local in ((200, 0), (195, 195)):
        batch = pre(torch.utils.data.default_collate([windowed[frame]]))
        targets = chunked(batch[ACTION], chunk)[0]  # (steps, H, 16)
        terms = []
        for i, offset in enumerate(obs[len(obs) - steps :]):
            for j in range(chunk):
                target_frame = local + offset + stride * (j + 1)
                if 0 <= local + offset and target_frame < n_frames:
                    terms.append(targets[i, j].pow(2).mean())
        dropped = steps * chunk - len(terms)
        # near the end some targets leave the episode; at the start only Mamba's early steps see padded frames
        assert dropped > 0 if (local == 195 or steps > 1) else dropped == 0
        loss, _ = policy.forward(batch)
        torch.testing.assert_close(loss, torch.stack(terms).mean())


@pytest.mark.parametrize("policy_type", ["ilbit", "mamba_bilateral"])
def test_save_load_gives_identical_actions(policy_type, datasets, tmp_path):
    torch.manual_seed(0)
    policy, pre, post, windowed = build(policy_type, datasets["ep"])
    train(policy, batches(windowed, pre, n=2), steps=5)
    policy.save_pretrained(tmp_path)
    pre.save_pretrained(tmp_path)
    post.save_pretrained(tmp_path)

    loaded = get_policy_class(policy_type).from_pretrained(tmp_path)
    loaded_pre, loaded_post = make_pre_post_processors(loaded.config, pretrained_path=str(tmp_path))
    states = [datasets["ep"][i][OBS_STATE][None] for i in range(0, 40, 2)]
    expected = rollout(policy.eval(), pre, post, states)
    actual = rollout(loaded, loaded_pre, loaded_post, states)
    torch.testing.assert_close(actual, expected, rtol=0, atol=0)
    assert expected.shape == (len(states), 1, 16) and (expected[..., 8:] > 0).all()


def test_mamba_recurrent_step_equals_parallel_scan():
    """select_action (recurrent step, action queue) against the parallel scan over the same 40 decisions: decision k
    executes entry k − k0 of the chunk the scan gives at the last refill k0 = n_action_steps · ⌊k / n_action_steps⌋."""
    torch.manual_seed(0)
    cfg = MambaBilateralConfig(device="cpu", log_k_indices=[], chunk_size=6, n_action_steps=4)
    cfg.input_features = {OBS_STATE: PolicyFeature(FeatureType.STATE, (24,))}
    cfg.output_features = {ACTION: PolicyFeature(FeatureType.ACTION, (16,))}
    policy = get_policy_class("mamba_bilateral")(cfg).eval()
    window = torch.randn(3, 40, 24) * 2  # 40 steps from the episode's start: several scan chunks
    end = torch.full((3,), 39 * cfg.frame_stride * CONTROL_DT)  # s, the last step's time
    parallel = policy.model(window, policy.window_times({OBS_STATE: window, "timestamp": end}))  # (3, 40, 6, 16)
    torch.testing.assert_close(policy.predict_action_chunk({OBS_STATE: window, "timestamp": end}), parallel[:, -1])
    policy.reset()
    recurrent = torch.stack([policy.select_action({OBS_STATE: window[:, t]}) for t in range(40)], dim=1)
    refill = [cfg.n_action_steps * (k // cfg.n_action_steps) for k in range(40)]
    expected = torch.stack([parallel[:, k0, k - k0] for k, k0 in enumerate(refill)], dim=1)
    torch.testing.assert_close(recurrent, expected, rtol=1e-5, atol=1e-5)
    policy.reset()
    torch.testing.assert_close(policy.select_action({OBS_STATE: window[:, 0]}), parallel[:, 0, 0], rtol=1e-5, atol=1e-5)
    assert not any(name.endswith(".a") for name, _ in policy.named_parameters())  # A is fixed
    torch.testing.assert_close(policy.model.block.a[0], torch.tensor([-0.5, -0.2, -0.08, -0.032]))


def test_mamba_padding_steps_leave_the_episode_start_state():
    """A training window reaching before the episode (LeRobot repeats the first frame there, is_pad True) gives at
    its real steps exactly what select_action gives from reset over those steps; unmasked, the prefix leaks in."""
    torch.manual_seed(0)
    cfg = MambaBilateralConfig(device="cpu", log_k_indices=[], sequence_length=12, chunk_size=3, n_action_steps=1)
    cfg.input_features = {OBS_STATE: PolicyFeature(FeatureType.STATE, (24,))}
    cfg.output_features = {ACTION: PolicyFeature(FeatureType.ACTION, (16,))}
    policy = get_policy_class("mamba_bilateral")(cfg).eval()
    n_pad, n_real = 5, 7
    real = torch.randn(2, n_real, 24) * 2
    window = torch.cat([real[:, :1].expand(-1, n_pad, -1), real], dim=1)  # (2, 12, 24) as LeRobot pads it
    pad = torch.arange(12).expand(2, -1) < n_pad
    end = torch.full((2,), (n_real - 1) * cfg.frame_stride * CONTROL_DT)  # s: the last step's time
    batch = {OBS_STATE: window, "timestamp": end, f"{OBS_STATE}_is_pad": pad}
    times = policy.window_times(batch)
    masked = policy.model(window, times, **policy.model_kwargs(batch))[:, n_pad:, 0]  # first action of each chunk
    policy.reset()
    recurrent = torch.stack([policy.select_action({OBS_STATE: real[:, t]}) for t in range(n_real)], dim=1)
    torch.testing.assert_close(masked, recurrent, rtol=1e-5, atol=1e-5)
    torch.testing.assert_close(policy.predict_action_chunk(batch), policy.model(window, times, ~pad)[:, -1])
    assert not torch.allclose(policy.model(window, times)[:, n_pad:, 0], recurrent, atol=1e-3)


def test_log_k_processor_round_trip_and_positive_k(datasets):
    _, pre, post, _ = build("ilbit", datasets["ep"])
    action = torch.cat([torch.linspace(-1, 1, 8), torch.logspace(-2, 1, 8)])[None]  # K 0.01-10 Nm/rad
    normalised = pre({OBS_STATE: torch.zeros(24), ACTION: action})[ACTION]
    assert normalised.abs().max() < 10  # log K and its log-space stats keep targets O(1)
    torch.testing.assert_close(post(normalised), action, rtol=1e-5, atol=1e-6)
    assert (post(torch.randn(100, 16) * 5)[:, 8:] > 0).all()
    names = [step.__class__.__name__ for step in post.steps]
    assert names == ["UnnormalizerProcessorStep", "LogStiffnessProcessorStep", "DeviceProcessorStep"]


def test_log_space_stats_exact_for_order_statistics(datasets):
    stats = datasets["ep"].meta.stats[ACTION]
    log_stats = log_space_stats(stats, list(range(8, 16)))
    torch.testing.assert_close(torch.tensor(log_stats["min"][8:]), torch.tensor(stats["min"][8:]).log())
    torch.testing.assert_close(torch.tensor(log_stats["q99"][8:]), torch.tensor(stats["q99"][8:]).log())
    assert (log_stats["mean"][:8] == stats["mean"][:8]).all() and log_stats["count"] == stats["count"]
    assert (log_stats["std"][8:] > 0).all()


def test_trajectory_pipeline_has_no_log_step(datasets):
    _, pre, post, _ = build("mamba_bilateral", datasets["trajectory"])
    assert "LogStiffnessProcessorStep" not in [s.__class__.__name__ for s in [*pre.steps, *post.steps]]


def test_ilbit_closed_loop_sees_the_training_windows(datasets):
    """select_action's padded history and decision clock reproduce what lerobot-train feeds the model (the state
    window clamped at the episode's start and its timestamp), so the closed loop starts where the demos start."""
    policy, pre, _, windowed = build("ilbit", datasets["ep"])
    policy.eval()
    n = policy.config.n_action_steps
    frames = range(0, 40, policy.config.frame_stride)  # episode 0 starts at frame 0
    online = torch.cat([policy.select_action(pre({OBS_STATE: windowed[t][OBS_STATE][-1]})) for t in frames])
    batches_ = [pre(torch.utils.data.default_collate([windowed[t]])) for t in frames]
    chunks = [policy.predict_action_chunk(b)[0] for b in batches_]  # (chunk_size, 16) each
    # decision k executes entry k mod n of the chunk predicted at the last refill, decision n ⌊k / n⌋
    offline = torch.stack([chunks[n * (k // n)][k % n] for k in range(len(frames))])
    torch.testing.assert_close(online, offline)
    assert chunks[0].ne(chunks[n]).any()  # the model does read the window


def test_push_to_hub_up_to_the_network_and_load_back(datasets, tmp_path, monkeypatch):
    """policy.push_to_hub and the processors' push_to_hub (LeRobot's HubMixin) with HfApi faked by a local
    folder per repo; loading from that folder gives the same actions."""
    import lerobot.utils.hub

    hub = tmp_path / "hub"
    uploads = []

    class FakeApi:
        def __init__(self, *args, **kwargs):
            pass

        def create_repo(self, repo_id, **kwargs):
            return SimpleNamespace(repo_id=repo_id)

        def upload_folder(self, repo_id, folder_path, **kwargs):
            uploads.append((repo_id, sorted(p.name for p in folder_path.iterdir())))
            shutil.copytree(folder_path, hub / repo_id, dirs_exist_ok=True)
            return SimpleNamespace(repo_url=SimpleNamespace(url=f"https://hub.invalid/{repo_id}"))

    monkeypatch.setattr(lerobot.utils.hub, "HfApi", FakeApi)
    torch.manual_seed(0)
    policy, pre, post, windowed = build("mamba_bilateral", datasets["ep"])
    train(policy, batches(windowed, pre, n=2), steps=5)
    for part in (policy, pre, post):
        part.push_to_hub("me/mamba_ep")
    assert [repo for repo, _ in uploads] == ["me/mamba_ep"] * 3
    assert "model.safetensors" in uploads[0][1] and "policy_postprocessor.json" in uploads[2][1]

    loaded = get_policy_class("mamba_bilateral").from_pretrained(hub / "me/mamba_ep")
    loaded_pre, loaded_post = make_pre_post_processors(loaded.config, pretrained_path=str(hub / "me/mamba_ep"))
    states = [datasets["ep"][i][OBS_STATE][None] for i in range(0, 40, 2)]
    expected = rollout(policy.eval(), pre, post, states)
    torch.testing.assert_close(rollout(loaded, loaded_pre, loaded_post, states), expected, rtol=0, atol=0)


def test_ilbit_select_action_queues_history_and_reset_clears(datasets):
    policy, pre, post, _ = build("ilbit", datasets["trajectory"])
    policy.eval()
    state = pre({OBS_STATE: torch.randn(24)})
    policy.select_action(state)
    policy.select_action(state)
    assert len(policy._history) == policy.config.n_obs_steps
    policy.reset()
    assert len(policy._history) == 0
    assert post(policy.select_action(state)).shape == (1, 24)


@pytest.mark.parametrize("action_space", ["trajectory", "ep"])
def test_motion_copy_replays_and_survives_save_load(action_space, datasets, tmp_path):
    dataset = datasets[action_space]
    cfg = MotionCopyConfig(
        device="cpu", push_to_hub=False, dataset_repo_id=dataset.repo_id, dataset_root=str(dataset.root),
        episode_index=1, frame_stride=4,
    )
    policy = make_policy(cfg, ds_meta=dataset.meta)
    pre, post = make_pre_post_processors(cfg, dataset_stats=dataset.meta.stats)
    start = dataset.meta.episodes["dataset_from_index"][1]
    states = [torch.zeros(1, 24)] * 60
    replay = rollout(policy, pre, post, states)[:, 0]
    recorded = torch.stack([dataset[start + min(4 * (k + 1), 199)][ACTION] for k in range(60)])
    torch.testing.assert_close(replay, recorded)
    assert not list(policy.parameters())

    policy.save_pretrained(tmp_path)
    loaded = get_policy_class("motion_copy").from_pretrained(tmp_path)
    torch.testing.assert_close(rollout(loaded, pre, post, states)[:, 0], recorded)
    assert loaded.config.replay_length == 50

