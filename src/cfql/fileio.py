"""Safe reads and crash-safe writes of user files.

Reads take regular files only (never a FIFO, a device or a folder) and refuse a file over a size
limit before reading it. Writes go to a temporary file beside the target and are renamed over
it, so readers never see a half-written file; a target that is a device, a FIFO, a socket or a
symlink to one of them is refused instead of being replaced. Output folders are built beside
``--out`` under a lock and published whole (:func:`published_dir`) or file by file
(:func:`staged_dir`); a failure leaves what was there before and names the user's path.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import fcntl
import json
import os
import shutil
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from cfql.errors import InputError

#: Stage and lock names beside ``--out``: ``.NAME.cfql-stage-XXXX``, ``.NAME.cfql-lock``.
STAGE_TAG = ".cfql-stage-"
OLD_TAG = ".cfql-old-"
LOCK_TAG = ".cfql-lock"
#: A file inside every published results folder, so a later run knows it may replace the folder.
MARKER = ".cfql-results"


class WriteError(InputError):
    """A write that failed (full disk, file size limit, permissions); ``strerror`` says why."""

    def __init__(self, path: str | os.PathLike[str], strerror: str) -> None:
        super().__init__(f"{path}: cannot write ({strerror})")
        self.strerror = strerror


def _kind(mode: int) -> str:
    """A human name for a file type that cfql refuses to read or replace."""
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def read_regular_file(path: str | os.PathLike[str], limit: int, what: str) -> bytes:
    """The bytes of ``path``, a regular file of at most ``limit`` bytes.

    The type and size are checked before anything is read, and again on the open descriptor
    (the path may change in between); a FIFO is opened non-blocking, so it cannot hang the
    check.

    Raises:
        InputError: ``"PATH: cannot read WHAT (...)"`` for a missing, unreadable, special or
            oversized file.
    """
    p = os.fspath(path)
    try:
        st = os.stat(p)
        if not stat.S_ISREG(st.st_mode):
            raise InputError(f"{p}: cannot read {what} (it is {_kind(st.st_mode)}, "
                             "not a regular file)")
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):
                raise InputError(f"{p}: cannot read {what} (it is {_kind(st.st_mode)}, "
                                 "not a regular file)")
            if st.st_size > limit:
                raise InputError(f"{p}: {what} is {st.st_size} bytes, over the limit of "
                                 f"{limit} bytes")
            chunks, total = [], 0
            while total <= limit:
                chunk = os.read(fd, min(1 << 20, limit + 1 - total))
                if not chunk:
                    break
                chunks.append(chunk)
                total += len(chunk)
        finally:
            os.close(fd)
    except OSError as exc:
        raise InputError(f"{p}: cannot read {what} ({exc.strerror or exc})") from None
    if total > limit:
        raise InputError(f"{p}: {what} is over the limit of {limit} bytes")
    return b"".join(chunks)


def writable_target(path: str | os.PathLike[str], option: str = "") -> Path:
    """The file to write for ``path``: itself, or the regular file a symlink points to.

    Raises:
        InputError: ``path`` is a folder, a device, a FIFO, a socket, a dangling symlink or a
            symlink to anything but a regular file (replacing it would destroy it).
    """
    p = Path(path)
    label = f"{option} {p}" if option else str(p)
    try:
        lst = os.lstat(p)
    except FileNotFoundError:
        return p
    except OSError as exc:
        raise InputError(f"{label}: cannot write ({exc.strerror})") from None
    if stat.S_ISREG(lst.st_mode):
        return p
    if stat.S_ISLNK(lst.st_mode):
        try:
            st = os.stat(p)
        except OSError:
            raise InputError(f"{label}: is a dangling symlink; refusing to write through "
                             "it") from None
        if stat.S_ISREG(st.st_mode):
            real = Path(os.path.realpath(p))
            try:
                same = os.path.samestat(os.lstat(real), st)
            except OSError:
                same = False
            if same:
                return real
            # A /proc/*/fd link to a deleted or unnamed file: writing "there" would create a
            # stray file named after it.
            raise InputError(f"{label}: is a symlink to a file without a usable name; "
                             "refusing to write through it")
        raise InputError(f"{label}: is a symlink to {_kind(st.st_mode)}; refusing to replace "
                         "it (give a new path or a regular file)")
    raise InputError(f"{label}: is {_kind(lst.st_mode)}; refusing to replace it (give a new "
                     "path or a regular file)")


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder and a rename.

    Raises:
        InputError: ``path`` is not a regular file or a new path (see :func:`writable_target`),
            or the write failed (full disk, file size limit, permissions); the message names
            ``path`` and the temporary file is removed.
    """
    target = writable_target(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except OSError as exc:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise WriteError(path, exc.strerror or str(exc)) from None
    except BaseException:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise


def dumps_json(obj: Any) -> bytes:
    """Canonical JSON bytes (sorted keys, fixed separators), so equal data gives equal bytes."""
    return (json.dumps(obj, sort_keys=True, indent=1, allow_nan=False) + "\n").encode()


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> None:
    """Write ``obj`` as canonical JSON, atomically."""
    atomic_write_bytes(path, dumps_json(obj))


# --------------------------------------------------------------------------- output folders


@contextlib.contextmanager
def out_lock(out: str | os.PathLike[str]) -> Iterator[Path]:
    """Hold ``.NAME.cfql-lock`` beside ``out`` for the body; a second writer fails at once.

    The lock is an ``flock`` on a file that is removed on release. A writer that locked a file
    another writer removed meanwhile sees a different inode at the path and tries again.

    Raises:
        InputError: another process holds the lock, or the lock cannot be created.
    """
    out = Path(out)
    lock = out.parent / f".{out.name}{LOCK_TAG}"
    try:
        made = _make_parents(out)
    except OSError as exc:
        raise InputError(f"--out {out}: cannot create the output folder ({exc.strerror})") from None
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o644)
        except OSError as exc:
            raise InputError(f"--out {out}: cannot create the lock {lock} "
                             f"({exc.strerror})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            _remove_empty(made)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise InputError(f"--out {out}: another cfql run is writing this folder "
                                 f"(lock {lock}); wait for it or choose another --out") from None
            raise InputError(f"--out {out}: cannot lock {lock} ({exc.strerror})") from None
        try:
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        yield lock
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock)
        os.close(fd)
        _remove_empty(made)


