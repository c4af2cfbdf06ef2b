"""``cfql/ObstacleAvoidance-v1``: the progress reward, Gymnasium's checker, single = vector."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import cfql.envs  # noqa: F401


def test_v1_passes_the_gymnasium_checker():
    import warnings

    env = gym.make("cfql/ObstacleAvoidance-v1")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def _total(env_id: str, policy, start: int = 0, steps: int = 1000) -> float:
    env = gym.make(env_id)
    obs, _ = env.reset(seed=start, options={"start": start})
    total = 0.0
    for _ in range(steps):
        obs, r, _, _, _ = env.step(policy(obs))
        total += r
    return total


def test_a_constant_action_no_longer_maximises_the_reward():
    spin = lambda obs: 0  # noqa: E731
    forward = lambda obs: 1  # noqa: E731

    def reactive(obs):  # Forward when both IR readings are far, else turn away.
        if obs[0] <= 100 and obs[1] <= 100:
            return 1
        return 2 if obs[0] > obs[1] else 0

    for start in range(3):
        assert _total("cfql/ObstacleAvoidance-v0", spin, start) == 1000.0
        assert _total("cfql/ObstacleAvoidance-v1", spin, start) == 0.0
        avoid = _total("cfql/ObstacleAvoidance-v1", reactive, start)
        assert avoid > 500.0 > _total("cfql/ObstacleAvoidance-v1", forward, start)


@pytest.mark.parametrize("seed", [0, 5])
def test_vector_v1_equals_single_envs(seed):
    n = 4
    venv = gym.make_vec("cfql/ObstacleAvoidance-v1", num_envs=n)
    singles = [gym.make("cfql/ObstacleAvoidance-v1") for _ in range(n)]
    vobs, _ = venv.reset(seed=seed)
    sobs = np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(singles)])
    assert np.array_equal(vobs, sobs)
    rng = np.random.default_rng(seed)
    for _ in range(300):
        acts = rng.integers(0, 3, n)
        vobs, vr, _, _, _ = venv.step(acts)
        out = [e.step(int(a)) for e, a in zip(singles, acts, strict=True)]
        assert np.array_equal(vobs, np.stack([o[0] for o in out]))
        assert np.array_equal(vr, np.array([o[1] for o in out]))
