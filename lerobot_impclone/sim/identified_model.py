"""The RFOB's internal model of both arms: gravity from a mass-perturbed copy of the scene, Coulomb + viscous friction.

Deliberately imperfect, as an identified model on hardware is (fixed, documented values, never tuned per test):
every link mass (and the cleaner's) is MASS_ERROR = +4 % heavier than the simulated one (the centres of mass and
inertias are the true ones), and the Coulomb friction is FRICTION_ERROR = -20 % of the joint frictionloss, smoothed
by tanh(omega / FRICTION_VELOCITY); viscous damping is identified exactly. The model's error therefore shows in the
recorded tau_hat as a pose-dependent offset of a few 0.01 Nm and a friction ripple at velocity reversals.
"""

import mujoco
import numpy as np

MASS_ERROR = 0.04  # relative error of every identified mass
FRICTION_ERROR = -0.20  # relative error of the identified Coulomb friction
FRICTION_VELOCITY = 0.02  # rad/s, smoothing of sign(omega)


class IdentifiedModel:
    """tau_model(theta, omega) (n,) Nm: the torque the motors need against gravity and friction, per the model.

    spec: the scene's MjSpec (copied and perturbed here); dof_index (n,) the controlled joints' dof addresses;
    mimic_dof (n,) the dof address of each joint's mimic joint, or -1 (its torque is lumped onto the driven joint).
    """

    def __init__(self, spec: mujoco.MjSpec, dof_index: np.ndarray, mimic_dof: np.ndarray):
        perturbed = spec.copy()
        for body in perturbed.bodies:
            body.mass *= 1.0 + MASS_ERROR
        model = perturbed.compile()
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        self.model = model
        self.data = mujoco.MjData(model)
        self.dof_index = dof_index
        has_mimic = mimic_dof >= 0
        self.mimic_of = np.flatnonzero(has_mimic)
        self.mimic_dof = mimic_dof[has_mimic]
        self.coulomb = (1.0 + FRICTION_ERROR) * model.dof_frictionloss[dof_index]
        self.coulomb[self.mimic_of] += (1.0 + FRICTION_ERROR) * model.dof_frictionloss[self.mimic_dof]
        self.viscous = model.dof_damping[dof_index].copy()
        self.viscous[self.mimic_of] += model.dof_damping[self.mimic_dof]
        self.out = np.zeros(len(dof_index))

    def gravity(self, qpos: np.ndarray) -> np.ndarray:
        """Identified holding torque (n,) Nm of the controlled joints at the scene's qpos (a view; copy to keep).

        qpos: the full joint-position vector of the scene model (the copy has the same layout).
        """
        np.copyto(self.data.qpos, qpos)
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_rne(self.model, self.data, 0, self.data.qfrc_bias)
        bias = self.data.qfrc_bias
        np.take(bias, self.dof_index, out=self.out)
        self.out[self.mimic_of] += bias[self.mimic_dof]
        return self.out

    def torque(self, qpos: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """tau_model (n,) Nm = gravity(qpos) + identified friction(omega (n,) rad/s) (a view; copy to keep)."""
        out = self.gravity(qpos)
        out += self.coulomb * np.tanh(omega / FRICTION_VELOCITY) + self.viscous * omega
        return out