def remove_stale_stages(out: str | os.PathLike[str], keep: Path | None = None) -> list[Path]:
    """Remove stage folders an interrupted run left beside ``out``; call under :func:`out_lock`.

    Only folders named ``.NAME.cfql-stage-*`` or ``.NAME.cfql-old-*`` are touched, and never
    ``keep`` (the running stage).
    """
    out = Path(out)
    removed = []
    with contextlib.suppress(OSError):
        for entry in out.parent.iterdir():
            n = entry.name
            if keep is not None and entry == keep:
                continue
            if n.startswith(f".{out.name}{STAGE_TAG}") or n.startswith(f".{out.name}{OLD_TAG}"):
                if entry.is_dir() and not entry.is_symlink():
                    shutil.rmtree(entry, ignore_errors=True)
                    removed.append(entry)
    return removed


def _make_parents(out: Path) -> list[Path]:
    """Create the missing parents of ``out``; return them, deepest first, for cleanup."""
    made = []
    p = out.parent
    while not p.exists():
        made.append(p)
        p = p.parent
    for d in reversed(made):
        d.mkdir()
    return made


def _remove_empty(folders: list[Path]) -> None:
    for d in folders:
        with contextlib.suppress(OSError):
            d.rmdir()  # Only succeeds if still empty: nothing of ours is left behind.


def _new_stage(out: Path) -> Path:
    try:
        stage = Path(tempfile.mkdtemp(prefix=f".{out.name}{STAGE_TAG}", dir=out.parent))
        # mkdtemp makes the folder private (0700); give it the mode a plain mkdir would, as
        # it becomes the published folder.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(stage, 0o777 & ~umask)
        return stage
    except OSError as exc:
        raise InputError(f"--out {out}: cannot create the output folder ({exc.strerror})") from None




def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def staged_dir(out: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a stage folder beside ``out``; on success its files move into ``out``.

    ``out`` is created only then. Files already in ``out`` that the run does not write are left
    alone; each written file replaces its old copy by a rename, so an interrupted run leaves
    every file whole. A failure (including a full disk) removes the stage and leaves ``out`` as
    it was, and the message names ``--out``.
    """
    out = Path(out)
    with out_lock(out):
        remove_stale_stages(out)
        stage = _new_stage(out)
        try:
            yield stage
            out.mkdir(exist_ok=True)
            for src in sorted(stage.rglob("*")):
                dst = out / src.relative_to(stage)
                if src.is_dir():
                    dst.mkdir(parents=True, exist_ok=True)
                else:
                    writable_target(dst, "--out")
                    os.replace(src, dst)
        except (OSError, WriteError) as exc:
            raise InputError(f"--out {out}: cannot write the results "
                             f"({exc.strerror or exc})") from None
        finally:
            shutil.rmtree(stage, ignore_errors=True)


def check_replaceable(out: str | os.PathLike[str], known: frozenset[str] = frozenset()) -> None:
    """May a run replace folder ``out`` whole? Yes when it is new or empty, was published by
    cfql (holds :data:`MARKER`), or holds only names in ``known`` (what a cfql run writes).

    Raises:
        InputError: ``out`` is not a folder, or holds anything else.
    """
    out = Path(out)
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise InputError(f"--out {out}: exists and is not a folder")
    if not out.exists():
        return
    try:
        names = {e.name for e in out.iterdir()}
    except OSError as exc:
        raise InputError(f"--out {out}: cannot list the folder ({exc.strerror})") from None
    if names and MARKER not in names and not names <= known:
        raise InputError(f"--out {out}: folder holds files that are not cfql results (e.g. "
                         f"{sorted(names - known)[0]!r}); choose a new or empty folder")


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux ``renameat2(RENAME_EXCHANGE)``); False if unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


@contextlib.contextmanager
def published_dir(
    out: str | os.PathLike[str], known: frozenset[str] = frozenset()
) -> Iterator[Path]:
    """Yield a stage folder beside ``out``; on success it replaces ``out`` as a whole.

    The stage is swapped with ``out`` in one atomic rename (or, where the file system cannot
    exchange two paths, ``out`` is renamed away just before the stage takes its name), so a
    reader or a killed run sees the previous complete results or the new ones, never a mix.
    The caller holds :func:`out_lock`. An existing ``out`` is replaced only if it is empty, a
    previous cfql result (it holds :data:`MARKER`) or holds only names in ``known``; anything
    else is refused before the run starts, so a mistyped ``--out`` cannot delete a folder.
    """
    out = Path(out)
    check_replaceable(out, known)
    remove_stale_stages(out)
    stage = _new_stage(out)
    try:
        (stage / MARKER).write_bytes(b"")
        yield stage
        _fsync_dir(stage)
        if out.exists() and _exchange(stage, out):
            pass  # The stage path now holds the old results; the finally removes them.
        elif out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}{OLD_TAG}", dir=out.parent))
            os.replace(out, old / "results")
            os.rename(stage, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(stage, out)
        _fsync_dir(out.parent)
    except (OSError, WriteError) as exc:
        raise InputError(f"--out {out}: cannot write the results "
                         f"({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)
