"""Assemble the Arduino library (1.5 format) and its installable ZIP from ``core/``.

The C sources live once, in ``core/``; the library folder is built from them (``make arduino``
or ``python3 -m cfql.mcu.library --out build/arduino``)::

    cfql/
      library.properties  keywords.txt  README.md  LICENSE
      src/cfql.h          the top-level header the IDE discovers the library by
      src/cfql/*.h        the module headers (core/include/cfql/)
      src/*.c, src/*.h    the core (core/src/, its private headers included)
      examples/NAME/      every sketch of core/examples/

``core/`` itself is a library folder too, as it is in the repository (point the Arduino IDE or
PlatformIO at it, or link it into a sketchbook's ``libraries/``): ``core/src/cfql.h`` and
``core/src/cfql/*.h`` are one-line headers that forward to ``core/include/``, since those tools
put only ``src/`` on the include path. The assembled folder carries the real headers in their
place, and no forwarder.

``cfql-VERSION.zip`` holds that folder, as *Sketch -> Include Library -> Add .ZIP Library*
expects. Both are byte-for-byte reproducible (sorted entries, fixed timestamps).
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
import zipfile
from pathlib import Path

#: The repository root of a source checkout (this file is src/cfql/mcu/library.py).
CHECKOUT = Path(__file__).resolve().parents[3]
#: The installed package, which carries the core as ``cfql/core`` (and ``cfql/LICENSE``).
PACKAGE = Path(__file__).resolve().parents[1]


def _root() -> Path:
    """Where ``core/`` and ``LICENSE`` are: the source checkout, else the installed package."""
    if (CHECKOUT / "core" / "library.properties").is_file():
        return CHECKOUT
    return PACKAGE


#: The folder holding ``core/`` and ``LICENSE`` (a checkout's root, or the installed package).
ROOT = _root()
#: Fixed timestamp of every ZIP entry (the ZIP format's earliest date), for reproducible bytes.
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


class LibraryError(RuntimeError):
    """The sources needed to assemble the library are missing or inconsistent."""


def core_dir(root: Path = ROOT) -> Path:
    """``core/`` of the source checkout or of the installed package; raises
    :class:`LibraryError` when it is absent."""
    core = root / "core"
    if not (core / "library.properties").is_file() or not (core / "include" / "cfql.h").is_file():
        raise LibraryError(
            f"{core}: the cfql C sources are not there (the Arduino library and processor in the "
            "loop need a source checkout of cfql, or a wheel built from one)"
        )
    return core


def read_properties(path: Path) -> dict[str, str]:
    """``key=value`` lines of a ``library.properties`` file (comments and blanks skipped)."""
    props: dict[str, str] = {}
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if "=" not in line:
            raise LibraryError(f"{path}: line {n} is not key=value")
        key, value = line.split("=", 1)
        props[key.strip()] = value.strip()
    return props


def library_files(root: Path = ROOT) -> dict[str, Path]:
    """Every file of the library folder: path inside ``cfql/`` -> source file in the checkout."""
    core = core_dir(root)
    files: dict[str, Path] = {
        "library.properties": core / "library.properties",
        "keywords.txt": core / "keywords.txt",
        "README.md": core / "README.md",
        "LICENSE": root / "LICENSE",
        "src/cfql.h": core / "include" / "cfql.h",
    }
    for h in sorted((core / "include" / "cfql").glob("*.h")):
        files[f"src/cfql/{h.name}"] = h
    for c in sorted((core / "src").glob("*.[ch]")):
        if c.name != "cfql.h":  # core/src/cfql.h forwards to the real one, include/cfql.h.
            files[f"src/{c.name}"] = c
    for f in sorted((core / "examples").rglob("*")):
        if f.is_file():
            files[f"examples/{f.relative_to(core / 'examples').as_posix()}"] = f
    missing = [str(p) for p in files.values() if not p.is_file()]
    if missing:
        raise LibraryError(f"{missing[0]}: missing (needed by the Arduino library)")
    return files


def version(root: Path = ROOT) -> str:
    """The library's version from ``core/library.properties``."""
    v = read_properties(core_dir(root) / "library.properties").get("version", "")
    if not re.fullmatch(r"\d+\.\d+\.\d+", v):
        raise LibraryError(f"{core_dir(root) / 'library.properties'}: version must be X.Y.Z")
    return v


def assemble(out: Path, root: Path = ROOT) -> tuple[Path, Path]:
    """Write ``out/cfql/`` and ``out/cfql-VERSION.zip``; returns both paths.

    An existing ``out/cfql/`` is replaced whole, so no stale file survives; the ZIP is written
    to a temporary name and renamed.
    """
    files = library_files(root)
    out.mkdir(parents=True, exist_ok=True)
    folder = out / "cfql"
    stage = out / ".cfql.tmp"
    shutil.rmtree(stage, ignore_errors=True)
    for rel, src in files.items():
        dst = stage / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dst)
    shutil.rmtree(folder, ignore_errors=True)
    stage.rename(folder)
    zip_path = out / f"cfql-{version(root)}.zip"
    tmp = zip_path.with_suffix(".zip.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for rel in sorted(files):
            info = zipfile.ZipInfo(f"cfql/{rel}", date_time=_ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            z.writestr(info, (folder / rel).read_bytes())
    tmp.replace(zip_path)
    return folder, zip_path


def main(argv: list[str] | None = None) -> int:
    """``python3 -m cfql.mcu.library --out DIR``: exit 0, or 2 with one line on stderr."""
    ap = argparse.ArgumentParser(description="Assemble the cfql Arduino library and its ZIP.")
    ap.add_argument("--out", type=Path, default=ROOT / "build" / "arduino", help="output folder")
    args = ap.parse_args(argv)
    try:
        folder, zip_path = assemble(args.out)
    except (LibraryError, OSError) as exc:
        print(f"arduino library: {exc}", file=sys.stderr)
        return 2
    n = sum(1 for p in folder.rglob("*") if p.is_file())
    print(f"arduino library: {n} files -> {folder}/ and {zip_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
