"""Helpers of the hostile-input tests: run ``cfql`` in a subprocess and measure it.

:func:`run_measured` gives the exit status, the output, the wall time and the peak resident
memory of that one process (``wait4``), so each case can be held to the hardening targets:
at most 5 s and 500 MB.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from tests.reliability.conftest import BASE_ARENA, REPO

#: Targets of every hostile case.
MAX_SECONDS = 5.0
MAX_RSS_MB = 500.0


@dataclass(frozen=True)
class Measured:
    """One finished ``cfql`` process."""

    returncode: int
    stdout: str
    stderr: str
    seconds: float
    rss_mb: float


def run_measured(*args: str, fsize: int | None = None, timeout: float = 60,
                 cwd: Path | None = None, env_extra: dict[str, str] | None = None) -> Measured:
    """``python -m cfql ARGS``; ``fsize`` sets ``ulimit -f`` (bytes) for the child;
    ``env_extra`` adds environment variables (e.g. a private ``CFQL_CACHE_DIR``)."""
    env = {**os.environ, **(env_extra or {})}
    env["PYTHONPATH"] = str(REPO / "src") + os.pathsep + env.get("PYTHONPATH", "")

    def limits() -> None:
        if fsize is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))

    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.monotonic()
        proc = subprocess.Popen([sys.executable, "-m", "cfql", *args], stdout=out, stderr=err,
                                stdin=subprocess.DEVNULL, env=env, cwd=str(cwd or REPO),
                                preexec_fn=limits)
        deadline = t0 + timeout
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > deadline:
                proc.kill()
                pid, status, usage = os.wait4(proc.pid, 0)
                break
            time.sleep(0.01)
        seconds = time.monotonic() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        return Measured(proc.returncode, out.read().decode(errors="replace"),
                        err.read().decode(errors="replace"), seconds, usage.ru_maxrss / 1024)


def assert_one_line_error(m: Measured, *needles: str) -> None:
    """Exit 2, one ``cfql: error:`` line naming every needle, no traceback, within targets."""
    lines = m.stderr.splitlines()
    assert m.returncode == 2, (m.returncode, m.stderr[-2000:])
    assert len(lines) == 1 and lines[0].startswith("cfql: error:"), m.stderr[-2000:]
    assert "Traceback" not in m.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    assert_within_targets(m)


def assert_within_targets(m: Measured) -> None:
    assert m.seconds <= MAX_SECONDS, f"took {m.seconds:.1f} s"
    assert m.rss_mb <= MAX_RSS_MB, f"peak {m.rss_mb:.0f} MB"


def arena_text(*, width: float | str = 1.0, height: float | str = 1.0, name: str | None = None,
               obstacles: str = "", goal: str = "radius_m = 0.15", light: str = "[0.85, 0.85]",
               starts: str = "[[starts]]\nposition_m = [0.1, 0.1]\n") -> str:
    """A small arena with the given pieces (TOML source)."""
    head = f"name = {name}\n" if name is not None else ""
    return (f"{head}[arena]\nwidth_m = {width}\nheight_m = {height}\n[light]\n"
            f"position_m = {light}\n[goal]\n{goal}\n{obstacles}\n{starts}")


def cylinders(n: int, r: float = 0.002) -> str:
    """``n`` small cylinders on a grid inside (0.3..0.7)^2 m."""
    side = max(1, int(n**0.5 + 0.999))
    out = []
    for k in range(n):
        x = 0.3 + 0.4 * (k % side) / side
        y = 0.3 + 0.4 * (k // side) / side
        out.append(f'[[obstacles]]\nshape = "cylinder"\ncenter_m = [{x:.6f}, {y:.6f}]\n'
                   f"radius_m = {r}\n")
    return "".join(out)


def base_arena() -> str:
    return BASE_ARENA
