"""Checked build caches: every cached file is validated before anything reads or loads it.

The firmware and harness builds under ``$CFQL_CACHE_DIR`` (:func:`cache_root`), the trade-off
sweep's build folder and the best-table searches are caches: anything may have been left in them
(a crashed build, a foreign or truncated file, a FIFO, a symlink, a directory in place of a
file). libsimavr and the dynamic loader trust what they are given, so a bad ELF would crash the
process with a signal; a FIFO would block a plain ``open()`` for ever. Every cache reader goes
through this module:

- :func:`read_regular` opens with ``O_NOFOLLOW | O_NONBLOCK`` and reads only a regular file of
  at most a given size (a FIFO, a device, a directory or a symlink is a bad entry, never read);
- :func:`elf_problem` checks an ELF image's header: magic, class, byte order, machine
  (``EM_AVR`` = 83 for firmware, the host's for shared libraries) and that its header tables
  lie inside the file;
- :func:`checked_entry` keeps a build folder ``kind/key/`` with a manifest (its ``done`` file)
  holding the SHA-256 of every file, recorded at build time and checked at every load; a bad
  entry is moved aside and rebuilt. A cache that cannot be read or rewritten is a
  :class:`CacheError`: one line naming the cache path (exit 2), never a traceback.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
import struct
import sys
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from cfql.errors import InputError

#: ELF ``e_machine`` of AVR firmware.
EM_AVR = 83
#: ELF ``e_machine`` of the host's shared libraries, by ``sys.byteorder``-independent arch name.
_HOST_MACHINES = {"x86_64": 62, "aarch64": 183, "arm64": 183, "i686": 3, "i386": 3,
                  "armv7l": 40, "riscv64": 243, "ppc64le": 21, "s390x": 22}
#: Name of an entry's manifest; its presence marks a finished build.
MANIFEST = "done"
#: Format of the manifest.
MANIFEST_FORMAT = "cfql-cache-1"
#: Largest manifest, bytes.
MAX_MANIFEST_BYTES = 1 << 20


class CacheError(InputError):
    """A cache cannot be read, checked or rebuilt (one line naming the cache path)."""


class BadEntry(ValueError):
    """A cached file failed its check (the message says why); the entry is rebuilt."""


def cache_root() -> Path:
    """``$CFQL_CACHE_DIR``, else ``$XDG_CACHE_HOME/cfql``, else ``~/.cache/cfql``."""
    if os.environ.get("CFQL_CACHE_DIR"):
        return Path(os.environ["CFQL_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "cfql"


def host_machine() -> int:
    """ELF ``e_machine`` of this host (0 when unknown: then any machine is accepted)."""
    return _HOST_MACHINES.get(os.uname().machine, 0)


def read_regular(path: Path, max_bytes: int) -> bytes:
    """The bytes of ``path`` if it is a regular file (not a symlink) of at most ``max_bytes``.

    ``O_NONBLOCK`` makes opening a FIFO return at once (it is then refused by its type, never
    read); ``O_NOFOLLOW`` refuses a symlink in the last component.

    Raises:
        BadEntry: Missing, not a regular file, a symlink, too big, or unreadable.
    """
    flags = os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise BadEntry(f"{path.name} is missing") from None
    except OSError as exc:
        raise BadEntry(f"{path.name} cannot be opened ({exc.strerror})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise BadEntry(f"{path.name} is not a regular file")
        if st.st_size > max_bytes:
            raise BadEntry(f"{path.name} has {st.st_size} bytes (at most {max_bytes})")
        chunks, left = [], max_bytes + 1
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
    except OSError as exc:
        raise BadEntry(f"{path.name} cannot be read ({exc.strerror})") from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > max_bytes:
        raise BadEntry(f"{path.name} grew past {max_bytes} bytes while read")
    return data


def elf_problem(data: bytes, machine: int, max_bytes: int) -> str | None:
    """Why ``data`` is not a whole ELF image for ``machine`` (0: any), or None when it is.

    Checks the magic, the class and byte order (32-bit little-endian for AVR, the host's native
    ones otherwise), the ELF version, ``e_machine``, a size in 52..``max_bytes`` bytes, and that
    the program and section header tables lie inside the file.
    """
    if not 52 <= len(data) <= max_bytes:
        return f"{len(data)} bytes is not a sane ELF size (52..{max_bytes})"
    if data[:4] != b"\x7fELF":
        return "no ELF magic"
    cls, order, version = data[4], data[5], data[6]
    want_cls = 1 if machine == EM_AVR else (2 if sys.maxsize > 2**32 else 1)
    want_order = 1 if machine == EM_AVR or sys.byteorder == "little" else 2
    if cls != want_cls or order != want_order or version != 1:
        return f"ELF class {cls} / byte order {order} / version {version} is not this target's"
    end = "<" if order == 1 else ">"
    if cls == 1:
        e_machine, = struct.unpack_from(end + "H", data, 18)
        phoff, shoff = struct.unpack_from(end + "II", data, 28)
        phentsize, phnum, shentsize, shnum = struct.unpack_from(end + "HHHH", data, 42)
    else:
        if len(data) < 64:
            return f"{len(data)} bytes is shorter than a 64-bit ELF header"
        e_machine, = struct.unpack_from(end + "H", data, 18)
        phoff, shoff = struct.unpack_from(end + "QQ", data, 32)
        phentsize, phnum, shentsize, shnum = struct.unpack_from(end + "HHHH", data, 54)
    if machine and e_machine != machine:
        return f"ELF machine {e_machine}, not {machine}"
    if phoff + phentsize * phnum > len(data) or shoff + shentsize * shnum > len(data):
        return "its header tables run past the end of the file (truncated)"
    shstrndx, = struct.unpack_from(end + "H", data, 50 if cls == 1 else 62)
    return _sections_problem(data, end, cls, shoff, shentsize, shnum, shstrndx)


_SHT_SYMTAB, _SHT_STRTAB, _SHT_NOBITS, _SHT_DYNSYM = 2, 3, 8, 11
#: Section type: bytes stored in the file; section flag: the section is loaded into memory.
SHT_PROGBITS, SHF_ALLOC = 1, 0x2


def _sections_problem(data: bytes, end: str, cls: int, shoff: int, shentsize: int, shnum: int,
                      shstrndx: int) -> str | None:
    """Why the section table is not one libelf can follow safely (a loader that trusts it reads
    out of bounds or a NULL name), or None. Every section lies inside the file, the section name
    table is a NUL-terminated string table, and each symbol table links to one, with every
    symbol's name inside it."""
    if shnum == 0:
        return "no section table"
    if shentsize != (40 if cls == 1 else 64):
        return f"section header size {shentsize}"
    fmt = end + ("10I" if cls == 1 else "IIQQQQIIQQ")
    secs = [struct.unpack_from(fmt, data, shoff + i * shentsize) for i in range(shnum)]

    def strtab_ok(i: int) -> bool:
        t, off, size = secs[i][1], secs[i][4], secs[i][5]
        return t == _SHT_STRTAB and size > 0 and data[off + size - 1] == 0

    for _name, typ, _f, _a, off, size, _l, _i, _al, _e in secs:
        if typ != _SHT_NOBITS and off + size > len(data):
            return "a section runs past the end of the file (truncated)"
    if shstrndx >= shnum or not strtab_ok(shstrndx):
        return "no valid section name table"
    if any(sec[0] >= secs[shstrndx][5] for sec in secs):
        return "a section name lies outside the name table"
    sym_size = 16 if cls == 1 else 24
    for _n, typ, _f, _a, off, size, link, _i, _al, entsize in secs:
        if typ not in (_SHT_SYMTAB, _SHT_DYNSYM):
            continue
        if link >= shnum or not strtab_ok(link) or entsize != sym_size or size % sym_size:
            return "a symbol table without a valid string table"
        limit = secs[link][5]
        if any(struct.unpack_from(end + "I", data, off + k)[0] >= limit
               for k in range(0, size, sym_size)):
            return "a symbol name lies outside its string table"
    return None


