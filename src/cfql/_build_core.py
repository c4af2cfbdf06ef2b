"""cffi build script for ``cfql._core``: the C99 core compiled for the host.

The declarations Python sees are in the ``_cdef_*.h`` files next to this
script (plain declarations, no preprocessor lines; ``...;`` lets cffi fill in
struct layouts from the real headers). Every ``core/src/*.c`` is compiled in,
so the simulator runs exactly the firmware's code.
"""

from __future__ import annotations

import glob
import os

from cffi import FFI

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def _rel(path: str) -> str:
    # setuptools wants source paths relative to the project root.
    return os.path.relpath(path, ROOT)


ffibuilder = FFI()
for cdef in sorted(glob.glob(os.path.join(HERE, "_cdef_*.h"))):
    with open(cdef, encoding="utf-8") as f:
        ffibuilder.cdef(f.read())

ffibuilder.set_source(
    "cfql._core",
    '#include "cfql/core.h"\n',
    sources=[_rel(p) for p in sorted(glob.glob(os.path.join(ROOT, "core", "src", "*.c")))],
    include_dirs=[_rel(os.path.join(ROOT, "core", "include"))],
    extra_compile_args=["-std=c99", "-O2", "-Wall", "-Wextra"],
)

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)
