"""Fixtures of the firmware tests: the Arduino library installed from its ZIP into a fresh
sketchbook, and a private build cache for the processor-in-the-loop firmware."""

from __future__ import annotations

import os
import zipfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from cfql.mcu import library


@pytest.fixture(scope="session")
def assembled(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """``(library folder, ZIP)`` as ``make arduino`` writes them."""
    return library.assemble(tmp_path_factory.mktemp("arduino"))


@pytest.fixture(scope="session")
def sketchbook_libraries(
    assembled: tuple[Path, Path], tmp_path_factory: pytest.TempPathFactory
) -> Path:
    """A fresh sketchbook's ``libraries/`` folder with the library installed from the ZIP, as
    *Sketch -> Include Library -> Add .ZIP Library* installs it (the ZIP's top folder)."""
    libs = tmp_path_factory.mktemp("sketchbook") / "libraries"
    libs.mkdir()
    with zipfile.ZipFile(assembled[1]) as z:
        z.extractall(libs)
    return libs


@pytest.fixture(scope="session", autouse=True)
def pil_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """Firmware and harness builds of this session go to a private cache (built from scratch,
    as on a fresh machine)."""
    cache = tmp_path_factory.mktemp("cfql_cache")
    old = os.environ.get("CFQL_CACHE_DIR")
    os.environ["CFQL_CACHE_DIR"] = str(cache)
    yield cache
    if old is None:
        os.environ.pop("CFQL_CACHE_DIR", None)
    else:
        os.environ["CFQL_CACHE_DIR"] = old
