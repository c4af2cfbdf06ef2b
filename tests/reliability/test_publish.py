"""Crash-safe publishing of results: all or nothing, one writer at a time, no stale stages.

A writer process is killed (SIGKILL, SIGTERM) at random moments in a loop; after each kill the
output folder must hold the previous complete results or the new complete ones, never a mix,
and the next run must clean what the killed one left beside it. The fast loop drives the
publishing code itself with many files; the slow one kills a real ``cfql reproduce``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from tests.reliability.conftest import REPO, snapshot
from tests.reliability.hostile import assert_one_line_error, run_measured

from cfql.errors import InputError
from cfql.fileio import MARKER, out_lock, published_dir, staged_dir

#: A writer that publishes N files, each holding its generation number, slowly enough that a
#: kill lands in the middle of writing or of publishing.
WRITER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from cfql.fileio import atomic_write_bytes, out_lock, published_dir
    out, gen, n = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    with out_lock(out):
        with published_dir(out, frozenset({"figures", "metrics.json"})) as stage:
            (stage / "figures").mkdir()
            for k in range(n):
                atomic_write_bytes(stage / "figures" / f"f{k}.txt", gen.encode())
                time.sleep(0.002)
            atomic_write_bytes(stage / "metrics.json", gen.encode())
    print("done", flush=True)
""")


