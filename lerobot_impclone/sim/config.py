"""Configuration of the simulated CRANE-X7 bilateral pair (SI units throughout)."""

from dataclasses import dataclass

EP_INJECTIONS = ("hand", "reference")
HAND_DAMPING_MU = 0.2  # s: the virtual operator's lambda-model damping D_h = MU K_h (sim/operator.py)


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
    ep_injection: where EP execution puts tau_human_est = K_eq (theta_eq - theta_l) - D_eq omega_l on the leader:
        "hand" (default): on the leader's joints exactly where the operator's hand acted in the demonstration, so the
            DOB/RFOB and the force channel treat it as they treated the operator (DESIGN.md: demonstration and
            execution differ only in where the human torque comes from). At rest theta_l = theta_f and the follower
            presses with tau_human_est: a spring of stiffness K_eq around theta_eq.
        "reference": the paper's equation read literally: added to the leader's tau_ref, inside the DOB loop. The
            leader then leads the follower by tau_human_est / (J Kp), so K_eq acts in series with J Kp (J2: 22
            Nm/rad) and a replay presses softer than its demonstration (e.g. 27 % at K = 8 Nm/rad on J2).
    ep_damping_mu: the execution-time damping is D = D_eq + ep_damping_mu K_eq, Nm s/rad. D_eq is the paper's
        constant per joint (constants.D_EQ); the second term replaces the lambda-model damping (D = mu K, which the
        paper cites) that the operator's hand contributed during the demonstrations and that the estimator, which
        outputs K only, does not see. Default: the virtual operator's own mu (HAND_DAMPING_MU, 0.2 s). 0 gives the
        paper's constant D_eq alone; at the nominal board height the EP replay of a wiping demo then presses ~25 %
        less than the demonstration (docs/results.md), because the unheld leader is underdamped.
    """

    task: str = "wipe"
    board_offset: float = 0.0
    kp_scale: float = 1.0
    physics_dt: float = 0.001
    control_dt: float = 0.002
    init_noise: float = 0.01
    ep_injection: str = "hand"
    ep_damping_mu: float = HAND_DAMPING_MU

    def __post_init__(self) -> None:
        if self.task != "wipe":
            raise ValueError(f"unknown task {self.task!r}; only 'wipe' exists")
        if not -0.10 - 1e-9 <= self.board_offset <= 0.10 + 1e-9:
            raise ValueError(f"board_offset {self.board_offset} m is outside -0.10 ... +0.10 m")
        if self.physics_dt > 0.001 + 1e-12:
            raise ValueError("physics_dt must be <= 1 ms")
        if self.ep_injection not in EP_INJECTIONS:
            raise ValueError(f"ep_injection must be one of {EP_INJECTIONS}, got {self.ep_injection!r}")
        if self.ep_damping_mu < 0:
            raise ValueError(f"ep_damping_mu must be >= 0 s, got {self.ep_damping_mu}")
        ratio = self.control_dt / self.physics_dt
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError("control_dt must be a whole multiple of physics_dt")

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return round(self.control_dt / self.physics_dt)
