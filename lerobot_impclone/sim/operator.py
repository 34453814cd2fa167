"""A virtual operator that obeys the equilibrium-point (EP) hypothesis, with a plan for wiping a whiteboard.

The operator's hand on the leader applies, per joint (J1..J7, gripper),

    tau_h = K_h(t) (theta_h_eq(t) - theta_l) - D_h omega_l,        D_h = MU K_h   (the lambda-model's damping)

Both K_h(t) and theta_h_eq(t) are known, so every estimate of them can be scored against the truth. A task-space
hand, tau_h = J_v^T (K (x_eq - x) - MU K x') with K in N/m per axis (task_space_hand_torque), is there for the
Cartesian variant; the wiping plan itself is in joint space.

Wiping plan (fractions of `duration`, the paper's demos last ~15 s): reach from home to 5 cm above the board
(phase 0, 15 %), descend and press with theta_h_eq at PRESS_DEPTH below the board surface (10 %), wipe back and
forth three times at a steady cycle by sweeping J1's equilibrium sinusoidally while J2/J4/J6 keep pressing (60 %;
phase 1 covers descend + wipe), lift back to 5 cm above the board (phase 2, 15 %). Equilibrium poses come from the
damped-least-squares IK of the cleaner face with the tool pointing down. The gripper's equilibrium is closed past
the handle, so it squeezes the handle throughout.

Stiffness choices (Nm/rad; the leader is light and DOB-compensated, so the hand only has to hold it lightly; the
particle filter's settings, sigma_K 0.02 Nm/rad per step and K >= 0.01, point to K of order 0.1-10 Nm/rad):

    joint          J1   J2   J3   J4   J5   J6   J7   gripper
    K_move         2.0  3.0  1.0  2.0  0.5  0.8  0.3  0.3      reach and lift
    K_press        2.5  8.0  1.0  6.0  0.5  2.0  0.3  0.3      descend and wipe (the operator stiffens to press)

Shoulder and elbow (J2, J4) are stiffest, as in human arms; the wrist roll/yaw joints are loosest. With
PRESS_DEPTH = 6 cm the cleaner presses the board with F_avg ~4 N (seed 0: 4.0 N; the paper's operator pressed 4-5 N;
its Cartesian EP lost contact beyond -6 cm, which puts the equilibrium about 6 cm past the surface). K_press at J2
(8 Nm/rad) is a third of the trajectory-replay spring J Kp / Kf = 22 Nm/rad there, so EP execution is the softer
spring, as DESIGN.md expects for a hand lightly holding a light leader. MU = 0.2 s gives the pair a
damping ratio of about 0.4-0.7 per joint. Transitions in K_h are smoothed over 0.3 s.

Trial-to-trial variation (from the seed): press depth x U(0.85, 1.15), K_h x lognormal(0, 0.1) per joint, wipe
amplitude x U(0.9, 1.1), cycle period x U(0.95, 1.05). Tremor: a physiological 8-12 Hz tremor (two sinusoids,
amplitude ~1.5 mrad each) and a slow 0.2-0.5 Hz drift (amplitude ~5 mrad) added to theta_h_eq on every joint.
"""

import numpy as np

from lerobot_impclone.sim.config import HAND_DAMPING_MU
from lerobot_impclone.sim.kinematics import (
    TOOL_CENTER_OFFSET,
    forward_kinematics,
    jacobian,
    solve_ik,
    tool_down_rotation,
)
from lerobot_impclone.sim.scene import BOARD_HEIGHT, BOARD_X, CLEANER_FACE, home_pose

