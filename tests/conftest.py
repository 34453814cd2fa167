"""Test-session settings shared by every test module."""

import os

# MuJoCo picks its OpenGL backend at import time: headless offscreen rendering through EGL (installed by setup.sh).
os.environ.setdefault("MUJOCO_GL", "egl")
