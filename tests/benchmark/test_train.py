"""The benchmark's training loop: several training arenas in turn, and a given start table."""

from __future__ import annotations

import numpy as np
import pytest

from cfql.benchmark import suite
from cfql.benchmark.train import new_learner, train


def _arenas(*indices: int) -> list:
    return [suite.arena(suite.train_name(i)) for i in indices]


@pytest.mark.parametrize("agent", ["ql", "cfql"])
def test_a_list_of_one_arena_is_that_arena(agent: str) -> None:
    a = _arenas(0)
    one = train(agent, a[0], 300, 4, episode_steps=100)
    listed = train(agent, a, 300, 4, episode_steps=100)
    assert one["q"].tobytes() == listed["q"].tobytes()
    assert one["rewards_paper_scale"] == listed["rewards_paper_scale"]


def test_episodes_take_the_arenas_in_turn() -> None:
    a0, a1 = _arenas(0, 1)
    turns = train("fql", [a0, a1], 200, 6, episode_steps=100)
    # The first episode runs in the first arena, the second in the next one.
    first = train("fql", a0, 100, 6, episode_steps=100)
    assert turns["rewards_paper_scale"][:100] == first["rewards_paper_scale"]
    same = train("fql", [a0, a0], 200, 6, episode_steps=100)
    assert turns["rewards_paper_scale"][100:] != same["rewards_paper_scale"][100:]
    with pytest.raises(ValueError, match="at least one arena"):
        train("fql", [], 10, 6)


@pytest.mark.parametrize("agent", ["ql", "fql", "cfql"])
def test_q0_is_the_start_table(agent: str) -> None:
    arena = _arenas(2)[0]
    initial = new_learner(agent, "progress", 0).q
    assert train(agent, arena, 200, 8, q0=initial)["q"].tobytes() == \
        train(agent, arena, 200, 8)["q"].tobytes()
    start = train(agent, arena, 300, 1)["q"]
    seen = train(agent, arena, 100, 8, q0=start, checkpoints=[0],
                 on_checkpoint=lambda step, q: np.array(q))["checkpoints"]
    assert seen[0].tobytes() == np.asarray(start).tobytes()