def elf_sections(data: bytes) -> list[tuple[str, int, int, int, int, int]]:
    """``(name, type, flags, address, file offset, size)`` of each section of an ELF image that
    passed :func:`elf_problem` (either class and byte order), in the order of its table."""
    cls, end = data[4], "<" if data[5] == 1 else ">"
    if cls == 1:
        shoff, = struct.unpack_from(end + "I", data, 32)
        shentsize, shnum, shstrndx = struct.unpack_from(end + "HHH", data, 46)
        fmt = end + "6I"
    else:
        shoff, = struct.unpack_from(end + "Q", data, 40)
        shentsize, shnum, shstrndx = struct.unpack_from(end + "HHH", data, 58)
        fmt = end + "IIQQQQ"
    heads = [struct.unpack_from(fmt, data, shoff + i * shentsize) for i in range(shnum)]
    names_off = heads[shstrndx][4]
    return [(data[names_off + name:data.index(b"\0", names_off + name)].decode("latin-1"),
             *rest) for name, *rest in heads]


def avr_footprint(data: bytes) -> tuple[int, int, int]:
    """``(flash, static RAM, highest flash address + 1)`` of an AVR image that passed
    :func:`elf_problem`, bytes: ``.text + .data``, ``.data + .bss``, and the end of the
    highest section placed in flash (addresses below ``0x800000``)."""
    sizes: dict[str, int] = {}
    flash_end = 0
    for name, typ, flags, addr, _off, size in elf_sections(data):
        sizes[name] = size
        if flags & SHF_ALLOC and typ != _SHT_NOBITS and addr < 0x800000:  # in flash
            flash_end = max(flash_end, addr + size)
    text, dat, bss = (sizes.get(k, 0) for k in (".text", ".data", ".bss"))
    return text + dat, dat + bss, max(flash_end, text + dat)


