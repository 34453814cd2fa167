"""Forward kinematics, Jacobian and a damped-least-squares IK of CRANE-X7 from its kinematic table (NumPy only).

Independent of MuJoCo: the chain is the published one (shared/reference/background_crane_x7_bilateral.md, section
1.2), every joint origin a pure z offset from its parent with rpy = 0, so the arm stands straight up at zero pose.
Frames are the arm's base frame (the mounting plate's bottom, axes of the world when the base is not rotated).

    joint   offset from parent (m)   axis
    J1      0.041 (0.005 plate + 0.036)   +z
    J2      0.064                    -y
    J3      0.065                    +z
    J4      0.185                    -y
    J5      0.121                    +z
    J6      0.129                    -y
    J7      0.019                    +z
    tool    0.070 (tool_center, midpoint of the fingertips, on gripper_base's z axis)

Angles in rad, lengths in m; theta has shape (7,) (the gripper does not move the tool centre).
"""

import numpy as np

JOINT_OFFSETS = np.array([0.041, 0.064, 0.065, 0.185, 0.121, 0.129, 0.019])  # m, along the parent's z
JOINT_AXES = np.array([[0, 0, 1], [0, -1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1]], float)
TOOL_CENTER_OFFSET = 0.070  # m, tool_center on gripper_base's z axis
JOINT_LIMITS = np.array(
    [[-2.97132, 2.97132], [-np.pi / 2, np.pi / 2], [-np.pi / 2, np.pi / 2], [-2.80718, 0.04141],
     [-2.77343, 2.77343], [-np.pi / 2, np.pi / 2], [-2.96365, 2.97132]]
)  # rad, (7, 2), the URDF (master) limits


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix (3, 3) about a unit axis (Rodrigues)."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def joint_frames(theta: np.ndarray, tool_offset: float = TOOL_CENTER_OFFSET):
    """Joint origins (7, 3), joint axes in the base frame (7, 3), tool position (3,) and tool rotation (3, 3)."""
    rot = np.eye(3)
    pos = np.zeros(3)
    origins = np.empty((7, 3))
    axes = np.empty((7, 3))
    for i in range(7):
        pos = pos + rot[:, 2] * JOINT_OFFSETS[i]
        origins[i] = pos
        axes[i] = rot @ JOINT_AXES[i]
        rot = rot @ _axis_rotation(JOINT_AXES[i], theta[i])
    return origins, axes, pos + rot[:, 2] * tool_offset, rot


def forward_kinematics(theta: np.ndarray, tool_offset: float = TOOL_CENTER_OFFSET) -> tuple[np.ndarray, np.ndarray]:
    """Tool position (3,) in m and rotation (3, 3) in the base frame for joint angles theta (7,) rad.

    tool_offset: distance of the tool point from gripper_base along its z axis, m (default: tool_center).
    """
    _, _, pos, rot = joint_frames(theta, tool_offset)
    return pos, rot


def jacobian(theta: np.ndarray, tool_offset: float = TOOL_CENTER_OFFSET) -> tuple[np.ndarray, np.ndarray]:
    """Translational J_v (3, 7), m/rad, and rotational J_w (3, 7), 1, of the tool point (all joints revolute)."""
    origins, axes, pos, _ = joint_frames(theta, tool_offset)
    return np.cross(axes, pos - origins).T, axes.T


def rotation_error(rot: np.ndarray, rot_des: np.ndarray) -> np.ndarray:
    """Small-angle rotation vector (3,) rad taking rot to rot_des (both (3, 3), base frame)."""
    return 0.5 * (np.cross(rot[:, 0], rot_des[:, 0]) + np.cross(rot[:, 1], rot_des[:, 1]) + np.cross(rot[:, 2], rot_des[:, 2]))


def tool_down_rotation(yaw: float) -> np.ndarray:
    """Rotation (3, 3) of a tool pointing straight down: the arm's folded pose (J2 + J4 + J6 = -pi) turned by J1 = yaw."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([-1.0, 1.0, -1.0])


def solve_ik(
    pos_des: np.ndarray,
    rot_des: np.ndarray | None,
    theta0: np.ndarray,
    tool_offset: float = TOOL_CENTER_OFFSET,
    damping: float = 0.02,
    iters: int = 200,
    tol: float = 1e-6,
) -> np.ndarray:
    """Damped least squares IK: joint angles (7,) rad that put the tool point at pos_des (3,) m.

    rot_des: desired tool rotation (3, 3), or None for position only. theta0: start (7,) rad; the solution stays
    near it (the damping pulls each step toward the smallest change) and inside JOINT_LIMITS. damping: DLS damping
    lambda (m / rad).
    """
    theta = np.array(theta0, float)
    for _ in range(iters):
        pos, rot = forward_kinematics(theta, tool_offset)
        jv, jw = jacobian(theta, tool_offset)
        err = pos_des - pos
        jac = jv
        if rot_des is not None:
            err = np.concatenate([err, 0.1 * rotation_error(rot, rot_des)])
            jac = np.vstack([jv, 0.1 * jw])
        if np.linalg.norm(err) < tol:
            break
        step = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * np.eye(len(err)), err)
        theta = np.clip(theta + step, JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1])
    return theta
