"""The evaluation loop's shortcuts equal what they replace: the coverage count, the greedy
policies' memo and the memoised start poses."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfql.benchmark import evaluate as ev
from cfql.benchmark.policies import LEARNERS, GreedyPolicy, make_learner
from cfql.rewards import action_pairs
from cfql.sim import SimParams, World, load_arena, resolve_arena


def test_cells_count_the_distinct_cells_of_each_robot() -> None:
    rng = np.random.default_rng(3)
    n, steps = 5, 3 * ev._Cells.FOLD + 17  # Several folds and a partial buffer.
    # Random walks of 0.5 to 5 cm a step, some of them through negative coordinates.
    xy = np.cumsum(rng.normal(0, 0.02, size=(steps, n, 2)), axis=0) + rng.uniform(-0.1, 1, (n, 2))
    cells = ev._Cells(n)
    sets: list[set[tuple[int, int]]] = [set() for _ in range(n)]
    for t in range(steps):
        cells.add(xy[t])
        for i, (x, y) in enumerate(xy[t].tolist()):
            sets[i].add((int(x // ev.CELL_M), int(y // ev.CELL_M)))
    assert cells.counts().tolist() == [len(s) for s in sets]
    assert min(len(s) for s in sets) > 1


@pytest.mark.parametrize("agent", LEARNERS)
def test_greedy_policy_acts_as_its_learner(agent: str) -> None:
    rng = np.random.default_rng(11)
    learner = make_learner(agent)
    table = rng.normal(0, 1, np.shape(learner.q))
    if agent == "cfql":
        table = rng.integers(0, 4000, np.shape(learner.q))
    learner.q = table
    policy = GreedyPolicy(agent, table)
    pairs = action_pairs("fig8")
    for _ in range(3):  # The memo fills on the first call and serves the others.
        sensors = rng.integers(0, 1024, size=(40, 4)).astype(np.uint16)
        sensors[:20, :2] = sensors[0, :2]  # Repeated readings within one batch.
        want = []
        for a, b in sensors[:, :2].tolist():
            w = learner.greedy(a, b)
            want.append(pairs[w].tolist() if agent == "ql" else list(w))
        assert policy.act(sensors, rng).tolist() == want


def test_start_poses_are_memoised_per_arena_parameters_size_and_seed() -> None:
    arena = load_arena(resolve_arena("cluttered"))
    world = World(arena, 6, SimParams.noiseless())
    a = ev._start_poses(world, 6, 5, ev._streams(5)[0])
    assert np.array_equal(a, ev.random_poses(world, 6, ev._streams(5)[0]))
    assert ev._start_poses(world, 6, 5, ev._streams(5)[0]) is a
    assert not a.flags.writeable
    assert not np.array_equal(ev._start_poses(world, 6, 6, ev._streams(6)[0]), a)
    big = World(arena, 6, replace(SimParams.noiseless(), robot_radius_m=0.04))
    c = ev._start_poses(big, 6, 5, ev._streams(5)[0])
    assert c is not a and np.array_equal(c, ev.random_poses(big, 6, ev._streams(5)[0]))
    # Another arena object (even an equal one) is another key.
    again = World(load_arena(resolve_arena("cluttered")), 6, SimParams.noiseless())
    b = ev._start_poses(again, 6, 5, ev._streams(5)[0])
    assert b is not a and np.array_equal(b, a)


@pytest.mark.parametrize("name", ["reactive", "wall-left", "fuzzy-onehot", "braitenberg",
                                  "random", "cfql"])
@pytest.mark.parametrize("robot", [None, "ir-gain-half"])
def test_evaluate_many_equals_one_evaluation_per_arena(name: str, robot: str | None) -> None:
    from cfql.benchmark.policies import baseline

    policy = GreedyPolicy("cfql", np.arange(27).reshape(9, 3) * 37 % 1000) if name == "cfql" \
        else baseline(name)
    assert policy.row_wise == (name != "random")
    arenas = [load_arena(resolve_arena(a)) for a in ("cluttered", "open", "reference")]
    seeds = [4, 9, 4]
    together = ev.evaluate_many(policy, arenas, 5, 120, seeds, robot=robot)
    alone = [ev.evaluate(policy, a, 5, 120, s, robot=robot)
             for a, s in zip(arenas, seeds, strict=True)]
    assert together == alone
    assert len({str(d["per_pose"]) for d in together}) == 3


def test_evaluate_many_wants_one_seed_per_arena() -> None:
    arena = load_arena(resolve_arena("open"))
    with pytest.raises(ValueError, match="one seed per arena"):
        ev.evaluate_many(GreedyPolicy("ql"), [arena, arena], 2, 5, [1])


def test_a_row_wise_policy_with_float_commands_is_refused_on_a_robot_variant() -> None:
    class Floats:
        name, row_wise = "floats", True

        def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
            return np.full((len(sensors), 2), 40.0)

    arenas = [load_arena(resolve_arena(a)) for a in ("open", "cluttered")]
    with pytest.raises(TypeError, match="integer speed units"):
        ev.evaluate_many(Floats(), arenas, 2, 5, [1, 2], robot="ir-gain-half")
    with pytest.raises(TypeError, match="integer speed units"):
        ev.evaluate(Floats(), arenas[0], 2, 5, 1, robot="ir-gain-half")