@dataclass(frozen=True)
class Spec:
    """What one file of a cache entry must be: its size limit and, for an ELF image, the
    machine (None: not an ELF; 0: any machine)."""

    max_bytes: int
    elf_machine: int | None = None


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def check_file(path: Path, spec: Spec) -> bytes:
    """The bytes of ``path`` when it passes ``spec``; raises :class:`BadEntry` otherwise."""
    data = read_regular(path, spec.max_bytes)
    if spec.elf_machine is not None:
        why = elf_problem(data, spec.elf_machine, spec.max_bytes)
        if why is not None:
            raise BadEntry(f"{path.name}: {why}")
    return data


def _read_manifest(folder: Path) -> dict[str, str]:
    try:
        doc = json.loads(read_regular(folder / MANIFEST, MAX_MANIFEST_BYTES))
    except ValueError as exc:  # BadEntry, or not JSON / not UTF-8.
        raise BadEntry(f"{MANIFEST}: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") != MANIFEST_FORMAT:
        raise BadEntry(f"{MANIFEST} is not a {MANIFEST_FORMAT} manifest")
    files = doc.get("files")
    if not isinstance(files, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in files.items()):
        raise BadEntry(f"{MANIFEST} has no valid files table")
    return files


def load_entry(folder: Path, specs: Mapping[str, Spec]) -> dict[str, bytes]:
    """Every file of a finished entry, checked: a real folder (not a symlink), a manifest
    naming exactly ``specs``' files, each passing its spec and its recorded SHA-256.

    Raises:
        BadEntry: Anything else (the entry is to be rebuilt).
    """
    try:
        st = os.lstat(folder)
    except FileNotFoundError:
        raise BadEntry("no entry") from None
    except OSError as exc:
        raise BadEntry(f"cannot stat the entry ({exc.strerror})") from None
    if not stat.S_ISDIR(st.st_mode):
        raise BadEntry("the entry is not a directory")
    recorded = _read_manifest(folder)
    if set(recorded) != set(specs):
        raise BadEntry(f"{MANIFEST} lists {sorted(recorded)}, not {sorted(specs)}")
    out = {}
    for name, spec in specs.items():
        data = check_file(folder / name, spec)
        if _digest(data) != recorded[name]:
            raise BadEntry(f"{name}: its SHA-256 differs from the one recorded at build time")
        out[name] = data
    return out


def write_manifest(folder: Path, specs: Mapping[str, Spec]) -> None:
    """Check the freshly built files of ``folder`` and record their SHA-256 (the manifest is
    written last: it marks the entry finished). Raises :class:`BadEntry` if a build made a file
    that fails its own spec."""
    files = {name: _digest(check_file(folder / name, spec)) for name, spec in specs.items()}
    text = json.dumps({"format": MANIFEST_FORMAT, "files": files}, indent=1, sort_keys=True)
    (folder / MANIFEST).write_text(text + "\n", encoding="utf-8")


def discard(path: Path) -> None:
    """Move a bad entry out of the way (renamed first, so a reader never sees half of it
    deleted), then remove it; whatever it is (folder, file, FIFO, symlink)."""
    try:
        os.lstat(path)
    except FileNotFoundError:
        return
    trash = path.with_name(f".bad-{path.name}-{os.getpid()}-{os.urandom(4).hex()}")
    os.rename(path, trash)
    if stat.S_ISDIR(os.lstat(trash).st_mode):
        shutil.rmtree(trash, ignore_errors=True)
    else:
        os.unlink(trash)


def _cache_error(what: str, where: Path, exc: BaseException) -> CacheError:
    reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    return CacheError(f"{what} cache {where}: cannot be read or rebuilt ({reason}); remove it "
                      "or set CFQL_CACHE_DIR (or CFQL_TRADEOFF_BUILD) to a writable folder")


