"""Gymnasium env over the simulated CRANE-X7 bilateral pair (imports only gymnasium, numpy and the sim).

One env step is one policy decision: the env holds the action for `decision_period_ticks` control ticks of 2 ms
(default 5 ticks = 10 ms, 100 Hz decisions), then observes. Three action spaces:

- "ep": a = [θ_eq (8, rad), K_eq (8, Nm/rad)], executed by the leader's actuator as the human-torque
  reconstruction τ_human_est = K_eq(θ_eq − θ_l) − D_eq ω_l inside the ordinary bilateral loop (`sim.tick_ep`).
- "ep_task": a = [x_eq (3, m), gripper θ_eq (rad), K_xyz (3, N/m), gripper K (Nm/rad)], the task-space EP
  (`lerobot_impclone.ep.task_space`) executed as the task-space reconstruction at tool_center (`sim.tick_ep_task`).
- "trajectory": a = [θ (8, rad), ω (8, rad/s), τ (8, Nm)], the leader-side references a trajectory policy or
  Motion Copy replays into the follower alone (`sim.tick_trajectory`).

Observation: {"agent_pos": follower [θ, ω, τ̂] (24,) float32} (LeRobot maps it to `observation.state`), plus
{"pixels": {"top": (H, W, 3) uint8}} when obs_type = "pixels_agent_pos".

Success (wipe): `ContactWindow` below, evaluated on every control tick of the episode so far; `info` carries
"is_success", "contact_force" (N, at the observation instant) and "f_avg" (N) on every step. Reward: 1 for a step
that ends in contact, else 0 (lerobot-eval only sums it; the force metrics are the real evaluation).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lerobot_impclone.constants import CONTROL_DT, N_JOINTS
from lerobot_impclone.sim import BilateralSim, SimConfig

CONTACT_THRESHOLD_N = 0.5  # DESIGN.md: the tool is in contact while the normal force exceeds this
TASK_DESCRIPTIONS = {"wipe": "wipe the board"}

# Action bounds (generous; the sim's torque limits are what really bound the motion).
THETA_BOUND = 2 * np.pi  # rad
OMEGA_BOUND = 10.0  # rad/s
TAU_BOUND = 11.0  # Nm, just above the XM540's 10.6 Nm stall torque
K_EQ_MAX = 100.0  # Nm/rad, far above a human operator's joint stiffness seen through the leader
X_BOUND = 1.0  # m, beyond the arm's reach from its base
K_TASK_MAX = 2000.0  # N/m, far above a hand's light hold of the leader at the tool
ACTION_SPACES = ("ep", "ep_task", "trajectory")


def execute_tick(sim: BilateralSim, action_space: str, action: np.ndarray) -> None:
    """Run one 2 ms control tick of `sim` under an "ep" (16,), "ep_task" (8,) or "trajectory" (24,) action."""
    n = N_JOINTS
    if action_space == "ep":
        sim.tick_ep(action[:n], action[n:])
    elif action_space == "ep_task":
        sim.tick_ep_task(action[:3], action[4:7], action[3], action[7])
    else:
        sim.tick_trajectory(action[:n], action[n : 2 * n], action[2 * n :])


class ContactWindow:
    """Streaming contact statistics over one episode, in DESIGN.md's terms (threshold 0.5 N).

    The contact window runs from the first to the last tick with force above the threshold; F_avg is the mean
    force over that window. The episode counts as a success while
      - the window lasts at least `min_contact_s`,
      - the tool stays in contact for at least `min_contact_fraction` of the window's ticks, and
      - F_avg lies in [force_min, force_max] (N).
    """

    def __init__(self, min_contact_s: float, min_contact_fraction: float, force_min: float, force_max: float):
        self.min_contact_s = min_contact_s
        self.min_contact_fraction = min_contact_fraction
        self.force_min = force_min
        self.force_max = force_max
        self.reset()

    def reset(self) -> None:
        self._started = False
        self._ticks = self._contacts = 0  # since the first contact
        self._force_sum = 0.0
        self._window = (0, 0, 0.0)  # (ticks, contact ticks, force sum) up to the last contact

    def update(self, force: float) -> None:
        """Add one control tick's tool-board normal force, N."""
        in_contact = force > CONTACT_THRESHOLD_N
        self._started |= in_contact
        if not self._started:
            return
        self._ticks += 1
        self._contacts += in_contact
        self._force_sum += force
        if in_contact:
            self._window = (self._ticks, self._contacts, self._force_sum)

    @property
    def f_avg(self) -> float:
        """Mean normal force over the contact window, N (0 before any contact)."""
        ticks, _, force_sum = self._window
        return force_sum / ticks if ticks else 0.0

    @property
    def is_success(self) -> bool:
        ticks, contacts, _ = self._window
        return (
            ticks * CONTROL_DT >= self.min_contact_s
            and contacts >= self.min_contact_fraction * ticks
            and self.force_min <= self.f_avg <= self.force_max
        )


