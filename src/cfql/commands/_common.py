"""Argument types and checks shared by the sub-commands: each bad value is one clear line."""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import shlex
import stat
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from cfql.bounds import BOUNDS
from cfql.errors import InputError

AGENTS = ("ql", "fql", "cfql")

#: Largest value any integer option takes (steps, seeds, indices); bigger is refused at once.
MAX_INT = BOUNDS["cli_int"][1]
#: ``--seeds`` of ``reproduce``: each seed adds a full set of runs held in memory.
MAX_SEEDS = BOUNDS["seeds"][1]
#: ``--jobs``: worker processes beyond the machine's cores only slow a run down, so ``--jobs``
#: is refused above this and capped at the number of cores (see :func:`effective_jobs`).
MAX_JOBS = BOUNDS["jobs"][1]
#: ``navigate --max-steps`` and the learning budgets: a run of 10**8 steps takes hours already.
MAX_STEPS = BOUNDS["run_steps"][1]

_INT = re.compile(r"-?[0-9]+")


def _ascii_int(text: str) -> int:
    """An integer written in ASCII digits only (no spaces, ``_``, ``+`` or other scripts)."""
    if not _INT.fullmatch(text) or len(text) > 20:
        raise argparse.ArgumentTypeError(f"must be an integer in ASCII digits (got {text!r})")
    return int(text)


def _bounded(lo: int, hi: int):  # noqa: ANN202 - an argparse type factory
    def parse(text: str) -> int:
        value = _ascii_int(text)
        if value < lo:
            raise argparse.ArgumentTypeError(f"must be >= {lo} (got {value})")
        if value > hi:
            raise argparse.ArgumentTypeError(f"must be <= {hi} (got {value})")
        return value

    return parse


def positive_int(text: str) -> int:
    """An integer in 1..MAX_INT (argparse type)."""
    return _bounded(1, MAX_INT)(text)


def non_negative_int(text: str) -> int:
    """An integer in 0..MAX_INT (argparse type)."""
    return _bounded(0, MAX_INT)(text)


def seed_int(text: str) -> int:
    """A seed: an integer in 0..2**32-1 (argparse type)."""
    value = _ascii_int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (got {value})")
    if value > 0xFFFFFFFF:
        raise argparse.ArgumentTypeError(f"must be < 2**32 (got {value})")
    return value


#: ``--seeds`` (1..MAX_SEEDS), ``--jobs`` (1..MAX_JOBS) and step budgets (1..MAX_STEPS).
seeds_int = _bounded(1, MAX_SEEDS)
jobs_int = _bounded(1, MAX_JOBS)
steps_int = _bounded(1, MAX_STEPS)


def effective_jobs(jobs: int | None) -> int | None:
    """``--jobs`` capped at the cores this process may use (results do not depend on it)."""
    if jobs is None:
        return None
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return max(1, min(jobs, cores))


def output_dir(path: str, option: str = "--out") -> Path:
    """Check, without creating anything, that ``path`` can become an output folder.

    Outputs are staged beside ``path`` and renamed into it, so the nearest existing parent
    must be writable, and so must ``path`` itself if it exists.
    """
    out = Path(path)
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise InputError(f"{option} {path}: exists and is not a folder")
    if out.exists() and not os.access(out, os.W_OK | os.X_OK):
        raise InputError(f"{option} {path}: folder is not writable")
    probe = out.parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise InputError(f"{option} {path}: its parent folder {probe} is not writable (the "
                         "results are built beside it)")
    return out


def output_file(path: str, option: str = "--out") -> Path:
    """The file to write for ``path`` (:func:`cfql.fileio.writable_target`: never a device, a
    FIFO or a symlink to one), checked to lie in a folder that exists and is writable."""
    from cfql.fileio import writable_target

    target = writable_target(path, option)
    folder = target.parent
    if not folder.is_dir() or not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"{option} {path}: folder {folder} does not exist or is not writable")
    return target


