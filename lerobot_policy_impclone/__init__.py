import lerobot_impclone.plugin  # noqa: F401  (LeRobot's prefix discovery imports this name; registration lives there)
