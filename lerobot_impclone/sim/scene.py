"""The wiping scene: a table, a whiteboard at a chosen height, and a leader and a follower CRANE-X7 in one model.

Built with mujoco.MjSpec so that the board height changes per episode. Layout (world frame, m): table top at z = 0,
the follower mounted at the origin, the whiteboard centred at x = BOARD_X in front of it with its surface at
z = BOARD_HEIGHT + board_offset, the leader mounted at y = LEADER_Y beside the table (its geoms never collide).

The cleaner (a whiteboard wiper) is a rigid child body of the follower's gripper_base_link: that is the weld. Its
handle sits between the finger pads (bit-4 contacts, so the gripper closes on it and the operator feels the grasp
through the bilateral loop); its felt pad's face (site cleaner_face) touches the board. Contact bits: scene geoms
contype 1 / conaffinity 2, follower geoms contype 2 (fingers 6), handle conaffinity 4; the arm never collides with
itself.
"""

from importlib.resources import files

import mujoco
import numpy as np

ARM_XML = files("lerobot_impclone.sim") / "assets" / "crane_x7.xml"
BOARD_X = 0.30  # m, board centre in front of the follower base
BOARD_HEIGHT = 0.10  # m, board surface above the table at board_offset = 0 (the demonstration height)
BOARD_HALF = (0.10, 0.16, 0.005)  # m, whiteboard half sizes (x, y, thickness)
LEADER_Y = -0.70  # m, leader base position
CLEANER_FACE = 0.12  # m, cleaner pad face on gripper_base's z axis (tool_center is at 0.07)
CLEANER_MASS = (0.02, 0.04)  # kg, handle and pad
PAD_HALF = (0.025, 0.06, 0.015)  # m, felt pad half sizes
HANDLE_HALF = (0.01, 0.02, 0.02)  # m, handle half sizes, centred 0.055 m up gripper_base's z axis
PAD_FRICTION = 0.25  # felt on a whiteboard, sliding coefficient (estimate)

ARM_JOINTS = ("j1", "j2", "j3", "j4", "j5", "j6", "j7", "gripper")  # MJCF joint names, in constants.JOINTS order
SCENE_GEOM = dict(contype=1, conaffinity=2)


def _arm(spec: mujoco.MjSpec, prefix: str, pos) -> None:
    frame = spec.worldbody.add_frame(pos=pos)
    spec.attach(mujoco.MjSpec.from_file(str(ARM_XML)), prefix=prefix, frame=frame)


def _add_cleaner(gripper: mujoco.MjsBody) -> None:
    cleaner = gripper.add_body(name="cleaner")
    handle_z = 0.055
    pad_z = CLEANER_FACE - PAD_HALF[2]
    m_h, m_p = CLEANER_MASS
    com = (m_h * handle_z + m_p * pad_z) / (m_h + m_p)
    cleaner.mass = m_h + m_p
    cleaner.ipos = [0, 0, com]
    box = lambda m, h: np.array([h[1] ** 2 + h[2] ** 2, h[0] ** 2 + h[2] ** 2, h[0] ** 2 + h[1] ** 2]) * m / 3
    shift = lambda m, z: np.array([1.0, 1.0, 0.0]) * m * (z - com) ** 2
    cleaner.inertia = box(m_h, HANDLE_HALF) + box(m_p, PAD_HALF) + shift(m_h, handle_z) + shift(m_p, pad_z)
    cleaner.explicitinertial = True
    cleaner.add_geom(name="handle", type=mujoco.mjtGeom.mjGEOM_BOX, size=HANDLE_HALF, pos=[0, 0, handle_z],
                     contype=0, conaffinity=4, rgba=[0.1, 0.3, 0.8, 1])
    cleaner.add_geom(name="pad", type=mujoco.mjtGeom.mjGEOM_BOX, size=PAD_HALF, pos=[0, 0, pad_z], contype=2,
                     conaffinity=0, friction=[PAD_FRICTION, 0.005, 0.0001], solref=[0.004, 1.0],
                     rgba=[0.15, 0.15, 0.15, 1])
    cleaner.add_site(name="cleaner_face", pos=[0, 0, CLEANER_FACE])


def build_spec(board_offset: float, timestep: float) -> mujoco.MjSpec:
    """The wiping scene as an MjSpec: board surface at BOARD_HEIGHT + board_offset (m), physics step timestep (s)."""
    spec = mujoco.MjSpec()
    spec.modelname = "crane_x7_bilateral_wipe"
    spec.compiler.degree = False
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    world = spec.worldbody
    world.add_light(pos=[0.3, -0.3, 1.5], dir=[0, 0.2, -1], diffuse=[0.8, 0.8, 0.8])
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2, 2, 0.05], pos=[0, 0, -0.72],
                   rgba=[0.45, 0.45, 0.5, 1], **SCENE_GEOM)
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.45, 1.0, 0.02], pos=[0.2, -0.3, -0.02],
                   rgba=[0.6, 0.45, 0.3, 1], **SCENE_GEOM)
    surface = BOARD_HEIGHT + board_offset
    stand = (surface - 2 * BOARD_HALF[2]) / 2  # half height of the stand between the table and the board
    if stand > 0:
        world.add_geom(name="board_stand", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.08, 0.12, stand],
                       pos=[BOARD_X, 0, stand], rgba=[0.3, 0.3, 0.3, 1], **SCENE_GEOM)
    world.add_geom(name="board", type=mujoco.mjtGeom.mjGEOM_BOX, size=BOARD_HALF,
                   pos=[BOARD_X, 0, surface - BOARD_HALF[2]], rgba=[0.97, 0.97, 0.97, 1], **SCENE_GEOM)
    world.add_site(name="board_surface", pos=[BOARD_X, 0, surface])
    world.add_camera(name="overview", pos=[1.1, -0.9, 0.7], xyaxes=[0.63, 0.78, 0, -0.3, 0.24, 0.92])
    _arm(spec, "follower/", [0, 0, 0])
    _arm(spec, "leader/", [0, LEADER_Y, 0])
    _add_cleaner(spec.body("follower/gripper_base_link"))
    for geom in spec.geoms:
        if geom.name.startswith("leader/"):
            geom.contype = 0
            geom.conaffinity = 0
    return spec


def home_pose() -> np.ndarray:
    """The arm's keyframe "home" (8,) rad, J1..J7 and gripper, read from crane_x7.xml."""
    model = mujoco.MjModel.from_xml_path(str(ARM_XML))
    key = model.key("home").qpos
    return np.array([key[model.jnt_qposadr[model.joint(j).id]] for j in ARM_JOINTS])
