"""The 4-channel bilateral law per joint, in the external-torque sign convention, and Motion Copy replay.

Sign convention (DESIGN.md): every tau_hat is the external torque on that joint, positive along the joint axis, as
the RFOB estimates it. With DOB compensation (motor torque = tau_ref + tau_dis_hat) each joint obeys
J theta'' ~= tau_ref, and the law

    leader:   tau_ref_l = J/2 Kp (theta_f - theta_l) + J/2 Kd (omega_f - omega_l) + Kf/2 (tau_l + tau_f)
    follower: tau_ref_f = J/2 Kp (theta_l - theta_f) + J/2 Kd (omega_l - omega_f) + Kf/2 (tau_l + tau_f)

drives the differential mode theta_l - theta_f to 0 (a critically damped second-order loop when Kd = 2 sqrt(Kp))
and the common mode to J (theta_l'' + theta_f'') = Kf (tau_l + tau_f): in free motion the pair moves as one inertia
2J under the operator's torque, in steady contact tau_l + tau_f = 0 (the follower presses with the operator's
torque). Follower-only replay of recorded leader references [theta_cmd, omega_cmd, tau_cmd] (Motion Copy):

    tau_ref_f = J/2 s Kp (theta_cmd - theta_f) + J/2 sqrt(s) Kd (omega_cmd - omega_f) + Kf/2 (tau_cmd + tau_f)

In steady contact -tau_f = tau_cmd + (J s Kp / Kf)(theta_cmd - theta_f): a spring of stiffness J s Kp / Kf. Kd
scales with sqrt(s) so that the replay loop keeps the damping ratio of the unscaled one.

Gains per joint (J from the CRANE-X7 bilateral code in the background notes, section 4.3; Kp from the same table
where it had a Kd, else a value of the same order; Kd = 2 sqrt(Kp), critical damping; Kf = 1, full transparency):

    joint    J (kg m^2)   Kp (1/s^2)   Kd (1/s)   Kf    J Kp / Kf (Nm/rad, the replay spring)
    J1       0.012        256          32         1     3.07
    J2       0.113        196          28         1     22.1
    J3       0.012        256          32         1     3.07
    J4       0.040        144          24         1     5.76
    J5       0.006        289          34         1     1.73
    J6       0.007        324          36         1     2.27
    J7       0.006        144          24         1     0.86
    gripper  0.007        400          40         1     2.80
"""

from dataclasses import dataclass, field

import numpy as np


def _array(values) -> np.ndarray:
    return np.array(values, dtype=float)


@dataclass
class BilateralGains:
    """Per-joint nominal inertia J (8,) kg m^2, Kp (8,) 1/s^2, Kd (8,) 1/s, Kf (8,) (dimensionless)."""

    inertia: np.ndarray = field(default_factory=lambda: _array([0.012, 0.113, 0.012, 0.040, 0.006, 0.007, 0.006, 0.007]))
    kp: np.ndarray = field(default_factory=lambda: _array([256, 196, 256, 144, 289, 324, 144, 400]))
    kd: np.ndarray = field(default_factory=lambda: _array([32, 28, 32, 24, 34, 36, 24, 40]))
    kf: np.ndarray = field(default_factory=lambda: np.ones(8))

    def replay_stiffness(self, kp_scale: float = 1.0) -> np.ndarray:
        """Stiffness J s Kp / Kf (8,) Nm/rad of follower-only replay around theta_cmd."""
        return self.inertia * kp_scale * self.kp / self.kf


def four_channel(
    gains: BilateralGains,
    theta_l: np.ndarray,
    omega_l: np.ndarray,
    tau_l: np.ndarray,
    theta_f: np.ndarray,
    omega_f: np.ndarray,
    tau_f: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Reference torques (tau_ref_l, tau_ref_f), each (8,) Nm, before DOB compensation.

    theta rad, omega rad/s, tau = RFOB external-torque estimates Nm; all (8,).
    """
    differential = 0.5 * gains.inertia * (gains.kp * (theta_f - theta_l) + gains.kd * (omega_f - omega_l))
    common = 0.5 * gains.kf * (tau_l + tau_f)
    return common + differential, common - differential


def replay(
    gains: BilateralGains,
    theta_cmd: np.ndarray,
    omega_cmd: np.ndarray,
    tau_cmd: np.ndarray,
    theta_f: np.ndarray,
    omega_f: np.ndarray,
    tau_f: np.ndarray,
    kp_scale: float = 1.0,
) -> np.ndarray:
    """Follower reference torque (8,) Nm tracking recorded leader [theta_cmd, omega_cmd, tau_cmd] with Kp scaled by s."""
    position = 0.5 * gains.inertia * (kp_scale * gains.kp * (theta_cmd - theta_f) + np.sqrt(kp_scale) * gains.kd * (omega_cmd - omega_f))
    return position + 0.5 * gains.kf * (tau_cmd + tau_f)