def input_file(path: str, option: str) -> Path:
    """Check that ``path`` is a readable regular file (never a FIFO, a device or a folder)."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError:
        raise InputError(f"{option} {path}: no such file") from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{option} {path}: not a regular file")
    if not os.access(p, os.R_OK):
        raise InputError(f"{option} {path}: file is not readable")
    return p


def arena_file(name_or_path: str) -> Path:
    """An ``--arena`` value: a TOML file, or the name of a shipped arena (``reference``)."""
    from cfql.sim import resolve_arena

    try:
        path = Path(resolve_arena(name_or_path))
    except InputError as exc:
        raise InputError(f"--arena {exc}") from None
    return input_file(str(path), "--arena")


def add_engine_option(p: argparse.ArgumentParser) -> None:
    """``--engine {cfql,mujoco}``: the simulation engine of a run (default cfql)."""
    from cfql.sim.engines import ENGINES

    p.add_argument("--engine", choices=ENGINES, default="cfql",
                   help="physics engine: cfql, the kinematic kernel (default), or mujoco, "
                        "rigid-body physics with the same robot and sensors "
                        "(pip install 'cfql[mujoco]')")


def require_engine(engine: str) -> None:
    """Stops before any work when ``engine`` needs a package that is not installed.

    Raises:
        DependencyNotInstalled: One line with the engine's install line (exit 2).
    """
    if engine == "mujoco":
        from cfql.sim.mujoco._lazy import mujoco

        mujoco()


def add_robot_option(p: argparse.ArgumentParser) -> None:
    """``--robot NAME|FILE.toml``: the simulated robot variant (default nominal)."""
    p.add_argument("--robot", default="nominal", metavar="NAME|FILE",
                   help="robot variant: a shipped name (nominal, ir-swapped, big-body, ...; "
                        "docs/robots.md) or a robot TOML file (default: nominal)")


def robot_option(value: str) -> Any:
    """The :class:`cfql.sim.robot.Robot` of a ``--robot`` value, loaded and checked before any
    work (one line naming the file and field on a bad file)."""
    from cfql.sim.robot import load_robot

    return load_robot(value)


def robot_part(robot: Any) -> str | None:
    """The default ``--out`` part naming the robot: None for the nominal robot (the folder
    names of runs without a variant stay as they were)."""
    from cfql.sim.robot import recorded_name

    name = recorded_name(robot)
    return None if name is None else f"robot-{name}"


def default_out(command: str, *parts: object) -> str:
    """The default ``--out``: ``runs/COMMAND-PART-PART...`` (e.g. ``runs/learn-avoid-cfql``)."""
    words = [command, *(str(p) for p in parts if p is not None and str(p) != "")]
    return str(Path("runs") / "-".join(w.replace(os.sep, "_") for w in words))


#: Seconds between two progress lines when stderr is not a terminal.
PLAIN_PROGRESS_S = 5.0


@contextlib.contextmanager
def _plain_progress(desc: str) -> Iterator[tuple[Callable[[int], None],
                                                 Callable[[object], None]]]:
    """Progress as plain lines on stderr (``desc: 12/132 tasks, 9 %, 31 s``), at most one every
    :data:`PLAIN_PROGRESS_S` seconds, and a last one when all tasks are done. None before the
    first period has passed, so a run refused at its start still prints one line only."""
    state = {"total": 0, "done": 0, "start": time.monotonic(), "last": time.monotonic()}

    def line() -> None:
        t = state["total"]
        pct = f", {100 * state['done'] // t} %" if t else ""
        print(f"{desc}: {state['done']}/{t} tasks{pct}, "
              f"{time.monotonic() - state['start']:.0f} s", file=sys.stderr, flush=True)

    def on_total(n: int) -> None:
        state["total"] += n

    def on_task(_task: object) -> None:
        state["done"] += 1
        now = time.monotonic()
        if now - state["last"] >= PLAIN_PROGRESS_S or state["done"] == state["total"]:
            state["last"] = now
            line()

    yield on_total, on_task


@contextlib.contextmanager
def progress_bar(desc: str) -> Iterator[tuple[Callable[[int], None] | None,
                                              Callable[[object], None] | None]]:
    """A tqdm bar on a terminal; elsewhere (a log, CI) one plain line every
    :data:`PLAIN_PROGRESS_S` seconds. Yields ``(on_total, on_task)`` callbacks and closes the
    bar on the way out."""
    if not sys.stderr.isatty():
        with _plain_progress(desc) as callbacks:
            yield callbacks
        return
    from tqdm import tqdm

    bars: list[Any] = []

    def on_total(n: int) -> None:
        bars.append(tqdm(total=n, desc=desc, unit="task", file=sys.stderr))

    def on_task(_task: object) -> None:
        bars[-1].update(1)

    try:
        yield on_total, on_task
    finally:
        for bar in bars:
            bar.close()


def command_line(command: str, args: argparse.Namespace, options: Sequence[str],
                 extra: Sequence[str] = ()) -> str:
    """``cfql COMMAND`` as given, rebuilt from the parsed ``options`` that are set (for a
    report): ``--quick`` when set, then ``--OPTION VALUE`` for each, then ``extra`` words."""
    parts = ["cfql", command] + (["--quick"] if getattr(args, "quick", False) else [])
    for opt in options:
        v = getattr(args, opt)
        if v is not None:
            parts += ["--" + opt.replace("_", "-"), str(v)]
    return " ".join(shlex.quote(p) for p in [*parts, *extra])
