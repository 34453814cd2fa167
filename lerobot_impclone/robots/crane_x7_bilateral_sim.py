"""Robot `crane_x7_bilateral_sim`: a thin LeRobot adapter over `lerobot_impclone.sim.BilateralSim`.

The simulation is shared with the `ep_operator` teleoperator through the module-level registry `SIMS`, keyed by
the configs' `sim_key`: the robot creates it on `connect` and removes it on `disconnect`; the teleop looks it up
lazily on each `get_action` (lerobot-record 0.6.1 connects the teleop first).

How lerobot-record stores DESIGN.md's demonstration layout: it names the dataset's action after
`robot.action_features` and fills it from the teleop's action dict, then passes that whole dict to
`robot.send_action`. In "record" mode the robot therefore declares the leader's [θ, ω, τ̂] (what the teleop reads
off the leader at the frame's instant) as its action features, while its actuator consumes the operator's torque
`jX.tau_h` that the same dict carries. observation.state = the follower's [θ, ω, τ̂].
"""

from __future__ import annotations

import numpy as np
from lerobot.robots.robot import Robot
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from lerobot_impclone.constants import CONTROL_DT, EP_ACTION_NAMES, TRAJECTORY_NAMES, names
from lerobot_impclone.envs.crane_x7_env import execute_tick
from lerobot_impclone.sim import BilateralSim, SimConfig

from .config_crane_x7_bilateral_sim import CraneX7BilateralSimConfig

TAU_H_NAMES = names("tau_h")  # the operator's torque on the leader, Nm
ACTION_NAMES = {"record": TRAJECTORY_NAMES, "ep": EP_ACTION_NAMES, "trajectory": TRAJECTORY_NAMES}
SIMS: dict[str, BilateralSim] = {}


def shared_sim(sim_key: str) -> BilateralSim:
    """The simulation a connected `crane_x7_bilateral_sim` robot registered under `sim_key`."""
    try:
        return SIMS[sim_key]
    except KeyError:
        raise RuntimeError(
            f"no simulation under sim_key {sim_key!r}: connect a crane_x7_bilateral_sim robot with that sim_key"
        ) from None


def state_dict(state: tuple[np.ndarray, np.ndarray, np.ndarray]) -> dict[str, float]:
    """(θ, ω, τ̂), each (8,), → {"j1.pos": ..., "gripper.tau": ...}."""
    return dict(zip(TRAJECTORY_NAMES, np.concatenate(state).tolist(), strict=True))


def _vector(action: dict, keys: list[str]) -> np.ndarray:
    missing = [k for k in keys if k not in action]
    if missing:
        raise KeyError(f"action lacks {missing}")
    return np.array([action[k] for k in keys], dtype=np.float64)


class CraneX7BilateralSim(Robot):
    """The simulated bilateral pair; the action depends on `config.mode` (see the config's docstring)."""

    config_class = CraneX7BilateralSimConfig
    name = "crane_x7_bilateral_sim"

    def __init__(self, config: CraneX7BilateralSimConfig):
        super().__init__(config)
        self.config = config
        self.cameras: dict = {}  # lerobot-record sizes its image writers by len(robot.cameras)
        self.ticks_per_action = round(1.0 / (config.fps * CONTROL_DT))
        if self.ticks_per_action < 1 or abs(self.ticks_per_action * config.fps * CONTROL_DT - 1.0) > 1e-9:
            raise ValueError(f"fps {config.fps} must divide the 500 Hz control rate")
        self._sim: BilateralSim | None = None

    @property
    def observation_features(self) -> dict:
        return dict.fromkeys(TRAJECTORY_NAMES, float)

    @property
    def action_features(self) -> dict:
        return dict.fromkeys(ACTION_NAMES[self.config.mode], float)

    @property
    def is_connected(self) -> bool:
        return self._sim is not None

    @property
    def is_calibrated(self) -> bool:
        return True

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        cfg = self.config
        if cfg.sim_key in SIMS:
            raise RuntimeError(f"sim_key {cfg.sim_key!r} is already in use by another robot")
        sim_cfg = SimConfig(task=cfg.task, board_offset=cfg.board_offset, kp_scale=cfg.kp_scale)
        sim = BilateralSim(sim_cfg, seed=cfg.seed)
        sim.reset(seed=cfg.seed)
        self._sim = SIMS[cfg.sim_key] = sim

    def calibrate(self) -> None:
        """Nothing to calibrate in simulation."""

    def configure(self) -> None:
        """Nothing to configure in simulation."""

    @check_if_not_connected
    def get_observation(self) -> dict[str, float]:
        return state_dict(self._sim.follower_state())

    @check_if_not_connected
    def send_action(self, action: dict) -> dict[str, float]:
        """Hold `action` for `ticks_per_action` control ticks; return the values that drove the simulation."""
        mode = self.config.mode
        keys = TAU_H_NAMES if mode == "record" else ACTION_NAMES[mode]
        values = _vector(action, keys)
        for _ in range(self.ticks_per_action):
            if mode == "record":
                self._sim.tick_demo(values)
            else:
                execute_tick(self._sim, mode, values)
        return dict(zip(keys, values.tolist(), strict=True))

    @check_if_not_connected
    def disconnect(self) -> None:
        SIMS.pop(self.config.sim_key, None)
        self._sim = None
