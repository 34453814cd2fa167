"""Register every LeRobot type of this package: import this module before LeRobot parses a config or checkpoint."""

from lerobot_impclone import envs, policies, robots, teleoperators  # noqa: F401
