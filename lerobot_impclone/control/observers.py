"""Discrete-time observers of a torque-controlled joint: pseudo-differentiation, DOB and RFOB.

All observers work on vectors of n joints (shape (n,)), sample period dt (s), and are first-order low-pass filters
discretised by backward Euler, y_k = a y_{k-1} + (1 - a) x_k with a = 1 / (1 + g dt), g the cutoff in rad/s (the
form of the CRANE-X7 bilateral code cited in the background notes, section 4.2). Every update writes into
preallocated arrays and returns a view of them (no allocation per tick); copy a result to keep it.

Plant: J theta'' = tau_m - tau_dis, with J the nominal inertia (kg m^2), tau_m the applied motor torque (Nm) and
tau_dis = gravity + friction + inertia error - tau_ext the disturbance. tau_ext is the external torque acting on the
joint, positive along the joint axis (an operator's hand, a contact).

- velocity:  omega = g_v s / (s + g_v) theta
- DOB:       tau_dis_hat = g_d / (s + g_d) (tau_m + J g_d omega) - J g_d omega
- RFOB:      tau_ext_hat = J g_r omega - g_r / (s + g_r) (tau_m - tau_model + J g_r omega),
             tau_model = the identified gravity and friction torque (from the caller's model, imperfect on purpose)
"""

import numpy as np


class LowPass:
    """First-order low-pass y = g / (s + g) x, backward Euler, on vectors (n,); g in rad/s, dt in s."""

    def __init__(self, cutoff: np.ndarray | float, dt: float, n: int):
        self.a = 1.0 / (1.0 + np.broadcast_to(np.asarray(cutoff, float), (n,)) * dt)
        self.b = 1.0 - self.a
        self.y = np.zeros(n)

    def reset(self, value: np.ndarray | float = 0.0) -> None:
        self.y[:] = value

    def update(self, x: np.ndarray) -> np.ndarray:
        self.y *= self.a
        self.y += self.b * x
        return self.y


class PseudoDifferentiator:
    """Velocity omega (n,) rad/s from angle samples theta (n,) rad: omega = g s / (s + g) theta."""

    def __init__(self, cutoff: np.ndarray | float, dt: float, n: int):
        g = np.broadcast_to(np.asarray(cutoff, float), (n,))
        self.a = 1.0 / (1.0 + g * dt)
        self.gain = self.a * g
        self.theta_prev = np.zeros(n)
        self.omega = np.zeros(n)

    def reset(self, theta: np.ndarray) -> None:
        self.theta_prev[:] = theta
        self.omega[:] = 0.0

    def update(self, theta: np.ndarray) -> np.ndarray:
        self.omega *= self.a
        self.omega += self.gain * (theta - self.theta_prev)
        self.theta_prev[:] = theta
        return self.omega


class DisturbanceObserver:
    """DOB: tau_dis_hat (n,) Nm from the applied motor torque tau_m (n,) Nm and velocity omega (n,) rad/s.

    inertia: nominal J (n,) kg m^2; cutoff: g_d rad/s.
    """

    def __init__(self, inertia: np.ndarray, cutoff: np.ndarray | float, dt: float):
        n = len(inertia)
        self.jg = np.asarray(inertia, float) * cutoff
        self.filter = LowPass(cutoff, dt, n)
        self.out = np.zeros(n)
        self._x = np.zeros(n)

    def reset(self, tau_dis: np.ndarray | float = 0.0) -> None:
        """Start at rest with the estimate tau_dis (n,) Nm (e.g. the holding torque, to avoid a start-up sag)."""
        self.filter.reset(tau_dis)
        self.out[:] = tau_dis

    def update(self, tau_m: np.ndarray, omega: np.ndarray) -> np.ndarray:
        np.multiply(self.jg, omega, out=self._x)
        self._x += tau_m
        np.subtract(self.filter.update(self._x), self.jg * omega, out=self.out)
        return self.out


class ReactionForceObserver(DisturbanceObserver):
    """RFOB: external torque estimate tau_ext_hat (n,) Nm, positive along the joint axis.

    The DOB's estimate of what the motor torque does not explain, once the identified internal torque is taken out
    of the motor torque, with the sign of an external torque. inertia: nominal J (n,) kg m^2; cutoff: g_r rad/s.
    update() takes the applied motor torque tau_m (n,) Nm, omega (n,) rad/s and tau_model (n,) Nm, the identified
    torque the joint needs against gravity and friction.
    """

    def __init__(self, inertia: np.ndarray, cutoff: np.ndarray | float, dt: float):
        super().__init__(inertia, cutoff, dt)
        self._net = np.zeros(len(inertia))

    def reset(self) -> None:
        super().reset(0.0)

    def update(self, tau_m: np.ndarray, omega: np.ndarray, tau_model: np.ndarray) -> np.ndarray:
        np.subtract(tau_m, tau_model, out=self._net)
        np.negative(super().update(self._net, omega), out=self.out)
        return self.out
