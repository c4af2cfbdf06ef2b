"""Fixtures of the benchmark tests: a private build folder and a small trace."""

from __future__ import annotations

from pathlib import Path

import pytest
from benchtest_util import make


@pytest.fixture(scope="session")
def build(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A build folder of this test session holding the harness."""
    b = tmp_path_factory.mktemp("bench_build")
    make(b, "harness")
    return b


@pytest.fixture(scope="session")
def small_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 40-step trace CSV with varied values (content is irrelevant to the calibration)."""
    p = tmp_path_factory.mktemp("trace") / "small.csv"
    rows = ["step,ir0,ir1,light0,light1,reward"]
    rows += [f"{i},{(i * 37) % 1024},{(i * 53) % 1024},{(i * 11) % 600},{(i * 13) % 600},0"
             for i in range(40)]
    p.write_text("\n".join(rows) + "\n")
    return p
