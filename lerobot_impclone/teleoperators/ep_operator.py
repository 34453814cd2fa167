"""Teleoperator `ep_operator`: the virtual EP operator (`lerobot_impclone.sim.WipeOperator`) as a LeRobot device.

It acts on the simulation a `crane_x7_bilateral_sim` robot shares under the same `sim_key` (looked up lazily,
since lerobot-record connects the teleop before the robot). Each `get_action` reads the leader at the current
instant and returns the leader's sensed [θ, ω, τ̂] (the demonstration action lerobot-record stores) together with
the operator's torque τ_h = K_h(θ_h_eq − θ_l) − D_h ω_l as `jX.tau_h` (what the robot's actuator applies); as in
`record_demo`, the hand feels the leader's true state and sees the scene's board height.

Episodes: LeRobot gives devices no episode-reset hook, so the operator runs trials back to back: trial 0 starts on
the first `get_action`; once a plan is over (sim time ≥ its duration) the operator resets the shared scene and
starts trial n + 1 with seed `seed + n + 1`.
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
        self.trial = -1  # no trial started yet
        self._operator: WipeOperator | None = None
        self._connected = False

    @property
    def action_features(self) -> dict:
        return dict.fromkeys(TRAJECTORY_NAMES + TAU_H_NAMES, float)

    @property
    def feedback_features(self) -> dict:
        return {}

    @property
    def is_connected(self) -> bool:
        return self._connected

    @property
    def is_calibrated(self) -> bool:
        return True

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        self.trial = -1
        self._connected = True

    def calibrate(self) -> None:
        """Nothing to calibrate."""

    def configure(self) -> None:
        """Nothing to configure."""

    @check_if_not_connected
    def get_action(self) -> dict[str, float]:
        sim = shared_sim(self.config.sim_key)
        if self._operator is None or sim.time >= self._operator.duration:
            self._start_trial(sim)
        tau_h = np.asarray(self._operator.torque(sim.time, *sim.true_leader_state()), dtype=np.float64)
        return {**state_dict(sim.leader_state()), **dict(zip(TAU_H_NAMES, tau_h.tolist(), strict=True))}

    def _start_trial(self, sim) -> None:
        self.trial += 1
        seed = self.config.seed + self.trial
        if self.trial > 0:
            sim.reset(seed=seed)
        duration = {} if self.config.duration is None else {"duration": self.config.duration}
        self._operator = OPERATORS[self.config.task](seed=seed, board_offset=sim.cfg.board_offset, **duration)

    def send_feedback(self, feedback: dict) -> None:
        """The virtual operator takes no feedback (it reads the leader directly)."""

    @check_if_not_connected
    def disconnect(self) -> None:
        self._operator = None
        self._connected = False
