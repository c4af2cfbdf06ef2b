"""Every registered cfql environment: env_checker, determinism, pickling, rewards."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import cfql.envs  # noqa: F401  (registers the environments)
from cfql.envs.robot_envs import avoid_reward, seek_reward
from cfql.sim import SimParams

IDS = ["cfql/ObstacleAvoidance-v0", "cfql/ObstacleAvoidance-v1", "cfql/Navigation-v0"]


def test_all_cfql_envs_are_covered() -> None:
    registered = sorted(k for k in gym.registry if k.startswith("cfql/"))
    assert registered == sorted(IDS)


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_without_warnings(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Gymnasium points v0's users at v1; v0 is kept on purpose (the paper's reward).
        warnings.filterwarnings("ignore", message=".*is out of date.*")
        env = gym.make(env_id)
        check_env(env.unwrapped, skip_render_check=False)
        rgb = gym.make(env_id, render_mode="rgb_array")
        rgb.reset(seed=0)
        img = rgb.render()
        assert img.ndim == 3 and img.shape[2] == 3 and img.dtype == np.uint8


def _rollout(env: gym.Env, seed: int, steps: int = 300) -> list:
    obs, _ = env.reset(seed=seed)
    out = [obs.tobytes()]
    actions = np.random.default_rng(seed).integers(0, 3, size=steps)
    for a in actions:
        obs, r, term, trunc, info = env.step(int(a))
        out.append((obs.tobytes(), r, term, trunc, info["pose"].tobytes()))
        if term or trunc:
            break
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_rollout(env_id: str) -> None:
    a, b = _rollout(gym.make(env_id), 3), _rollout(gym.make(env_id), 3)
    assert a == b
    assert _rollout(gym.make(env_id), 4) != a


@pytest.mark.parametrize("env_id", IDS)
def test_pickle_mid_episode(env_id: str) -> None:
    env = gym.make(env_id)
    env.reset(seed=5)
    for _ in range(20):
        env.step(1)
    clone = pickle.loads(pickle.dumps(env))
    for a in [0, 1, 2, 1, 1, 0] * 10:
        ra, rb = env.step(a), clone.step(a)
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[1:4] == rb[1:4]
        np.testing.assert_array_equal(ra[4]["pose"], rb[4]["pose"])


def test_avoid_episode_truncates_after_1000_steps() -> None:
    env = gym.make("cfql/ObstacleAvoidance-v0")
    env.reset(seed=0, options={"start": 1})
    steps = 0
    while True:
        _, r, term, trunc, _ = env.step(1)
        steps += 1
        assert r in (-1.0, 0.0, 1.0) and not term
        if trunc:
            break
    assert steps == 1000


def test_rewards_follow_the_paper_thresholds() -> None:
    assert avoid_reward(np.array([100, 100, 0, 0])) == 1.0
    assert avoid_reward(np.array([101, 100, 0, 0])) == 0.0
    assert avoid_reward(np.array([101, 500, 0, 0])) == -1.0
    assert seek_reward(np.array([0, 0, 301, 301])) == 2.0
    assert seek_reward(np.array([0, 0, 300, 301])) == -1.0
    assert seek_reward(np.array([0, 0, 300, 300])) == -2.0


def test_navigation_terminates_at_the_light() -> None:
    # Drive a simple light-follower from a start with a clear view: it must terminate
    # within the goal radius with the +2 reward.
    env = gym.make("cfql/Navigation-v0", arena="open", params=SimParams.noiseless())
    obs, info = env.reset(seed=0, options={"start": 0})
    for _ in range(2000):
        action = 1 if abs(int(obs[2]) - int(obs[3])) < 4 else (0 if obs[2] > obs[3] else 2)
        obs, r, term, trunc, info = env.step(action)
        if term:
            break
    assert term and r == 2.0
    assert info["distance_m"] <= env.unwrapped.arena.goal_radius_m


def test_bad_arguments() -> None:
    with pytest.raises(ValueError):
        gym.make("cfql/ObstacleAvoidance-v0", forward_speed=0)
    env = gym.make("cfql/ObstacleAvoidance-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(3)