class CraneX7Env(gym.Env):
    """The bilateral pair in its scene, driven by EP or trajectory actions (see the module docstring).

    Args:
        task: scene, "wipe".
        board_offset: whiteboard height offset, m (positive = higher).
        action_space: "ep" (16-D), "ep_task" (8-D) or "trajectory" (24-D).
        decision_period_ticks: control ticks (2 ms each) per env step.
        kp_scale: follower Kp scale in trajectory execution.
        seed: seed of the first reset when `reset` gets none (initial-pose noise).
        obs_type: "agent_pos" or "pixels_agent_pos".
        render_mode: "rgb_array" (offscreen MuJoCo; set MUJOCO_GL=egl or osmesa when headless).
        render_width, render_height: image size, pixels.
        success_*: the `ContactWindow` thresholds.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        task: str = "wipe",
        board_offset: float = 0.0,
        action_space: str = "ep",
        decision_period_ticks: int = 5,
        kp_scale: float = 1.0,
        seed: int = 0,
        obs_type: str = "agent_pos",
        render_mode: str | None = "rgb_array",
        render_width: int = 320,
        render_height: int = 240,
        success_min_contact_s: float = 1.0,
        success_min_contact_fraction: float = 0.9,
        success_force_min: float = 1.0,
        success_force_max: float = 20.0,
    ):
        if action_space not in ACTION_SPACES:
            raise ValueError(f"action_space must be one of {ACTION_SPACES}, got {action_space!r}")
        if decision_period_ticks < 1:
            raise ValueError("decision_period_ticks must be >= 1")
        if obs_type not in ("agent_pos", "pixels_agent_pos"):
            raise ValueError(f"obs_type must be 'agent_pos' or 'pixels_agent_pos', got {obs_type!r}")
        self.task = task
        self.task_description = TASK_DESCRIPTIONS[task]
        self.action_mode = action_space
        self.decision_period_ticks = decision_period_ticks
        self.obs_type = obs_type
        self.render_mode = render_mode
        self.render_size = (render_width, render_height)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / (decision_period_ticks * CONTROL_DT))}
        self._seed = seed
        self._sim = BilateralSim(SimConfig(task=task, board_offset=board_offset, kp_scale=kp_scale), seed=seed)
        self._contact = ContactWindow(
            success_min_contact_s, success_min_contact_fraction, success_force_min, success_force_max
        )

        n = N_JOINTS
        if action_space == "ep":
            low = np.r_[np.full(n, -THETA_BOUND), np.zeros(n)]
            high = np.r_[np.full(n, THETA_BOUND), np.full(n, K_EQ_MAX)]
        elif action_space == "ep_task":
            low = np.r_[np.full(3, -X_BOUND), -THETA_BOUND, np.zeros(4)]
            high = np.r_[np.full(3, X_BOUND), THETA_BOUND, np.full(3, K_TASK_MAX), K_EQ_MAX]
        else:
            bound = np.r_[np.full(n, THETA_BOUND), np.full(n, OMEGA_BOUND), np.full(n, TAU_BOUND)]
            low, high = -bound, bound
        self.action_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        obs = {"agent_pos": spaces.Box(-np.inf, np.inf, (3 * n,), dtype=np.float32)}
        if obs_type == "pixels_agent_pos":
            obs["pixels"] = spaces.Dict(
                {"top": spaces.Box(0, 255, (render_height, render_width, 3), dtype=np.uint8)}
            )
        self.observation_space = spaces.Dict(obs)

    def _observation(self) -> dict:
        obs = {"agent_pos": np.concatenate(self._sim.follower_state()).astype(np.float32)}
        if self.obs_type == "pixels_agent_pos":
            obs["pixels"] = {"top": self.render()}
        return obs

    def _info(self) -> dict:
        return {
            "is_success": self._contact.is_success,
            "contact_force": float(self._sim.contact_force()),
            "f_avg": self._contact.f_avg,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is None:
            seed, self._seed = self._seed, None  # the configured seed serves the first reset only
        self._sim.reset(seed=seed)
        self._contact.reset()
        return self._observation(), self._info()

    def step(self, action: np.ndarray):
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(f"expected an action of shape {self.action_space.shape}, got {action.shape}")
        for _ in range(self.decision_period_ticks):
            execute_tick(self._sim, self.action_mode, action)
            self._contact.update(float(self._sim.contact_force()))
        info = self._info()
        reward = float(info["contact_force"] > CONTACT_THRESHOLD_N)
        return self._observation(), reward, False, False, info

    def render(self) -> np.ndarray:
        """Offscreen RGB frame, (render_height, render_width, 3) uint8."""
        width, height = self.render_size
        return self._sim.render(width, height)
