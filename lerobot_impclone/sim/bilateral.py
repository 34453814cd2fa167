"""The simulated CRANE-X7 bilateral pair: MuJoCo physics plus the 2 ms control loop (observers, DOB, 4ch law).

One model holds the leader and the follower (scene.py). Every control tick (control_dt = 2 ms):

1. a mode computes the reference torques tau_ref (8,) per arm from the last sensed states:
   - demonstration (tick_demo): 4ch law on both arms; the operator's torque acts on the leader physically
     (qfrc_applied), the controller never sees it except through the RFOB;
   - EP execution (tick_ep): 4ch law on both arms, plus tau_human_est(theta_eq, K_eq) on the leader, applied where
     the operator's hand acted (cfg.ep_injection = "hand") or added to the leader's tau_ref ("reference");
     task-space EP execution (tick_ep_task) injects the task-space reconstruction the same way;
   - trajectory replay (tick_trajectory): follower-only Motion Copy of recorded leader [theta, omega, tau_hat] with
     Kp scaled by cfg.kp_scale; the leader is held at its pose by the DOB alone (tau_ref = 0);
2. motor torque = tau_ref + tau_dis_hat (DOB compensation), clipped to the servo stall torque (ctrlrange);
3. MuJoCo steps control_dt / physics_dt times, holding the motor (and operator) torques;
4. the encoders are sampled: velocity by pseudo-differentiation, the DOB and the RFOB (whose gravity/friction model
   is imperfect on purpose, identified_model.py) update with the torque the motors actually applied.

Observer cutoffs (chosen for stability at 2 ms sampling; DOB fastest so the nominal plant J theta'' = tau_ref holds
inside the position loop's bandwidth, RFOB slower to smooth the force channel, whose lag it sets):

    velocity (pseudo-differentiation)  g_v = 2 pi 40 Hz
    DOB                                 g_d = 2 pi 20 Hz
    RFOB                                g_r = 2 pi 10 Hz   (recorded tau_hat lags the true torque by ~1 / g_r = 16 ms)

EP execution, cfg.ep_injection = "hand" (default): tau_human_est acts on the leader's joints like the operator's
torque did (the leader's motor emulating the hand outside the DOB's input), so at rest theta_l = theta_f, the RFOB
reads tau_hat_l = tau_human_est and the follower presses with -tau_hat_f = tau_human_est: a spring K_eq around theta_eq.
"reference": the paper's leader law literally, tau_human_est in the leader's tau_ref alone; at rest the follower
presses with -tau_hat_f = tau_human_est + tau_hat_l (tau_hat_l ~ 0, the leader is unheld) and the leader leads the
follower by tau_human_est / (J Kp): the stiffness K_eq acts in series with the position loop's J Kp.

Task-space EP execution: tau_human_est = J_v^T (K (x_eq - x) - D x') on J1..J7 at tool_center, D = TASK_D_EQ +
cfg.ep_damping_mu K (the joint rule D_eq + mu K with D_eq seen at the tool: the paper's 0.02-0.11 Nm s/rad over
(0.3 m)^2 is 0.2-1.2 N s/m), plus the task-space operator's fixed hold of the tool orientation (operator.K_ROT,
which the 3-D action does not carry); the gripper keeps the joint reconstruction.

Joint order per arm: J1..J7, gripper (constants.JOINTS); the gripper is finger_a's joint, finger_b follows it through
an equality constraint and its torques are lumped onto the gripper DOF.
"""

import mujoco
import numpy as np

from lerobot_impclone.constants import N_JOINTS
from lerobot_impclone.control import (
    BilateralGains,
    DisturbanceObserver,
    PseudoDifferentiator,
    ReactionForceObserver,
    four_channel,
    replay,
    tau_human_est,
)
from lerobot_impclone.control.human_torque import D_EQ_ARRAY
from lerobot_impclone.sim.config import SimConfig
from lerobot_impclone.sim.identified_model import IdentifiedModel
from lerobot_impclone.sim.kinematics import TOOL_CENTER_OFFSET
from lerobot_impclone.sim.operator import K_ROT, task_space_hand_torque
from lerobot_impclone.sim.scene import ARM_JOINTS, build_spec, home_pose

VELOCITY_CUTOFF = 2 * np.pi * 40.0  # rad/s
DOB_CUTOFF = 2 * np.pi * 20.0  # rad/s
RFOB_CUTOFF = 2 * np.pi * 10.0  # rad/s
ARMS = ("leader", "follower")
TASK_D_EQ = 1.0  # N s/m per axis: task-space EP execution's constant damping (module docstring)


