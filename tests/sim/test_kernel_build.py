"""The kernel's C source builds warning-free under the house flags (C99, -Werror)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "cfql" / "sim" / "kernel.c"
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-Wshadow", "-Wconversion",
         "-Wno-sign-conversion", "-O2", "-c"]


@pytest.mark.parametrize("cc", ["gcc", "clang"])
@pytest.mark.parametrize("openmp", [False, True])
def test_kernel_compiles_without_warnings(cc: str, openmp: bool, tmp_path: Path) -> None:
    if shutil.which(cc) is None:
        pytest.skip(f"{cc} not installed")
    extra = ["-fopenmp"] if openmp else []
    if openmp and cc == "clang":
        extra = []  # clang's OpenMP runtime headers are optional; the pragmas are ignored.
    res = subprocess.run([cc, *FLAGS, *extra, str(SRC), "-o", str(tmp_path / "k.o")],
                         capture_output=True, text=True, check=False)
    assert res.returncode == 0, res.stderr
