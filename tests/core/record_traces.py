"""Records the sensor traces that tests/core/test_fql_oracle.py replays.

Each trace is a closed-loop run of the C FQL learner (default parameters, epsilon 0.2 so that
exploration is exercised) in the scripted world, written as CSV ``step,ir0,ir1,reward`` (reward
on the QL/FQL scale, from the inputs of that step). Regenerate with::

    python3 tests/core/record_traces.py
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fql_oracle import avoid_reward  # noqa: E402
from scripted_world import random_start  # noqa: E402

from cfql.learners import FQL  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"
SEEDS = (11, 12, 14)
STEPS = 1500


def record(seed: int, steps: int = STEPS) -> list[tuple[int, int, int]]:
    """(ir0, ir1, reward) per step of one closed-loop FQL run."""
    rng = np.random.default_rng(seed)
    world = random_start(rng)
    agent = FQL(seed=rng, epsilon=0.2)
    rows = []
    for _ in range(steps):
        ir0, ir1 = world.sense()
        reward = avoid_reward(ir0, ir1)
        agent.learn(float(reward), ir0, ir1)
        rows.append((ir0, ir1, reward))
        world.step(*agent.act(ir0, ir1))
    return rows


def main() -> None:
    DATA.mkdir(exist_ok=True)
    for seed in SEEDS:
        rows = record(seed)
        path = DATA / f"fql_trace_{seed}.csv"
        with open(path, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(["step", "ir0", "ir1", "reward"])
            for i, row in enumerate(rows):
                w.writerow([i, *row])
        near = sum(1 for r in rows if r[0] > 0 or r[1] > 0)
        print(f"{path}: {len(rows)} steps, {near} with an obstacle in IR range")


if __name__ == "__main__":
    main()