def _writer(out: Path, gen: int, n: int = 40) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
    return subprocess.Popen([sys.executable, "-c", WRITER, str(out), str(gen), str(n)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _generation(out: Path, n: int = 40) -> int | None:
    """The one generation ``out`` holds completely, or None if it does not exist."""
    if not out.exists():
        return None
    gens = {p.read_text() for p in out.rglob("*") if p.is_file() and p.name != MARKER}
    files = sorted(p.name for p in (out / "figures").iterdir())
    assert len(gens) == 1, f"mixed generations {sorted(gens)}"
    assert len(files) == n and (out / "metrics.json").is_file(), "incomplete results"
    return int(gens.pop())


def test_kill_at_random_moments_leaves_old_or_new_results(tmp_path: Path) -> None:
    out = tmp_path / "results"
    first = _writer(out, 0)
    assert first.wait(60) == 0, first.stderr.read() if first.stderr else ""
    rng = np.random.default_rng(12)
    prev = 0
    for gen in range(1, 17):
        proc = _writer(out, gen)
        time.sleep(float(rng.uniform(0.05, 0.4)))
        proc.send_signal(signal.SIGKILL if gen % 3 else signal.SIGTERM)
        proc.wait(30)
        got = _generation(out)
        assert got in (prev, gen), (got, prev, gen)
        prev = got
    # A run after all those kills cleans every stage folder they left and publishes.
    last = _writer(out, 99)
    assert last.wait(60) == 0
    assert _generation(out) == 99
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_second_writer_fails_at_once_with_one_line(tmp_path: Path) -> None:
    out = tmp_path / "conc"
    with out_lock(out):
        t0 = time.monotonic()
        m = run_measured("reproduce", "--seeds", "1", "--learn-steps", "10", "--max-steps", "10",
                         "--jobs", "1", "--out", str(out))
        assert time.monotonic() - t0 < 5
        assert_one_line_error(m, "--out", "another cfql run")
        with pytest.raises(InputError, match="another cfql run"), staged_dir(out):
            pass
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # The lock file goes with its holder.


def test_a_folder_of_other_files_is_never_replaced(tmp_path: Path) -> None:
    out = tmp_path / "home"
    out.mkdir()
    (out / "thesis.tex").write_text("years of work\n")
    before = snapshot(tmp_path)
    m = run_measured("reproduce", "--seeds", "1", "--learn-steps", "10", "--max-steps", "10",
                     "--jobs", "1", "--out", str(out))
    assert_one_line_error(m, "--out", "not cfql results")
    assert snapshot(tmp_path) == before


def test_published_folder_replaces_the_old_one_whole(tmp_path: Path) -> None:
    out = tmp_path / "r"
    with out_lock(out), published_dir(out, frozenset({"a.txt", "b.txt"})) as st:
        (st / "a.txt").write_text("1")
        (st / "b.txt").write_text("1")
    with out_lock(out), published_dir(out, frozenset({"a.txt", "b.txt"})) as st:
        (st / "a.txt").write_text("2")
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "a.txt"]
    assert (out / "a.txt").read_text() == "2"
    assert oct(out.stat().st_mode & 0o777) != oct(0o700)
    with pytest.raises(RuntimeError), out_lock(out), published_dir(out) as st:
        (st / "a.txt").write_text("3")
        raise RuntimeError("interrupted")
    assert (out / "a.txt").read_text() == "2"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_stale_stages_are_removed_by_the_next_run(tmp_path: Path) -> None:
    out = tmp_path / "nav"
    stale = tmp_path / ".nav.cfql-stage-deadbeef"
    stale.mkdir()
    (stale / "run.json").write_bytes(b"x" * 1000)
    foreign = tmp_path / ".nav.keepme"
    foreign.mkdir()
    m = run_measured("navigate", "--agent", "ql", "--arena", "reference", "--start", "0",
                     "--seed", "0", "--max-steps", "20", "--out", str(out))
    assert m.returncode == 0, m.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [".nav.keepme", "nav"]
    assert json.loads((out / "run.json").read_text())["steps"] == 20


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores folder permissions")
def test_read_only_parent_is_refused_before_any_work(tmp_path: Path) -> None:
    parent = tmp_path / "ro"
    (parent / "out").mkdir(parents=True)
    parent.chmod(0o555)
    try:
        m = run_measured("reproduce", "--seeds", "1", "--out", str(parent / "out"))
        assert_one_line_error(m, "--out", "not writable")
    finally:
        parent.chmod(0o755)


def _steps_of(out: Path) -> set[int]:
    """The --learn-steps each output file of a reproduce result says it came from."""
    m = json.loads((out / "metrics.json").read_text())["config"]["learn_steps"]
    t = json.loads((out / "timing.json").read_text())["command"].split("--learn-steps ")[1]
    r = (out / "report.md").read_text().split("--learn-steps ")[1]
    data = json.loads((out / "figures" / "data.json").read_text())
    assert data, "figures/data.json is empty"
    return {int(m), int(t.split()[0]), int(r.split()[0])}


@pytest.mark.slow
def test_kill_a_real_reproduce_at_random_moments(tmp_path: Path) -> None:
    """A real (tiny) ``cfql reproduce``, killed at random moments; each run uses its own
    ``--learn-steps``, so a folder mixing two runs would name two budgets. ``--bench-steps``
    keeps the benchmark tiny too (without it one run took 137 s idle and over 300 s on a
    loaded CI machine; with it 20 s)."""
    out = tmp_path / "results"
    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))

    def argv(steps: int) -> list[str]:
        return [sys.executable, "-m", "cfql", "reproduce", "--seeds", "1", "--learn-steps",
                str(steps), "--max-steps", "50", "--bench-steps", "20", "--jobs", "1",
                "--out", str(out)]

    t0 = time.monotonic()
    assert subprocess.run(argv(30), env=env, capture_output=True, timeout=300).returncode == 0
    full = time.monotonic() - t0
    expected = set(snapshot(out))
    rng = np.random.default_rng(5)
    published = {30}
    for k in range(1, 5):
        proc = subprocess.Popen(argv(30 + k), env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        time.sleep(float(rng.uniform(0.2, 1.05)) * full)
        proc.send_signal(signal.SIGKILL if k % 2 else signal.SIGTERM)
        proc.wait(60)
        assert set(snapshot(out)) == expected
        steps = _steps_of(out)
        assert len(steps) == 1 and steps <= published | {30 + k}, steps
        published |= steps
    assert subprocess.run(argv(40), env=env, capture_output=True, timeout=300).returncode == 0
    assert _steps_of(out) == {40}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_publishing_without_rename_exchange_still_replaces_whole(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """On a file system without RENAME_EXCHANGE the old folder is renamed away first."""
    import cfql.fileio as fileio

    monkeypatch.setattr(fileio, "_exchange", lambda a, b: False)
    out = tmp_path / "r"
    for gen in ("1", "2"):
        with out_lock(out), published_dir(out, frozenset({"a.txt"})) as st:
            (st / "a.txt").write_text(gen)
    assert (out / "a.txt").read_text() == "2"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]
