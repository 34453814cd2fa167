"""LeRobot env config `crane_x7` (`--env.type=crane_x7`) for the gymnasium env in `crane_x7_env.py`."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_IMAGES, OBS_STATE

from lerobot_impclone.constants import CONTROL_DT, N_JOINTS

ENV_PACKAGE = "lerobot_impclone.envs"
ENV_IDS = {"wipe": "impclone/CraneX7Wipe-v0"}  # task -> gymnasium id (registered in envs/__init__.py)
# CraneX7EnvConfig fields passed through unchanged to `CraneX7Env.__init__`.
ENV_KWARGS = (
    "board_offset", "action_space", "decision_period_ticks", "kp_scale", "seed", "obs_type", "render_mode",
    "render_width", "render_height", "success_min_contact_s", "success_min_contact_fraction",
    "success_force_min", "success_force_max",
)
ACTION_DIMS = {"ep": 2 * N_JOINTS, "ep_task": 8, "trajectory": 3 * N_JOINTS}  # [θ_eq, K_eq] / [x_eq, K] / [θ, ω, τ]


@EnvConfig.register_subclass("crane_x7")
@dataclass
class CraneX7EnvConfig(EnvConfig):
    """The simulated CRANE-X7 bilateral pair as a LeRobot eval/train env.

    task: scene, "wipe".
    board_offset: whiteboard height offset, m (positive = higher; -0.10 ... +0.10).
    action_space: "ep" (16-D [θ_eq rad, K_eq Nm/rad] into the leader's human-torque reconstruction), "ep_task"
        (8-D [x_eq m (3), gripper θ_eq rad, K N/m (3), gripper K Nm/rad], the task-space reconstruction) or
        "trajectory" (24-D [θ rad, ω rad/s, τ Nm] replayed into the follower).
    decision_period_ticks: 2 ms control ticks per env step (one step = one policy decision, the action held
        meanwhile). Default 5: 10 ms, 100 Hz. `fps` is derived from it (1 / (ticks · 2 ms)).
    episode_length: env steps per episode (decisions); 1500 × 10 ms = 15 s.
    kp_scale: follower Kp scale in trajectory execution (the paper's 0.5 / 0.75 / 1).
    seed: seed of an env's first reset when lerobot-eval passes none.
    obs_type: "agent_pos" (follower [θ, ω, τ̂] only) or "pixels_agent_pos" (plus a rendered "top" image).
    render_width, render_height: offscreen render size, pixels.
    success_*: thresholds of the wipe success test (`crane_x7_env.ContactWindow`): contact window of at least
        `success_min_contact_s` s, in contact for `success_min_contact_fraction` of it, F_avg within
        [success_force_min, success_force_max] N.
    """

    task: str | None = "wipe"
    fps: int = 100
    board_offset: float = 0.0
    action_space: str = "ep"
    decision_period_ticks: int = 5
    episode_length: int = 1500
    kp_scale: float = 1.0
    seed: int = 0
    obs_type: str = "agent_pos"
    render_mode: str = "rgb_array"
    render_width: int = 320
    render_height: int = 240
    success_min_contact_s: float = 1.0
    success_min_contact_fraction: float = 0.9
    success_force_min: float = 1.0
    success_force_max: float = 20.0
    features: dict[str, PolicyFeature] = field(default_factory=dict)
    features_map: dict[str, str] = field(
        default_factory=lambda: {ACTION: ACTION, "agent_pos": OBS_STATE, "pixels/top": f"{OBS_IMAGES}.top"}
    )

    def __post_init__(self):
        if self.task not in ENV_IDS:
            raise ValueError(f"unknown task {self.task!r}; known: {sorted(ENV_IDS)}")
        if self.action_space not in ACTION_DIMS:
            raise ValueError(f"action_space must be one of {sorted(ACTION_DIMS)}, got {self.action_space!r}")
        if self.decision_period_ticks < 1:
            raise ValueError("decision_period_ticks must be >= 1")
        self.fps = round(1.0 / (self.decision_period_ticks * CONTROL_DT))
        self.features = {
            ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(ACTION_DIMS[self.action_space],)),
            "agent_pos": PolicyFeature(type=FeatureType.STATE, shape=(3 * N_JOINTS,)),
        }
        if self.obs_type == "pixels_agent_pos":
            self.features["pixels/top"] = PolicyFeature(
                type=FeatureType.VISUAL, shape=(self.render_height, self.render_width, 3)
            )

    @property
    def package_name(self) -> str:
        return ENV_PACKAGE

    @property
    def gym_id(self) -> str:
        return ENV_IDS[self.task]

    @property
    def gym_kwargs(self) -> dict:
        return {"max_episode_steps": self.episode_length, **{name: getattr(self, name) for name in ENV_KWARGS}}
