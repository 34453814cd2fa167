"""Config of the teleoperator type `ep_operator` (`--teleop.type=ep_operator`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators.config import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("ep_operator")
@dataclass
class EPOperatorConfig(TeleoperatorConfig):
    """The virtual equilibrium-point operator holding the simulated leader.

    task: the operator's plan, "wipe".
    seed: seed of the first trial (plan variation, tremor); trial n uses seed + n.
    duration: length of one trial's plan, s (None: the operator model's default, 15 s for wiping).
    sim_key: the `crane_x7_bilateral_sim` robot's sim_key whose simulation this operator acts on.
    """

    task: str = "wipe"
    seed: int = 0
    duration: float | None = None
    sim_key: str = "default"