class BilateralSim:
    """A leader and a follower CRANE-X7 in 4-channel bilateral control, in the wiping scene.

    cfg: SimConfig (board height, replay gain scale, time steps). seed: seeds the initial-pose noise of reset().
    gains: the bilateral gains (BilateralGains() by default, the table in lerobot_impclone.control.bilateral).
    Attributes: model, data (MuJoCo), gains, cfg; time (s) is the simulated time since reset.
    """

    def __init__(self, cfg: SimConfig | None = None, seed: int | None = 0, gains: BilateralGains | None = None):
        self.cfg = cfg or SimConfig()
        self.gains = gains or BilateralGains()
        spec = build_spec(self.cfg.board_offset, self.cfg.physics_dt)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        jid = lambda arm, name: m.joint(f"{arm}/{name}").id
        self._qpos = np.array([m.jnt_qposadr[jid(a, j)] for a in ARMS for j in ARM_JOINTS])
        self._dof = np.array([m.jnt_dofadr[jid(a, j)] for a in ARMS for j in ARM_JOINTS])
        self._act = np.array([m.actuator(f"{a}/{j}").id for a in ARMS for j in ARM_JOINTS])
        mimic = lambda arm, j: jid(arm, "gripper_mimic") if j == "gripper" else -1
        mimic_jnt = np.array([mimic(a, j) for a in ARMS for j in ARM_JOINTS])
        mimic_qpos = np.where(mimic_jnt >= 0, m.jnt_qposadr[mimic_jnt], -1)
        mimic_dof = np.where(mimic_jnt >= 0, m.jnt_dofadr[mimic_jnt], -1)
        self._mimic_of = np.flatnonzero(mimic_jnt >= 0)
        self._mimic_qpos = mimic_qpos[self._mimic_of]
        self._torque_limit = m.actuator_ctrlrange[self._act, 1].copy()
        self.identified = IdentifiedModel(spec, self._dof, mimic_dof)
        self._home = home_pose()
        n = 2 * N_JOINTS
        dt = self.cfg.control_dt
        inertia = np.tile(self.gains.inertia, 2)
        self._velocity = PseudoDifferentiator(VELOCITY_CUTOFF, dt, n)
        self._dob = DisturbanceObserver(inertia, DOB_CUTOFF, dt)
        self._rfob = ReactionForceObserver(inertia, RFOB_CUTOFF, dt)
        self._theta = np.zeros(n)
        self._tau_m = np.zeros(n)
        self._tau_ref = np.zeros(n)
        geom = lambda name: m.geom(name).id
        self._tool_geoms = {geom("pad")}
        self._board_geom = geom("board")
        self._force6 = np.zeros(6)
        self._rng = np.random.default_rng(seed)
        self.reset()

    @property
    def time(self) -> float:
        """Simulated time since reset, s."""
        return float(self.data.time)

    def reset(self, seed: int | None = None) -> None:
        """Both arms at the home pose plus the same N(0, cfg.init_noise) noise on J1..J7, at rest; observers reset.

        seed: reseeds the noise generator (None continues the generator given to the constructor).
        """
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        pose = self._home.copy()
        pose[:7] += self._rng.normal(0.0, self.cfg.init_noise, 7)
        theta = np.tile(pose, 2)
        d.qpos[self._qpos] = theta
        d.qpos[self._mimic_qpos] = theta[self._mimic_of]
        mujoco.mj_forward(m, d)
        self._theta[:] = theta
        self._velocity.reset(theta)
        self._dob.reset(self.identified.gravity(d.qpos))
        self._rfob.reset()
        self._tau_m[:] = 0.0

    def leader_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Leader (theta rad, omega rad/s, tau_hat Nm), each (8,) copies, as sensed at the end of the last tick.

        tau_hat is the RFOB's external-torque estimate (the operator's torque), never MuJoCo's exact value.
        """
        return self._arm_state(slice(0, N_JOINTS))

    def follower_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Follower (theta rad, omega rad/s, tau_hat Nm), each (8,) copies; tau_hat = RFOB external-torque estimate."""
        return self._arm_state(slice(N_JOINTS, 2 * N_JOINTS))

    def true_leader_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The leader's exact MuJoCo (theta rad, omega rad/s), each (8,): what an operator's hand feels."""
        d = self.data
        return d.qpos[self._qpos[:N_JOINTS]], d.qvel[self._dof[:N_JOINTS]]

    def _arm_state(self, arm: slice):
        return self._theta[arm].copy(), self._velocity.omega[arm].copy(), self._rfob.out[arm].copy()

    def tick_demo(self, tau_h: np.ndarray) -> None:
        """One control tick of teleoperation: operator torque tau_h (8,) Nm acts physically on the leader's joints."""
        self._four_channel()
        self._step(tau_h)

    def tick_ep(self, theta_eq: np.ndarray, k_eq: np.ndarray) -> None:
        """One tick of autonomous EP execution: the leader adds tau_human_est(theta_eq (8,) rad, k_eq (8,) Nm/rad).

        Where it enters follows cfg.ep_injection (module docstring); its damping is D_eq + cfg.ep_damping_mu K_eq.
        """
        n = N_JOINTS
        d_eq = D_EQ_ARRAY + self.cfg.ep_damping_mu * k_eq
        self._tick_human_est(tau_human_est(theta_eq, k_eq, self._theta[:n], self._velocity.omega[:n], d_eq))

    def tick_ep_task(self, x_eq: np.ndarray, k_xyz: np.ndarray, gripper_theta_eq: float, gripper_k: float) -> None:
        """One tick of task-space EP execution: tool_center spring x_eq (3,) m, k_xyz (3,) N/m; gripper EP rad, Nm/rad.

        tau_human_est = J_v^T (K (x_eq - x) - D x') + the orientation hold on J1..J7, D = TASK_D_EQ +
        cfg.ep_damping_mu K (module docstring); the gripper's as tick_ep's. Injected as tick_ep's (cfg.ep_injection).
        """
        n = N_JOINTS
        theta, omega = self._theta[:n], self._velocity.omega[:n]
        k_xyz = np.asarray(k_xyz, float)
        tau_h = task_space_hand_torque(k_xyz, x_eq, theta, omega, tool_offset=TOOL_CENTER_OFFSET,
                                       damping=TASK_D_EQ + self.cfg.ep_damping_mu * k_xyz, k_rot=K_ROT)
        d_gripper = D_EQ_ARRAY[n - 1] + self.cfg.ep_damping_mu * gripper_k
        tau_h[n - 1] = tau_human_est(gripper_theta_eq, gripper_k, theta[n - 1], omega[n - 1], d_gripper)
        self._tick_human_est(tau_h)

    def _tick_human_est(self, tau_h: np.ndarray) -> None:
        """4ch law on both arms plus tau_h (8,) Nm on the leader, where cfg.ep_injection puts it."""
        self._four_channel()
        n = N_JOINTS
        if self.cfg.ep_injection == "reference":
            self._tau_ref[:n] += tau_h
            self._step(None)
        else:
            self._step(tau_h)

    def tick_trajectory(self, theta_cmd: np.ndarray, omega_cmd: np.ndarray, tau_cmd: np.ndarray) -> None:
        """One tick of follower-only replay of leader references theta_cmd rad, omega_cmd rad/s, tau_cmd Nm (each (8,)).

        Kp is scaled by cfg.kp_scale (Kd by its square root); the unused leader only holds its pose.
        """
        n = N_JOINTS
        self._tau_ref[:n] = 0.0
        self._tau_ref[n:] = replay(self.gains, theta_cmd, omega_cmd, tau_cmd, self._theta[n:],
                                   self._velocity.omega[n:], self._rfob.out[n:], self.cfg.kp_scale)
        self._step(None)

    def contact_force(self) -> float:
        """True tool-board normal force, N: mj_contactForce summed over the pad-board contacts of the last step."""
        m, d = self.model, self.data
        total = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            if (c.geom1 == self._board_geom and c.geom2 in self._tool_geoms) or (
                c.geom2 == self._board_geom and c.geom1 in self._tool_geoms
            ):
                mujoco.mj_contactForce(m, d, i, self._force6)
                total += self._force6[0]
        return total

    def render(self, width: int = 320, height: int = 240, camera: str = "overview") -> np.ndarray:
        """An RGB image (height, width, 3) uint8 of the scene, offscreen (set MUJOCO_GL=egl or osmesa)."""
        if getattr(self, "_renderer", None) is None or self._renderer.width != width or self._renderer.height != height:
            self._renderer = mujoco.Renderer(self.model, height=height, width=width)
        self._renderer.update_scene(self.data, camera=camera)
        return self._renderer.render()

    def _four_channel(self) -> None:
        n = N_JOINTS
        th, om, tau = self._theta, self._velocity.omega, self._rfob.out
        ref_l, ref_f = four_channel(self.gains, th[:n], om[:n], tau[:n], th[n:], om[n:], tau[n:])
        self._tau_ref[:n] = ref_l
        self._tau_ref[n:] = ref_f

    def _step(self, tau_h: np.ndarray | None) -> None:
        m, d = self.model, self.data
        np.add(self._tau_ref, self._dob.out, out=self._tau_m)
        np.clip(self._tau_m, -self._torque_limit, self._torque_limit, out=self._tau_m)
        d.ctrl[self._act] = self._tau_m
        if tau_h is not None:
            d.qfrc_applied[self._dof[:N_JOINTS]] = tau_h
        mujoco.mj_step(m, d, self.cfg.substeps)
        if tau_h is not None:
            d.qfrc_applied[self._dof[:N_JOINTS]] = 0.0
        np.take(d.qpos, self._qpos, out=self._theta)
        omega = self._velocity.update(self._theta)
        self._dob.update(self._tau_m, omega)
        self._rfob.update(self._tau_m, omega, self.identified.torque(d.qpos, omega))
