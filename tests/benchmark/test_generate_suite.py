"""Generated arenas: valid, reachable, all three shapes, deterministic; the suite loads."""

from __future__ import annotations

import pytest

from cfql.benchmark import suite
from cfql.benchmark.generate import DENSITIES, generate_arena
from cfql.sim.reach import unreachable_starts


@pytest.mark.parametrize("density", list(DENSITIES))
def test_generated_arena_is_deterministic_and_has_every_shape(density, tmp_path):
    a, b = generate_arena(7, density), generate_arena(7, density)
    assert a == b
    assert a != generate_arena(8, density)
    for shape in ("box", "cylinder", "polygon"):
        assert f'shape = "{shape}"' in a


def test_every_suite_and_training_arena_loads_and_is_reachable():
    names = suite.suite_names(quick=False) + [suite.train_name(i) for i in range(3)]
    counts = {}
    for name in names:
        arena = suite.arena(name)
        assert len(arena.starts) >= 3 if name.startswith("gen-") else arena.starts
        assert unreachable_starts(arena, 0.0285) == []
        counts[name] = len(arena.obstacles)
    gen = [n for n in names if n.startswith("gen-")]
    assert len(gen) >= 10 and {n.split("-")[1] for n in gen} == set(DENSITIES)
    lows = [counts[n] for n in gen if "-low-" in n]
    highs = [counts[n] for n in gen if "-high-" in n]
    assert min(highs) > max(lows)


@pytest.mark.parametrize("kwargs, match", [
    ({"seed": -1}, "seed"), ({"seed": 1, "density": "dense"}, "density"),
    ({"seed": 1, "size_m": 0.1}, "size"), ({"seed": 1, "size_m": float("nan")}, "size"),
])
def test_bad_generator_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        generate_arena(**kwargs)