K_MOVE = np.array([2.0, 3.0, 1.0, 2.0, 0.5, 0.8, 0.3, 0.3])  # Nm/rad
K_PRESS = np.array([2.5, 8.0, 1.0, 6.0, 0.5, 2.0, 0.3, 0.3])  # Nm/rad
MU = HAND_DAMPING_MU  # s, D_h = MU K_h
PRESS_DEPTH = 0.06  # m, equilibrium of the cleaner face below the board surface
HOVER = 0.05  # m, approach height above the board
WIPE_AMPLITUDE = 0.25  # rad, J1 sweep amplitude (~7.5 cm at the board)
TASK_WIPE_AMPLITUDE = 0.075  # m, y sweep amplitude of the task-space plan (as the J1 sweep)
TREMOR_LEVER_ARM = 0.3  # m per rad: the joint tremor seen at the tool, for the task-space plan
K_ROT = 2.0  # Nm/rad, the task-space hand's hold of the tool's tilt (TaskSpaceWipeOperator)
DOWN = np.array([0.0, 0.0, -1.0])  # the wiping tool's axis, pointing straight down
GRIPPER_CLOSED = 0.05  # rad, gripper equilibrium (the handle stops the fingers at ~0.3 rad)
PHASES = (0.15, 0.10, 0.60, 0.15)  # reach, descend, wipe, lift (fractions of duration)
N_STROKES = 3  # back-and-forth cycles
K_BLEND = 0.3  # s, smoothing of K_h transitions
REACH, WIPE, LIFT = 0, 1, 2  # phase labels


