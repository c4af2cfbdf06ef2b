"""Host builds of the C core with other compile-time options, for the sweep's learning runs.

Each option set is compiled once (cffi, the same sources and flags as ``cfql._core``) into
``BUILD/cores/<key>/`` and loaded as its own extension module, so one process can run learners
of several builds side by side. The build is atomic (a temporary folder renamed into place), so
parallel workers that need the same build never see half of it; the first to finish wins and
the others use its module. Nothing in the folder is trusted (:mod:`cfql.mcu.cache`): the module
is loaded only when it is a regular file, a whole host ELF library and has the SHA-256 recorded
when it was built; otherwise it is rebuilt, and it is loaded from a private copy of the checked
bytes.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import shutil
from pathlib import Path
from typing import Any

from cfql.errors import InputError
from cfql.mcu import cache as C

#: The repository root of a source checkout (the sweep builds the core from ``core/``).
ROOT = Path(__file__).resolve().parents[3]


def source_root() -> Path:
    """The source tree the sweep builds from; an :class:`InputError` when there is none."""
    needed = (ROOT / "core" / "src", ROOT / "bench" / "Makefile", ROOT / "bench" / "mcu",
              ROOT / "core" / "scripts" / "avr_check.py")
    missing = [str(p.relative_to(ROOT)) for p in needed if not p.exists()]
    if missing:
        raise InputError(f"cfql tradeoff builds the C core and its firmware from a source "
                         f"checkout; {ROOT} has no {', '.join(missing)}")
    return ROOT


def build_dir() -> Path:
    """Where builds are kept: ``$CFQL_TRADEOFF_BUILD`` or ``build/tradeoff`` of the checkout."""
    return Path(os.environ.get("CFQL_TRADEOFF_BUILD") or ROOT / "build" / "tradeoff")


@functools.lru_cache(maxsize=1)
def sources_hash() -> str:
    """SHA-256 of everything a core build is made of (sources, headers, build scripts)."""
    h = hashlib.sha256()
    files = sorted((ROOT / "core" / "src").glob("*.[ch]")) + sorted(
        (ROOT / "core" / "include").rglob("*.h")) + [
        Path(__file__).resolve().parents[1] / "_build_core.py",
        Path(__file__).resolve().parents[1] / "_cdef.py"]
    for f in files:
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def core_key(defines: dict[str, int]) -> str:
    """Identity of one build: the options and the sources."""
    text = " ".join(f"{k}={v}" for k, v in sorted(defines.items())) + "|" + sources_hash()
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _module_name(key: str) -> str:
    return f"_cfql_core_{key}"


#: Largest core module accepted from the build folder, bytes.
MAX_SO_BYTES = 64 << 20


def _specs(name: str) -> dict[str, C.Spec]:
    return {f"{name}.so": C.Spec(MAX_SO_BYTES, C.host_machine())}


def _built(defines: dict[str, int]) -> tuple[Path, bytes]:
    """The module's path in the build folder and its checked bytes (built if missing or bad).

    Raises:
        InputError: The build folder cannot be written, or a fresh build fails its check.
    """
    from cfql import _build_core

    key = core_key(defines)
    name = _module_name(key)

    def build(tmp: Path) -> None:
        ffi = _build_core.make_ffibuilder({k: str(v) for k, v in defines.items()}, module=name,
                                          relative=False)
        work = tmp / "work"
        built = Path(ffi.compile(tmpdir=str(work), verbose=False))
        # One fixed file name: the loader needs the module name, not the file's.
        built.rename(tmp / f"{name}.so")
        shutil.rmtree(work, ignore_errors=True)

    files = C.checked_entry(build_dir(), "cores", key, _specs(name), build, what="trade-off build")
    return build_dir() / "cores" / key / f"{name}.so", files[f"{name}.so"]


def build_core(defines: dict[str, int]) -> Path:
    """Compile the core with ``defines`` (once per option set and sources); the module's path
    (checked: a whole host library with its recorded SHA-256)."""
    return _built(defines)[0]


@functools.cache
def _load(defines: tuple[tuple[str, int], ...], name: str) -> Any:
    path, data = _built(dict(defines))
    # Load the checked bytes themselves (a private copy): the folder may change after the check.
    copy = C.private_copy(data, ".so", "trade-off build", path.parent,
                          beside=path.parent.parent)
    try:
        loader = importlib.machinery.ExtensionFileLoader(name, str(copy))
        spec = importlib.util.spec_from_file_location(name, str(copy), loader=loader)
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    finally:
        copy.unlink(missing_ok=True)
    return module


def load_core(defines: dict[str, int]) -> Any:
    """The core built with ``defines`` as a module with ``ffi`` and ``lib`` (built if needed).

    With no options it is the package's own ``cfql._core``.
    """
    if not defines:
        from cfql import _core

        return _core
    return _load(tuple(sorted(defines.items())), _module_name(core_key(defines)))
