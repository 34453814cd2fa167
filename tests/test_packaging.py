"""Packaging: LeRobot's prefix discovery finds the plugin, and the physics imports without LeRobot or torch."""

import importlib.metadata
import subprocess
import sys


def test_distribution_name_matches_lerobot_discovery_prefix():
    names = {d.metadata["Name"] for d in importlib.metadata.distributions()}
    assert "lerobot_policy_impclone" in names  # LeRobot imports exactly this name when it starts with the prefix


def test_discovery_shim_registers_every_type():
    code = (
        "from lerobot.utils.import_utils import register_third_party_plugins; register_third_party_plugins();"
        "from lerobot.configs.policies import PreTrainedConfig; from lerobot.envs.configs import EnvConfig;"
        "from lerobot.robots.config import RobotConfig; from lerobot.teleoperators.config import TeleoperatorConfig;"
        "[PreTrainedConfig.get_choice_class(n) for n in ('ilbit', 'mamba_bilateral', 'motion_copy')];"
        "EnvConfig.get_choice_class('crane_x7'); RobotConfig.get_choice_class('crane_x7_bilateral_sim');"
        "TeleoperatorConfig.get_choice_class('ep_operator'); print('ok')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().endswith("ok")


def test_physics_and_estimator_import_without_lerobot_torch_or_gymnasium():
    code = (
        "import sys, lerobot_impclone.ep, lerobot_impclone.ep.synthetic, lerobot_impclone.sim, lerobot_impclone.control,"
        " lerobot_impclone.metrics, lerobot_impclone.metrics.force;"
        "print(sorted(m for m in ('torch', 'lerobot', 'gymnasium') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "[]"
