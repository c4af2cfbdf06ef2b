"""Shared helpers of the reliability tests: run ``cfql`` in a subprocess, snapshot folders."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

#: A small valid arena; the bad-input cases damage one field of it.
BASE_ARENA = """\
name = "small"
[arena]
width_m = 1.0
height_m = 1.0
[light]
position_m = [0.85, 0.85]
[goal]
radius_m = 0.15
[[obstacles]]
shape = "box"
center_m = [0.5, 0.5]
size_m = [0.2, 0.05]
angle_deg = 30
[[obstacles]]
shape = "cylinder"
center_m = [0.3, 0.7]
radius_m = 0.04
[[obstacles]]
shape = "polygon"
vertices_m = [[0.6, 0.1], [0.7, 0.1], [0.65, 0.2]]
[[starts]]
position_m = [0.1, 0.1]
heading_deg = 0
"""


def run_cfql(
    *args: str, cwd: Path | None = None, timeout: float = 300
) -> subprocess.CompletedProcess:
    """``python -m cfql ARGS`` in a fresh interpreter, capturing text output."""
    env = dict(os.environ)
    env.pop("PYTHONHASHSEED", None)
    return subprocess.run(
        [sys.executable, "-m", "cfql", *args],
        cwd=str(cwd or REPO),
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def snapshot(folder: Path) -> dict[str, str]:
    """Relative path -> sha256 of every file under ``folder`` (and every folder, as "dir")."""
    if not folder.exists():
        return {}
    out: dict[str, str] = {}
    for p in sorted(folder.rglob("*")):
        rel = str(p.relative_to(folder))
        out[rel] = "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.fixture(scope="session")
def reference_arena() -> Path:
    """The shipped reference arena."""
    return REPO / "arenas" / "reference.toml"
