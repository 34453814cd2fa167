"""Gymnasium envs of the simulated CRANE-X7 bilateral pair and the LeRobot env config `crane_x7`.

Importing this package registers the gymnasium ids (also inside AsyncVectorEnv's forkserver workers, which import
it when they unpickle a `CraneX7EnvConfig`); the env itself (MuJoCo) is only imported by `gym.make`.
"""

import gymnasium as gym

from .configs import ENV_IDS, CraneX7EnvConfig

for _task, _gym_id in ENV_IDS.items():
    if _gym_id not in gym.registry:
        gym.register(
            _gym_id,
            entry_point="lerobot_impclone.envs.crane_x7_env:CraneX7Env",
            kwargs={"task": _task},
            max_episode_steps=CraneX7EnvConfig.episode_length,
        )

__all__ = ["CraneX7EnvConfig", "ENV_IDS"]
