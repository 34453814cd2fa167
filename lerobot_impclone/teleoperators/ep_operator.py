"""Teleoperator `ep_operator`: the virtual EP operator (`lerobot_impclone.sim.WipeOperator`) as a LeRobot device.

It acts on the simulation a `crane_x7_bilateral_sim` robot shares under the same `sim_key` (looked up lazily,
since lerobot-record connects the teleop before the robot). Each `get_action` reads the leader at the current
instant and returns the leader's [θ, ω, τ̂] (the demonstration action lerobot-record stores) together with the
operator's torque τ_h = K_h(θ_h_eq − θ_l) − D_h ω_l as `jX.tau_h` (what the robot's actuator applies).

Episodes: LeRobot gives devices no episode-reset hook, so the operator runs trials back to back: once its plan is
over (sim time ≥ the plan's duration) it resets the shared scene and starts trial n + 1 with seed `seed + n + 1`.
"""

from __future__ import annotations

import numpy as np
from lerobot.teleoperators.teleoperator import Teleoperator
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from lerobot_impclone.constants import TRAJECTORY_NAMES
from lerobot_impclone.robots.crane_x7_bilateral_sim import TAU_H_NAMES, shared_sim, state_dict
from lerobot_impclone.sim import WipeOperator

from .config_ep_operator import EPOperatorConfig

OPERATORS = {"wipe": WipeOperator}  # task -> operator model


class EPOperator(Teleoperator):
    """The virtual EP operator on the shared simulated leader."""

    config_class = EPOperatorConfig
    name = "ep_operator"

    def __init__(self, config: EPOperatorConfig):
        super().__init__(config)
        self.config = config
        self.trial = 0
        self._operator: WipeOperator | None = None

    @property
    def action_features(self) -> dict:
        return dict.fromkeys(TRAJECTORY_NAMES + TAU_H_NAMES, float)

    @property
    def feedback_features(self) -> dict:
        return {}

    @property
    def is_connected(self) -> bool:
        return self._operator is not None

    @property
    def is_calibrated(self) -> bool:
        return True

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        self.trial = 0
        self._operator = OPERATORS[self.config.task](seed=self.config.seed)

    def calibrate(self) -> None:
        """Nothing to calibrate."""

    def configure(self) -> None:
        """Nothing to configure."""

    @check_if_not_connected
    def get_action(self) -> dict[str, float]:
        sim = shared_sim(self.config.sim_key)
        if sim.time >= self._operator.duration:
            self.trial += 1
            seed = self.config.seed + self.trial
            sim.reset(seed=seed)
            self._operator = OPERATORS[self.config.task](seed=seed)
        theta, omega, tau_hat = sim.leader_state()
        tau_h = np.asarray(self._operator.torque(sim.time, theta, omega), dtype=np.float64)
        return {**state_dict((theta, omega, tau_hat)), **dict(zip(TAU_H_NAMES, tau_h.tolist(), strict=True))}

    def send_feedback(self, feedback: dict) -> None:
        """The virtual operator takes no feedback (it reads the leader directly)."""

    @check_if_not_connected
    def disconnect(self) -> None:
        self._operator = None
