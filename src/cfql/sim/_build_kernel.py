"""cffi build script for ``cfql.sim._kernel``: the simulator's compiled inner loop.

The declarations come from ``kernel.h`` (preprocessor lines dropped, since
cffi's cdef does not take them). The kernel is built with ``-O3`` and, when
the compiler supports it, OpenMP: each robot's update reads only its own row,
so threads give bit-identical results. ``-ffp-contract=off`` keeps the
arithmetic exactly as written, which the plain-Python reference in
``tests/sim/reference.py`` relies on; ``-fno-math-errno`` only drops the
errno bookkeeping of ``sqrt`` (its values are IEEE-exact either way), so
loops with square roots can be vectorised. ``-fno-wrapv`` undoes the
``-fwrapv`` of Python's own flags, which keeps GCC from vectorising loops that
mix index arithmetic with doubles; the kernel's integers never overflow (the
fuzz harness runs it under UBSan), so no value changes.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

from cffi import FFI

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))


def _rel(path: str) -> str:
    # setuptools wants source paths relative to the project root.
    return os.path.relpath(path, ROOT)


def _has_openmp() -> bool:
    """True when the C compiler builds and links ``-fopenmp`` code."""
    if os.environ.get("CFQL_NO_OPENMP"):
        return False
    cc = os.environ.get("CC", "cc")
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "t.c")
        with open(src, "w", encoding="utf-8") as f:
            f.write("#include <omp.h>\nint main(void){return omp_get_max_threads() < 1;}\n")
        try:
            res = subprocess.run([cc, "-fopenmp", src, "-o", os.path.join(tmp, "t")],
                                 capture_output=True, check=False)
        except OSError:
            return False
        return res.returncode == 0


def _cdef() -> str:
    with open(os.path.join(HERE, "kernel.h"), encoding="utf-8") as f:
        return "\n".join(line for line in f if not line.lstrip().startswith("#"))


_omp = ["-fopenmp"] if _has_openmp() else []
ffibuilder = FFI()
ffibuilder.cdef(_cdef())
ffibuilder.set_source(
    "cfql.sim._kernel",
    '#include "kernel.h"\n',
    sources=[_rel(os.path.join(HERE, "kernel.c"))],
    include_dirs=[_rel(HERE)],
    extra_compile_args=["-std=c99", "-O3", "-ffp-contract=off", "-fno-fast-math",
                        "-fno-math-errno", "-fno-wrapv", "-Wall", "-Wextra", *_omp],
    extra_link_args=[*_omp],
    libraries=["m"],
)

if __name__ == "__main__":
    print("OpenMP:", bool(_omp), file=sys.stderr)
    ffibuilder.compile(verbose=True)
