"""The human-torque reconstruction that drives the leader in autonomous EP execution (the paper, torque rules).

    tau_human_est = K_eq (theta_eq - theta_l) - D_eq omega_l

K_eq (8,) Nm/rad and theta_eq (8,) rad come from the policy; D_eq (8,) Nm s/rad is the paper's constant
execution-time damping (lerobot_impclone.constants.D_EQ), standing in for the absent hand's damping.
"""

import numpy as np

from lerobot_impclone.constants import D_EQ

D_EQ_ARRAY = np.array(D_EQ)


def tau_human_est(
    theta_eq: np.ndarray, k_eq: np.ndarray, theta_l: np.ndarray, omega_l: np.ndarray, d_eq: np.ndarray = D_EQ_ARRAY
) -> np.ndarray:
    """Reconstructed operator torque (8,) Nm from theta_eq rad, k_eq Nm/rad and the leader's theta rad, omega rad/s."""
    return k_eq * (theta_eq - theta_l) - d_eq * omega_l
