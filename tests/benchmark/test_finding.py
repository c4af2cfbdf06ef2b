"""The finding the benchmark rests on, pinned: a constant turn maximises the paper's reward in
``ObstacleAvoidance-v0``, and every trained learner beats it on the progress reward."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import cfql.envs  # noqa: F401  (registers the environments)
from cfql.benchmark import suite
from cfql.benchmark.evaluate import evaluate
from cfql.benchmark.policies import GreedyPolicy, baseline
from cfql.benchmark.train import train


def test_spin_scores_the_ceiling_of_the_paper_reward_in_v0():
    for start in range(3):
        env = gym.make("cfql/ObstacleAvoidance-v0")
        env.reset(seed=start, options={"start": start})
        total, collisions = 0.0, 0
        for _ in range(1000):
            _, r, term, trunc, info = env.step(0)
            total += r
            collisions += int(info["collided"])
        assert trunc and not term
        assert total == 1000.0 and collisions == 0


@pytest.mark.parametrize("agent", ["ql", "fql", "cfql"])
def test_trained_learners_beat_spin_on_progress(agent):
    arena = suite.arena("gen-medium-1")
    spin = evaluate(baseline("spin"), arena, 10, 1000, seed=11)["summary"]["progress_reward"]
    scores = []
    for seed in range(3):
        q = train(agent, suite.arena(suite.train_name(seed)), 10_000, seed)["q"]
        e = evaluate(GreedyPolicy(agent, q), arena, 10, 1000, seed=11)
        scores.append(e["summary"]["progress_reward"]["mean"])
    assert spin["median"] == 0.0
    assert np.median(scores) > 200.0, scores
