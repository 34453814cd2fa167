"""Names and per-joint constants shared by every part of the package (no heavy imports).

Joint order everywhere: J1..J7 arm joints, then the gripper (J8). Arrays over joints have shape (..., 8).
"""

JOINTS: tuple[str, ...] = ("j1", "j2", "j3", "j4", "j5", "j6", "j7", "gripper")
N_JOINTS = len(JOINTS)

CONTROL_DT = 0.002  # s: the bilateral control period and the dataset frame period (500 Hz)
FPS = 500

# Execution-time damping of the human-torque reconstruction, Nm·s/rad, J1..J8 (the paper, torque command rules).
D_EQ: tuple[float, ...] = (0.1, 0.02, 0.11, 0.03, 0.09, 0.03, 0.07, 0.1)

# Dataset keys. Ground truth and estimator extras never live under observation.* or action*.
OBS_STATE = "observation.state"
ACTION = "action"
EP_SOURCE_ACTION = "ep.source_action"  # the demonstration's action [θ, ω, τ̂], kept for analysis in EP datasets
EP_K_STD = "ep.k_std"
EP_THETA_EQ_STD = "ep.theta_eq_std"
EP_ESS = "ep.ess"
TRUTH_K = "truth.k_h"
TRUTH_THETA_EQ = "truth.theta_h_eq"
TRUTH_FORCE = "truth.contact_force"


def names(suffix: str) -> list[str]:
    """Per-joint feature names, e.g. names("pos") -> ["j1.pos", ..., "gripper.pos"]."""
    return [f"{j}.{suffix}" for j in JOINTS]


TRAJECTORY_NAMES: list[str] = names("pos") + names("vel") + names("tau")  # [θ(8), ω(8), τ̂(8)]
EP_ACTION_NAMES: list[str] = names("theta_eq") + names("k_eq")  # [θ_eq(8), K_eq(8)]
