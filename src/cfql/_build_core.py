"""cffi build script for ``cfql._core``: the C99 core compiled for the host.

The declarations Python sees are generated from ``core/include/cfql/*.h`` at build time
(``_cdef.py``), preprocessed with the same ``-D`` flags as the sources, so the headers are the
only place the contract is written. Compile-time options of the core (cfql/*.h documents
each) are passed as ``CFQL_CORE_DEFINES="NAME=VALUE ..."`` in the environment. Every
``core/src/*.c`` is compiled in, so the simulator runs exactly the firmware's code.
"""

from __future__ import annotations

import glob
import importlib.util
import os
from collections.abc import Mapping

from cffi import FFI

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def _load_cdef_module():  # noqa: ANN202 (a module object)
    # Loaded by path: the build hook must not import the cfql package itself.
    spec = importlib.util.spec_from_file_location("_cfql_cdef", os.path.join(HERE, "_cdef.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


_cdef = _load_cdef_module()


def _rel(path: str) -> str:
    # setuptools wants source paths relative to the project root.
    return os.path.relpath(path, ROOT)


def make_ffibuilder(defines: Mapping[str, str | None], module: str = "cfql._core",
                    relative: bool = True) -> FFI:
    """A cffi builder of the core with the given compile-time options.

    Args:
        defines: Macro name -> value (None: defined without a value), as ``-D`` flags.
        module: Full name of the extension module.
        relative: Source paths relative to the project root (setuptools); False for absolute
            paths (building from another directory, as the tests do).
    """
    path = _rel if relative else os.path.abspath
    # The benchmark trains CFQL with a decay schedule, which the firmware leaves out by default.
    defines = {"CFQL_CFQL_SCHEDULE": "1", **defines}
    cdef = _cdef.generate(defines)
    _cdef.check(cdef, defines)
    ffi = FFI()
    ffi.cdef(cdef)
    ffi.set_source(
        module,
        '#include "cfql/core.h"\n',
        sources=[path(p) for p in sorted(glob.glob(os.path.join(ROOT, "core", "src", "*.c")))],
        include_dirs=[path(os.path.join(ROOT, "core", "include"))],
        define_macros=[(k, v) for k, v in sorted(defines.items())],
        extra_compile_args=["-std=c99", "-O2", "-Wall", "-Wextra",
                            "-Werror=incompatible-pointer-types"],
    )
    return ffi


ffibuilder = make_ffibuilder(_cdef.parse_defines(os.environ.get("CFQL_CORE_DEFINES", "")))

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)
