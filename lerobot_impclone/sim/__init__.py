"""Simulated CRANE-X7 bilateral pair in MuJoCo: our own MJCF, the wiping scene, the EP operator, demo recording.

NumPy + MuJoCo only (no LeRobot, gymnasium or torch), so it can be tested alone.

    cfg = SimConfig(task="wipe", board_offset=0.0, kp_scale=1.0, physics_dt=0.001, control_dt=0.002)
    sim = BilateralSim(cfg, seed=0)
    op = WipeOperator(seed=0, duration=15.0)
    ep = record_demo(sim, op)          # dict of (T, 8) / (T,) arrays at 500 Hz

Execution modes, one 2 ms tick each: sim.tick_demo(tau_h), sim.tick_ep(theta_eq, k_eq),
sim.tick_trajectory(theta_cmd, omega_cmd, tau_cmd); states via sim.leader_state(), sim.follower_state()
(theta rad, omega rad/s, tau_hat Nm = RFOB external-torque estimates), sim.contact_force() N, sim.render().
"""

from lerobot_impclone.sim.bilateral import BilateralSim
from lerobot_impclone.sim.config import SimConfig
from lerobot_impclone.sim.operator import WipeOperator
from lerobot_impclone.sim.record import record_demo

__all__ = ["BilateralSim", "SimConfig", "WipeOperator", "record_demo"]