def hand_torque(k_h: np.ndarray, theta_eq: np.ndarray, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """tau_h = K_h (theta_eq - theta) - MU K_h omega, (8,) Nm, from K_h Nm/rad, theta_eq and theta rad, omega rad/s."""
    return k_h * (theta_eq - theta - MU * omega)


def task_space_hand_torque(k_task: np.ndarray, x_eq: np.ndarray, theta: np.ndarray, omega: np.ndarray,
                           tool_offset: float = CLEANER_FACE, damping: np.ndarray | None = None,
                           k_rot: float = 0.0) -> np.ndarray:
    """Task-space EP hand: tau_h = J_v^T (K (x_eq - x) - D x') + J_w^T k_rot (e - MU w), (8,) Nm (gripper 0).

    k_task (3,) N/m per world axis, x_eq (3,) m in the arm's base frame, theta (8,) rad, omega (8,) rad/s; x and J_v
    (3, 7) of the point tool_offset m along gripper_base's z axis (default: the cleaner face). damping: D (3,) N s/m
    (default MU K). k_rot: the hand's hold of the tool's tilt, Nm/rad: e = z_tool x (-z_world) turns the tool axis
    toward pointing down, w is the tool's angular velocity J_w omega across its axis; its yaw about the axis is left
    free. 0 leaves the orientation free.
    """
    x, rot = forward_kinematics(theta[:7], tool_offset)
    jv, jw = jacobian(theta[:7], tool_offset)
    d = MU * k_task if damping is None else damping
    force = k_task * (x_eq - x) - d * (jv @ omega[:7])
    axis = rot[:, 2]
    w = jw @ omega[:7]
    moment = k_rot * (np.cross(axis, DOWN) - MU * (w - (w @ axis) * axis))
    return np.append(jv.T @ force + jw.T @ moment, 0.0)


def _min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


class WipeOperator:
    """The EP operator's wiping plan and hand torque.

    seed: trial variation and tremor. duration: episode length, s. board_offset: the board height the operator
    sees, m (demonstrations are recorded at 0). theta_start: the leader pose at t = 0, (8,) rad (the sim's home).
    k_press_scale: s multiplies K_PRESS and divides PRESS_DEPTH (the operator-stiffness sweep of the experiments): a
    stiffer, co-contracting operator whose press torque K_press depth, and so its pressing force, stays about the
    same; the equilibrium sits nearer the surface. 1 (default) is the plan above.
    The class attributes are the plan's per-DOF settings in its space (here joints: rad, Nm/rad), which
    TaskSpaceWipeOperator replaces.
    """

    move_stiffness, press_stiffness = K_MOVE, K_PRESS
    sweep_dof, sweep_amplitude = 0, WIPE_AMPLITUDE  # the wipe sweeps J1's equilibrium, rad
    tremor_scale = 1.0  # tremor and drift amplitudes per rad of equilibrium

    def __init__(self, seed: int = 0, duration: float = 15.0, board_offset: float = 0.0,
                 theta_start: np.ndarray | None = None, k_press_scale: float = 1.0):
        rng = np.random.default_rng(seed)
        self.duration = float(duration)
        self.k_press = self.press_stiffness * float(k_press_scale)
        self.depth = PRESS_DEPTH / float(k_press_scale) * rng.uniform(0.85, 1.15)
        n_dof = len(self.move_stiffness)
        self.k_scale = np.exp(rng.normal(0.0, 0.1, n_dof))
        self.amplitude = self.sweep_amplitude * rng.uniform(0.9, 1.1)
        bounds = np.cumsum((0.0,) + PHASES) * self.duration
        self.t_descend, self.t_wipe, self.t_lift, self.t_end = bounds[1:]
        self.cycle = (self.t_lift - self.t_wipe) / N_STROKES * rng.uniform(0.95, 1.05)
        self.tremor_freq = rng.uniform(8.0, 12.0, (2, n_dof))
        self.tremor_amp = 0.0015 * self.tremor_scale * rng.uniform(0.5, 1.5, (2, n_dof))
        self.drift_freq = rng.uniform(0.2, 0.5, n_dof)
        self.drift_amp = 0.005 * self.tremor_scale * rng.uniform(0.5, 1.5, n_dof)
        self.phases = rng.uniform(0.0, 2 * np.pi, (3, n_dof))

        self.theta_start = home_pose() if theta_start is None else np.asarray(theta_start, float)
        self.eq_start = self._start()
        surface = BOARD_HEIGHT + board_offset
        self.theta_hover = self._pose(surface + HOVER)
        self.theta_press = self._pose(surface - self.depth)

    def _start(self) -> np.ndarray:
        """The plan's equilibrium at t = 0: the leader's start pose (8,) rad."""
        return self.theta_start

    def _pose(self, face_z: float) -> np.ndarray:
        """Equilibrium (8,) rad with the cleaner face at height face_z m over the board centre, tool pointing down."""
        arm = solve_ik(np.array([BOARD_X, 0.0, face_z]), tool_down_rotation(0.0), self.theta_start[:7],
                       tool_offset=CLEANER_FACE)
        return np.append(arm, GRIPPER_CLOSED)

    def phase(self, t: float) -> int:
        """Phase label at time t s: 0 reach, 1 press/wipe (descend included), 2 lift."""
        return REACH if t < self.t_descend else WIPE if t < self.t_lift else LIFT

    def plan(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(K_h (8,) Nm/rad, theta_h_eq (8,) rad) at time t s, tremor included."""
        press = _min_jerk((t - self.t_descend + K_BLEND / 2) / K_BLEND) - _min_jerk((t - self.t_lift + K_BLEND / 2) / K_BLEND)
        k_h = self.k_scale * (self.move_stiffness + press * (self.k_press - self.move_stiffness))
        if t < self.t_descend:
            theta = self._blend(self.eq_start, self.theta_hover, t / self.t_descend)
        elif t < self.t_wipe:
            theta = self._blend(self.theta_hover, self.theta_press, (t - self.t_descend) / (self.t_wipe - self.t_descend))
        elif t < self.t_lift:
            theta = self.theta_press.copy()
            tw = t - self.t_wipe
            ramp = _min_jerk(tw / (0.25 * self.cycle)) * _min_jerk((self.t_lift - t) / (0.25 * self.cycle))
            theta[self.sweep_dof] += ramp * self.amplitude * np.sin(2 * np.pi * tw / self.cycle)
        else:
            theta = self._blend(self.theta_press, self.theta_hover, (t - self.t_lift) / (self.t_end - self.t_lift))
        theta += self._tremor(t)
        return k_h, theta

    def torque(self, t: float, theta_l: np.ndarray, omega_l: np.ndarray) -> np.ndarray:
        """Hand torque tau_h (8,) Nm on the leader at angles theta_l (8,) rad and velocities omega_l (8,) rad/s."""
        return self.hand_torque(*self.plan(t), theta_l, omega_l)

    @staticmethod
    def hand_torque(k_h: np.ndarray, eq: np.ndarray, theta_l: np.ndarray, omega_l: np.ndarray) -> np.ndarray:
        """tau_h (8,) Nm of the plan (K_h, eq) at the leader's theta_l (8,) rad, omega_l (8,) rad/s: hand_torque."""
        return hand_torque(k_h, eq, theta_l, omega_l)

    def _tremor(self, t: float) -> np.ndarray:
        w = 2 * np.pi * t
        return (self.tremor_amp[0] * np.sin(w * self.tremor_freq[0] + self.phases[0])
                + self.tremor_amp[1] * np.sin(w * self.tremor_freq[1] + self.phases[1])
                + self.drift_amp * np.sin(w * self.drift_freq + self.phases[2]))

    @staticmethod
    def _blend(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
        return a + _min_jerk(s) * (b - a)


class TaskSpaceWipeOperator(WipeOperator):
    """The wiping plan with a task-space hand: equilibrium [x_eq, y_eq, z_eq (m), gripper theta_eq (rad)] and
    stiffness [K_x, K_y, K_z (N/m), gripper K (Nm/rad)] per DOF; same arguments, phases and variation as WipeOperator.

    The hand holds tool_center (the point the task-space signals use, lerobot_impclone.ep.task_space) and pulls it
    with tau_h = J_v^T (K (x_eq - x) - MU K x') on J1..J7 (task_space_hand_torque); the gripper keeps the joint hand.
    Plan: reach from the start pose to 5 cm above the board centre, press with the cleaner face's equilibrium
    PRESS_DEPTH (6 cm) below the surface (the paper's Cartesian EP lost contact below -6 cm), three strokes along y
    (amplitude TASK_WIPE_AMPLITUDE), lift. The hand also holds the tool pointing down (K_ROT on its tilt, yaw free;
    a fixed part of the hand, not of the EP plan): with the translational spring alone the free wrist tilts the pad
    20-30 degrees in contact and it catches on its edge.

    Stiffness choices (a hand lightly holding a light, DOB-compensated leader: tens to a few hundred N/m):

        axis        x    y    z    gripper
        K_move      60   60   60   0.3       N/m (gripper Nm/rad), reach and lift
        K_press    100  100   75   0.3       press and wipe

    K_z = 75 N/m at a 6 cm depth presses with about 4.5 N (the paper's 4-5 N; seed 0, 8 s: 4.2 N). K_y drives the strokes
    against the pad's and both arms' joint friction: at 40 N/m the pad sticks (2 mm of a 16 cm sweep), at 100 N/m
    it sweeps 9 cm. The level felt pad chatters while it slides (contact in 66 % of the wiping phase against 88 %
    for the joint operator, whose wrist tilts the pad onto its edge; seed 0); F_avg averages over it. Tremor: the
    joint operator's amplitudes seen through TREMOR_LEVER_ARM (~0.5 mm tremor, ~1.5 mm drift) on x, y, z; the
    gripper's unchanged.
    """

    move_stiffness = np.array([60.0, 60.0, 60.0, K_MOVE[-1]])
    press_stiffness = np.array([100.0, 100.0, 75.0, K_PRESS[-1]])
    sweep_dof, sweep_amplitude = 1, TASK_WIPE_AMPLITUDE
    tremor_scale = np.array([TREMOR_LEVER_ARM] * 3 + [1.0])

    def _start(self) -> np.ndarray:
        """[tool_center (3,) m, gripper rad] of the leader's start pose."""
        return np.append(forward_kinematics(self.theta_start[:7])[0], self.theta_start[7])

    def _pose(self, face_z: float) -> np.ndarray:
        """[tool_center m, gripper rad] with the cleaner face at height face_z m over the board centre, tool down."""
        return np.array([BOARD_X, 0.0, face_z + CLEANER_FACE - TOOL_CENTER_OFFSET, GRIPPER_CLOSED])

    @staticmethod
    def hand_torque(k_h: np.ndarray, eq: np.ndarray, theta_l: np.ndarray, omega_l: np.ndarray) -> np.ndarray:
        """tau_h (8,) Nm: task-space hand on J1..J7 at tool_center, the joint hand on the gripper."""
        tau = task_space_hand_torque(k_h[:3], eq[:3], theta_l, omega_l, tool_offset=TOOL_CENTER_OFFSET, k_rot=K_ROT)
        tau[7] = hand_torque(k_h[3], eq[3], theta_l[7], omega_l[7])
        return tau
