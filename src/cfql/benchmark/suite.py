"""The benchmark's arenas: generated obstacle fields at three densities, plus the shipped ones.

Arenas are named ``gen-<density>-<seed>`` and regenerated on demand from (density, seed), which
is cheap and deterministic, so a task carries only names and runs anywhere (a worker process or
a Ray node) without shared files. Each process keeps the arenas it has loaded.

- The full suite: 4 generated arenas per density (seeds 1..4) and the shipped ``reference``,
  ``open`` and ``cluttered``. The targets are judged on the medium and high density ones.
- The quick suite: 2 per density and ``reference``.
- Training arenas are generated too (medium density, seeds from ``TRAIN_SEED_BASE``), so no
  learner is ever evaluated on the arena it learned in.
"""

from __future__ import annotations

import functools
from typing import Any

from cfql.benchmark.generate import DENSITIES, generate

SHIPPED = ("reference", "open", "cluttered")
#: Generated training arena of seed index i: medium density, seed TRAIN_SEED_BASE + i.
TRAIN_SEED_BASE = 10_000
TARGET_DENSITIES = ("medium", "high")


def suite_names(quick: bool) -> list[str]:
    """Arena names of the full or the quick suite, generated ones first."""
    per = 2 if quick else 4
    names = [f"gen-{d}-{s}" for d in DENSITIES for s in range(1, per + 1)]
    return names + (["reference"] if quick else list(SHIPPED))


def target_names(quick: bool) -> list[str]:
    """The generated medium and high density arenas of a suite (where targets are judged)."""
    return [n for n in suite_names(quick) if n.split("-")[1:2] and
            n.split("-")[1] in TARGET_DENSITIES and n.startswith("gen-")]


def train_name(seed_index: int) -> str:
    """The training arena of one seed index."""
    return f"gen-medium-{TRAIN_SEED_BASE + seed_index}"


@functools.lru_cache(maxsize=64)
def arena(name: str) -> Any:
    """The loaded arena ``name``: ``gen-<density>-<seed>`` or a shipped arena's name."""
    from cfql.sim import load_arena, resolve_arena

    if name.startswith("gen-"):
        _, density, seed = name.split("-")
        return generate(int(seed), density)[1]
    return load_arena(resolve_arena(name))
