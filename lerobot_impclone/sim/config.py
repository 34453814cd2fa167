"""Configuration of the simulated CRANE-X7 bilateral pair (SI units throughout)."""

from dataclasses import dataclass


@dataclass
class SimConfig:
    """Settings of one simulated bilateral pair and its scene.

    task: scene name; only "wipe" (table, whiteboard, cleaner in the follower's gripper) exists so far.
    board_offset: whiteboard height offset from the demonstration height, m (-0.10 ... +0.10, positive = higher).
    kp_scale: scale s of the follower's position gain Kp in trajectory replay (the paper's 0.5, 0.75, 1); the
        velocity gain Kd scales with sqrt(s) so that the replay loop keeps its damping ratio.
    physics_dt: MuJoCo time step, s (<= 1 ms).
    control_dt: bilateral control period, s (2 ms, the dataset frame period); a multiple of physics_dt.
    init_noise: standard deviation of the initial joint-angle noise drawn from the reset seed, rad.
    """

    task: str = "wipe"
    board_offset: float = 0.0
    kp_scale: float = 1.0
    physics_dt: float = 0.001
    control_dt: float = 0.002
    init_noise: float = 0.01

    def __post_init__(self) -> None:
        if self.task != "wipe":
            raise ValueError(f"unknown task {self.task!r}; only 'wipe' exists")
        if not -0.10 - 1e-9 <= self.board_offset <= 0.10 + 1e-9:
            raise ValueError(f"board_offset {self.board_offset} m is outside -0.10 ... +0.10 m")
        if self.physics_dt > 0.001 + 1e-12:
            raise ValueError("physics_dt must be <= 1 ms")
        ratio = self.control_dt / self.physics_dt
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError("control_dt must be a whole multiple of physics_dt")

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return round(self.control_dt / self.physics_dt)
