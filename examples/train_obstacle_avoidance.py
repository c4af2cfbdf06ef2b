"""Train a tabular Q-learning policy on cfql's obstacle-avoidance env, 1024 robots at a time.

Plain NumPy on top of the Gymnasium vector env (``gymnasium.make_vec``), CPU only: the state is
the paper's 3 x 3 grid of IR levels (far / medium / near for each front sensor, Table 1), the
update is eq. (1), ``Q(s, a) += alpha * (r + gamma * max_a' Q(s', a') - Q(s, a))``, averaged
over the robots that visited (s, a) in a step. Prints the learned greedy policy and its mean
reward per step beside a uniformly random and an always-forward policy, all measured on fresh
episodes, and how often the learned policy drives forward.

The default env, ``cfql/ObstacleAvoidance-v1``, pays the progress reward (forward travel, -1 per
refused move): the learner drives forward in free space and turns away from obstacles, and beats
the constant turn (``spin``), random actions and driving straight on. With
``--env cfql/ObstacleAvoidance-v0`` (the paper's reward: +1 whenever both IR sensors read far)
it finds what that reward pays most for instead: turning on the spot, which never meets an
obstacle.

Usage::

    python examples/train_obstacle_avoidance.py [--env cfql/ObstacleAvoidance-v1]
        [--arena cluttered] [--num-envs 1024] [--steps 1000] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import cfql.envs  # noqa: F401  (registers the cfql environments)

#: IR reading thresholds of the levels far (<= 100), medium (<= 400) and near (> 400).
LEVELS = np.array([100, 400])


def state_of(obs: np.ndarray) -> np.ndarray:
    """(N,) state index 0..8: 3 * level(ir_left) + level(ir_right)."""
    levels = np.searchsorted(LEVELS, obs[:, :2], side="left")
    return 3 * levels[:, 0] + levels[:, 1]


def train(env_id: str, arena: str, num_envs: int, steps: int, seed: int, alpha: float = 0.1,
          gamma: float = 0.9, epsilon: float = 0.1) -> np.ndarray:
    """The learned (9, 3) q-table after ``steps`` vector steps of ``num_envs`` robots."""
    rng = np.random.default_rng(seed)
    envs = gym.make_vec(env_id, num_envs=num_envs, arena=arena)
    q = np.zeros((9, 3))
    obs, _ = envs.reset(seed=seed)
    s = state_of(obs)
    for _ in range(steps):
        explore = rng.random(num_envs) < epsilon
        a = np.where(explore, rng.integers(0, 3, num_envs), q[s].argmax(axis=1))
        obs, r, term, trunc, _ = envs.step(a)
        s2 = state_of(obs)
        target = r + gamma * q[s2].max(axis=1) * ~term
        # Mean TD error of each visited (s, a) over the batch, then one eq. (1) step.
        td_sum, visits = np.zeros((9, 3)), np.zeros((9, 3))
        np.add.at(td_sum, (s, a), target - q[s, a])
        np.add.at(visits, (s, a), 1)
        q += alpha * td_sum / np.maximum(visits, 1)
        s = s2
    envs.close()
    return q


def evaluate(env_id: str, arena: str, policy: Callable[[np.ndarray], np.ndarray],
             num_envs: int, steps: int, seed: int) -> tuple[float, float]:
    """(mean reward per step, share of forward actions) of ``policy`` (obs -> actions) on
    fresh episodes."""
    envs = gym.make_vec(env_id, num_envs=num_envs, arena=arena)
    obs, _ = envs.reset(seed=seed)
    total = forward = 0.0
    for _ in range(steps):
        actions = policy(obs)
        obs, r, _, _, _ = envs.step(actions)
        total += float(r.mean())
        forward += float((actions == 1).mean())
    envs.close()
    return total / steps, forward / steps


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="cfql/ObstacleAvoidance-v1")
    ap.add_argument("--arena", default="cluttered")
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    q = train(args.env, args.arena, args.num_envs, args.steps, args.seed)
    rng = np.random.default_rng(args.seed + 1)
    policies = {
        "learned": lambda o: q[state_of(o)].argmax(axis=1),
        "spin": lambda o: np.zeros(len(o), dtype=np.int64),
        "random": lambda o: rng.integers(0, 3, len(o)),
        "forward": lambda o: np.ones(len(o), dtype=np.int64),
    }
    results = {name: evaluate(args.env, args.arena, fn, args.num_envs, args.steps,
                              args.seed + 1000) for name, fn in policies.items()}
    names = ("left", "forward", "right")
    print("greedy action per state (ir_left level, ir_right level):")
    for i in range(9):
        print(f"  ({'fmn'[i // 3]}, {'fmn'[i % 3]}): {names[int(q[i].argmax())]:8s} q = "
              + " ".join(f"{v:6.2f}" for v in q[i]))
    for name, (reward, forward) in results.items():
        print(f"{name:8s} mean reward per step {reward:6.3f}, forward actions "
              f"{100 * forward:5.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
