"""Task space: the leader's joint data as the paper's (x, F), per frame.

The paper's task-space EP model is F = K_eq (x_eq - x), with x the leader's end-effector position by forward
kinematics and F = J^-T tau its operational force. Here x is the position of `tool_center` (the midpoint of the
fingertips, m, arm base frame) and J is its translational Jacobian J_v (3, 7). J_v^T is 7 x 3, so J^-T does not exist;
we take the least-squares force

    F = pinv(J_v^T) tau = (J_v J_v^T)^-1 J_v tau,        (3,) N,

the force whose joint torque J_v^T F best explains the measured tau (7,) in the least-squares sense. When the
operator's hand applies a pure force at the tool (tau = J_v^T F) it returns F exactly; torque components that no
force at the tool can produce (a moment of the wrist, the redundant arm's null space) are dropped. The gripper is
not part of the chain (it does not move tool_center) and stays a joint DOF. The task-space operator's hand also
holds the tool's tilt with a small moment (lerobot_impclone.sim.operator.K_ROT); the least squares attributes part
of its J_w^T M to F. On a recorded 8 s wiping demo (seed 0) the force RMSE against the hand's true force over the
wiping phase is 0.30 / 0.54 / 0.34 N (x / y / z), against 0.45 / 0.57 / 0.32 N for a full 6-D wrench fit: the RFOB's
lag and model error dominate, not the moment.

Task-space EP actions are [x_eq, y_eq, z_eq (m), gripper theta_eq (rad), K_x, K_y, K_z (N/m), gripper K (Nm/rad)],
named `tool_x.x_eq`, ..., `gripper.theta_eq`, `tool_x.k_eq`, ..., `gripper.k_eq` (TASK_EP_ACTION_NAMES): DESIGN.md's
`<dof>.<quantity>` with the DOF named for the axis and the equilibrium for what it is; every stiffness ends in
`.k_eq`, the suffix the policies' log-K processor looks for.

NumPy only (and lerobot_impclone.sim.kinematics); no torch, LeRobot or gymnasium.
"""

import numpy as np

from lerobot_impclone.sim.kinematics import TOOL_CENTER_OFFSET, forward_kinematics, jacobian


def task_space_signals(theta: np.ndarray, tau: np.ndarray,
                       tool_offset: float = TOOL_CENTER_OFFSET) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, tool position x (T, 3) m and least-squares operational force F = pinv(J_v^T) tau (T, 3) N.

    theta (T, >=7) rad and tau (T, >=7) Nm: the leader's joint angles and RFOB torques (columns J1..J7 are used).
    tool_offset: the tool point on gripper_base's z axis, m (default: tool_center).
    """
    theta, tau = np.asarray(theta, float), np.asarray(tau, float)
    x = np.empty((len(theta), 3))
    jv = np.empty((len(theta), 3, 7))
    for t, th in enumerate(theta[:, :7]):
        x[t] = forward_kinematics(th, tool_offset)[0]
        jv[t] = jacobian(th, tool_offset)[0]
    force = np.einsum("tij,tj->ti", np.linalg.pinv(jv.transpose(0, 2, 1)), tau[:, :7])
    return x, force



TASK_DOFS = ("tool_x", "tool_y", "tool_z", "gripper")  # task-space EP DOFs: tool_center's base-frame axes, gripper
TASK_EQ_NAMES = ("x_eq", "x_eq", "x_eq", "theta_eq")  # the equilibrium's name per DOF: a position m, the gripper rad
TASK_EP_ACTION_NAMES: list[str] = [f"{d}.{e}" for d, e in zip(TASK_DOFS, TASK_EQ_NAMES)] + [
    f"{d}.k_eq" for d in TASK_DOFS
]  # [x_eq, y_eq, z_eq (m), gripper theta_eq (rad), K_x, K_y, K_z (N/m), gripper K (Nm/rad)]
