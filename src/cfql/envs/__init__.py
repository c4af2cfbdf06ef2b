"""Gymnasium environments of the cfql simulator, registered on import.

``import cfql.envs`` registers:

* ``cfql/ObstacleAvoidance-v0`` (:class:`ObstacleAvoidanceEnv`): the paper's
  obstacle-avoidance task with its QL reward, 1000 steps per episode.
* ``cfql/Navigation-v0`` (:class:`NavigationEnv`): reach the light, with the
  paper's search-target reward, 3000 steps at most.

Example::

    import gymnasium as gym
    import cfql.envs  # noqa: F401
    env = gym.make("cfql/ObstacleAvoidance-v0")
    obs, info = env.reset(seed=0)
"""

from __future__ import annotations

import gymnasium

from cfql.envs.robot_envs import NavigationEnv, ObstacleAvoidanceEnv

__all__ = ["NavigationEnv", "ObstacleAvoidanceEnv"]

_ENVS = {
    "cfql/ObstacleAvoidance-v0": ("cfql.envs.robot_envs:ObstacleAvoidanceEnv", 1000),
    "cfql/Navigation-v0": ("cfql.envs.robot_envs:NavigationEnv", 3000),
}

for _id, (_entry, _steps) in _ENVS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=_entry, max_episode_steps=_steps)
