"""Gymnasium environments of the cfql simulator, registered on import.

``import cfql.envs`` registers:

* ``cfql/ObstacleAvoidance-v0`` (:class:`ObstacleAvoidanceEnv`): the paper's
  obstacle-avoidance task with its QL reward, 1000 steps per episode. A constant turn on the
  spot maximises that reward.
* ``cfql/ObstacleAvoidance-v1`` (:class:`ObstacleAvoidanceProgressEnv`): the same task with the
  progress reward (forward travel, -1 per refused move), which no constant action maximises.
* ``cfql/Navigation-v0`` (:class:`NavigationEnv`): reach the light, with the
  paper's search-target reward, 3000 steps at most.

Each also has a vector version over the batched simulator (:mod:`cfql.envs.vector`),
registered as its ``vector_entry_point``, so ``gymnasium.make_vec`` steps all robots in one
call into the C kernel.

Example::

    import gymnasium as gym
    import cfql.envs  # noqa: F401
    env = gym.make("cfql/ObstacleAvoidance-v0")
    obs, info = env.reset(seed=0)
    envs = gym.make_vec("cfql/ObstacleAvoidance-v0", num_envs=1024)
    obs, infos = envs.reset(seed=0)          # sub-env i is seeded with 0 + i
"""

from __future__ import annotations

import gymnasium

from cfql.envs.robot_envs import NavigationEnv, ObstacleAvoidanceEnv, ObstacleAvoidanceProgressEnv

__all__ = ["NavigationEnv", "ObstacleAvoidanceEnv", "ObstacleAvoidanceProgressEnv"]

_ENVS = {
    "cfql/ObstacleAvoidance-v0": ("ObstacleAvoidanceEnv", "ObstacleAvoidanceVectorEnv", 1000),
    "cfql/ObstacleAvoidance-v1": ("ObstacleAvoidanceProgressEnv",
                                  "ObstacleAvoidanceProgressVectorEnv", 1000),
    "cfql/Navigation-v0": ("NavigationEnv", "NavigationVectorEnv", 3000),
}

for _id, (_single, _vector, _steps) in _ENVS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=f"cfql.envs.robot_envs:{_single}",
                           vector_entry_point=f"cfql.envs.vector:{_vector}",
                           max_episode_steps=_steps)
