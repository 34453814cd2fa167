"""Impedance Cloning for LeRobot.

Importing this package is light (the estimator and the physics need only NumPy, numba and MuJoCo). The LeRobot
registrations (policy types ilbit / mamba_bilateral / motion_copy, env crane_x7, robot crane_x7_bilateral_sim,
teleoperator ep_operator) happen in `lerobot_impclone.plugin`, which LeRobot's prefix discovery imports through the
`lerobot_policy_impclone` shim; import it yourself before using LeRobot's factories in your own scripts.
"""
