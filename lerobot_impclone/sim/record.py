"""Record a bilateral demonstration: the virtual operator drives the leader, everything sampled at 500 Hz."""

import numpy as np

from lerobot_impclone.sim.bilateral import BilateralSim
from lerobot_impclone.sim.operator import WipeOperator


def record_demo(sim: BilateralSim, op: WipeOperator, reset: bool = True) -> dict[str, np.ndarray]:
    """Run one demonstration of op.duration s and return its arrays, one row per 2 ms control tick.

    Keys: "leader_theta", "leader_omega", "leader_tau", "follower_theta", "follower_omega", "follower_tau" (T, 8)
    (rad, rad/s, Nm; tau = RFOB external-torque estimates), "truth_k" (T, D) and "truth_theta_eq" (T, D) (the
    operator's K_h, theta_h_eq in its plan's space: D = 8 joints, Nm/rad and rad, for WipeOperator; D = 4, x y z in
    N/m and m then the gripper, for TaskSpaceWipeOperator), "contact_force" (T,) N (true tool-board normal force),
    "time" (T,) s and "phase" (T,) int (0 reach, 1 press/wipe, 2 lift). Row k holds the states sensed at time[k] and the operator's
    plan at that time, which then acts for the next tick. The operator's hand feels the leader's true state.
    reset: start from sim.reset() (home pose); False continues from the current state.
    """
    if reset:
        sim.reset()
    n = int(round(op.duration / sim.cfg.control_dt))
    n_dof = len(op.plan(0.0)[0])
    out = {key: np.zeros((n, 8)) for key in ("leader_theta", "leader_omega", "leader_tau", "follower_theta",
                                              "follower_omega", "follower_tau")}
    out["truth_k"], out["truth_theta_eq"] = np.zeros((n, n_dof)), np.zeros((n, n_dof))
    out["contact_force"] = np.zeros(n)
    out["time"] = np.zeros(n)
    out["phase"] = np.zeros(n, dtype=np.int64)
    t0 = sim.time
    for k in range(n):
        t = sim.time - t0
        out["leader_theta"][k], out["leader_omega"][k], out["leader_tau"][k] = sim.leader_state()
        out["follower_theta"][k], out["follower_omega"][k], out["follower_tau"][k] = sim.follower_state()
        out["contact_force"][k] = sim.contact_force()
        out["time"][k] = t
        out["phase"][k] = op.phase(t)
        k_h, theta_eq = op.plan(t)
        out["truth_k"][k], out["truth_theta_eq"][k] = k_h, theta_eq
        sim.tick_demo(op.hand_torque(k_h, theta_eq, *sim.true_leader_state()))
    return out
