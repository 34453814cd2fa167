import mujoco
import numpy as np
import pytest

from lerobot_impclone.sim.kinematics import JOINT_LIMITS, forward_kinematics, jacobian, solve_ik, tool_down_rotation
from lerobot_impclone.sim.scene import ARM_XML


@pytest.fixture(scope="module")
def arm():
    model = mujoco.MjModel.from_xml_path(str(ARM_XML))
    return model, mujoco.MjData(model)


def _random_configs(n=20):
    rng = np.random.default_rng(0)
    return rng.uniform(JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1], (n, 7))


def test_fk_and_jacobian_match_mujoco(arm):
    model, data = arm
    site = model.site("tool_center").id
    jp, jr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    for theta in _random_configs():
        data.qpos[:7] = theta
        mujoco.mj_forward(model, data)
        mujoco.mj_jacSite(model, data, jp, jr, site)
        pos, rot = forward_kinematics(theta)
        jv, jw = jacobian(theta)
        np.testing.assert_allclose(pos, data.site_xpos[site], atol=1e-12)
        np.testing.assert_allclose(rot, data.site_xmat[site].reshape(3, 3), atol=1e-12)
        np.testing.assert_allclose(jv, jp[:, :7], atol=1e-12)
        np.testing.assert_allclose(jw, jr[:, :7], atol=1e-12)


def test_jacobian_matches_finite_differences():
    eps = 1e-6
    for theta in _random_configs(5):
        jv, _ = jacobian(theta, tool_offset=0.12)
        fd = np.stack([(forward_kinematics(theta + eps * e, 0.12)[0] - forward_kinematics(theta - eps * e, 0.12)[0])
                       / (2 * eps) for e in np.eye(7)], axis=1)
        np.testing.assert_allclose(jv, fd, atol=1e-8)


def test_zero_pose_is_straight_up():
    pos, rot = forward_kinematics(np.zeros(7))
    np.testing.assert_allclose(pos, [0, 0, 0.041 + 0.064 + 0.065 + 0.185 + 0.121 + 0.129 + 0.019 + 0.07])
    np.testing.assert_allclose(rot, np.eye(3))


def test_ik_reaches_a_tool_down_pose_within_limits():
    target = np.array([0.3, 0.05, 0.1])
    theta = solve_ik(target, tool_down_rotation(0.2), np.array([0, 0.1, 0, -1.6, 0, -1.5, 0]), tool_offset=0.12)
    pos, rot = forward_kinematics(theta, 0.12)
    np.testing.assert_allclose(pos, target, atol=1e-5)
    np.testing.assert_allclose(rot[:, 2], [0, 0, -1], atol=1e-4)
    assert np.all(theta >= JOINT_LIMITS[:, 0]) and np.all(theta <= JOINT_LIMITS[:, 1])
