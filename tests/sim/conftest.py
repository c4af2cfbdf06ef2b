"""Shared fixtures of the simulator tests."""

from __future__ import annotations

import pytest

from cfql.sim import Arena, load_arena

from .helpers import ARENAS


@pytest.fixture(scope="session")
def reference_arena() -> Arena:
    return load_arena(ARENAS / "reference.toml")


@pytest.fixture(scope="session")
def cluttered_arena() -> Arena:
    return load_arena(ARENAS / "cluttered.toml")