def checked_entry(root: Path, kind: str, key: str, specs: Mapping[str, Spec],
                  build: Callable[[Path], None], what: str = "firmware") -> dict[str, bytes]:
    """The checked files of ``root/kind/key/``, built by ``build(tmp_dir)`` in a temporary
    folder and renamed into place when the entry is missing or bad.

    Args:
        root: The cache root (``$CFQL_CACHE_DIR`` or a build folder).
        kind: Sub-folder of one kind of build.
        key: The entry's key (a hash of every input).
        specs: The entry's files and what each must be.
        build: Makes the files in the folder it is given (raises its own errors).
        what: The cache's name in error lines.

    Returns:
        ``{file name: bytes}``, every file checked against its spec and its recorded SHA-256.

    Raises:
        CacheError: The cache cannot be written, or a fresh build fails its own check.
    """
    final = root / kind / key
    try:
        return load_entry(final, specs)
    except BadEntry:
        pass
    try:
        discard(final)
        final.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{key[:12]}.", dir=final.parent))
    except OSError as exc:
        raise _cache_error(what, final, exc) from None
    try:
        build(tmp)
        write_manifest(tmp, specs)
        try:
            tmp.rename(final)
        except OSError:
            # Another process finished the same build first (same key, same bytes): use its
            # copy if it checks; otherwise replace it by ours.
            try:
                return load_entry(final, specs)
            except BadEntry:
                discard(final)
                tmp.rename(final)
        return load_entry(final, specs)
    except BadEntry as exc:
        raise CacheError(f"{what} cache {final}: a fresh build fails its check ({exc})") from None
    except OSError as exc:
        raise _cache_error(what, final, exc) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def private_copy(data: bytes, suffix: str, what: str, where: Path,
                 beside: Path | None = None) -> Path:
    """``data`` (already checked) in a fresh private temporary file, so what is loaded is
    exactly what was checked, even if the cache changes meanwhile. The caller unlinks it.

    ``beside``: a folder to make it in first (for a shared library: the cache's own folder,
    which can map code, where the system's temporary folder may be mounted ``noexec``); the
    system's temporary folder when that fails."""
    last: OSError | None = None
    for folder in ([str(beside)] if beside is not None else []) + [None]:
        try:
            fd, name = tempfile.mkstemp(prefix=".cfql-load-", suffix=suffix, dir=folder)
        except OSError as exc:
            last = exc
            continue
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
        except OSError as exc:
            os.unlink(name)
            raise _cache_error(what, where, exc) from None
        return Path(name)
    assert last is not None
    raise _cache_error(what, where, last) from None


def tree_specs(folder: Path, elf_machine: Callable[[str], int | None],
               max_bytes: int) -> dict[str, Spec]:
    """A spec for every file under ``folder`` (relative POSIX names; the manifest left out)."""
    out = {}
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder).as_posix()
        if rel != MANIFEST and not p.is_symlink() and p.is_file():
            out[rel] = Spec(max_bytes, elf_machine(rel))
    return out


def check_tree(folder: Path, elf_machine: Callable[[str], int | None], max_bytes: int) -> None:
    """Keep a build folder that ``make`` fills (timestamps decide what it rebuilds) only while
    it is exactly what was recorded: every entry a real folder or regular file, every file
    listed in the manifest with its SHA-256 and passing its spec. Otherwise the whole folder is
    removed, so the build starts from scratch.

    Raises:
        CacheError: A bad folder cannot be removed.
    """
    try:
        os.lstat(folder)
    except FileNotFoundError:
        return
    try:
        if not stat.S_ISDIR(os.lstat(folder).st_mode):
            raise BadEntry("not a directory")
        recorded = _read_manifest(folder)
        for p in folder.rglob("*"):
            mode = os.lstat(p).st_mode
            rel = p.relative_to(folder).as_posix()
            if not (stat.S_ISDIR(mode) or stat.S_ISREG(mode)):
                raise BadEntry(f"{rel} is neither a folder nor a regular file")
            if stat.S_ISREG(mode) and rel != MANIFEST and rel not in recorded:
                raise BadEntry(f"{rel} is not in {MANIFEST}")
        for rel, digest in recorded.items():
            if rel.startswith("/") or ".." in Path(rel).parts:
                raise BadEntry(f"{MANIFEST} names {rel}, outside the folder")
            spec = Spec(max_bytes, elf_machine(rel))
            if _digest(check_file(folder / rel, spec)) != digest:
                raise BadEntry(f"{rel}: its SHA-256 differs from the one recorded")
    except (BadEntry, OSError):
        try:
            discard(folder)
        except OSError as exc:
            raise _cache_error("build", folder, exc) from None


def record_tree(folder: Path, elf_machine: Callable[[str], int | None], max_bytes: int) -> None:
    """Record the SHA-256 of every file of a build folder after a successful build.

    Raises:
        CacheError: A built file fails its spec, or the manifest cannot be written.
    """
    try:
        write_manifest(folder, tree_specs(folder, elf_machine, max_bytes))
    except BadEntry as exc:
        raise CacheError(f"build cache {folder}: a fresh build fails its check ({exc})") from None
    except OSError as exc:
        raise _cache_error("build", folder, exc) from None
