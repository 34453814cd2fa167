"""Config of the robot type `crane_x7_bilateral_sim` (`--robot.type=crane_x7_bilateral_sim`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.robots.config import RobotConfig

ROBOT_MODES = ("record", "ep", "trajectory")


@RobotConfig.register_subclass("crane_x7_bilateral_sim")
@dataclass
class CraneX7BilateralSimConfig(RobotConfig):
    """The simulated CRANE-X7 bilateral pair as a LeRobot robot.

    mode: what `send_action` executes, and so what the action is:
        "record": the virtual operator's torque on the leader (`j1.tau_h` ... from the `ep_operator` teleop);
            the declared action_features are the leader's [θ, ω, τ̂] that the teleop reports, so lerobot-record
            stores the DESIGN.md demonstration action;
        "ep": [θ_eq (rad), K_eq (Nm/rad)] (16) into the leader's human-torque reconstruction;
        "trajectory": [θ (rad), ω (rad/s), τ (Nm)] (24) replayed into the follower.
    task: scene, "wipe".
    board_offset: whiteboard height offset, m (positive = higher).
    kp_scale: follower Kp scale in trajectory execution.
    seed: seed of the simulation's first reset (initial-pose noise).
    fps: rate at which `send_action` is called (lerobot-record's --dataset.fps); each call advances the
        simulation by round(1 / (fps · 2 ms)) control ticks, holding the action. 500 = one tick per action.
    sim_key: name under which the simulation is shared with the `ep_operator` teleop (same key on both).
    """

    mode: str = "record"
    task: str = "wipe"
    board_offset: float = 0.0
    kp_scale: float = 1.0
    seed: int = 0
    fps: int = 500
    sim_key: str = "default"

    def __post_init__(self):
        super().__post_init__()
        if self.mode not in ROBOT_MODES:
            raise ValueError(f"mode must be one of {ROBOT_MODES}, got {self.mode!r}")
