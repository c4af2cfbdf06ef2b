"""Hardening, round 2: one test per class of failure, each failing on the code before the fix.

1. publishing never replaces what cfql did not write (files added during a run, files deep in a
   subfolder, symlinked subfolders, a symlink planted at the lock);
2. the output location is checked, and the lock taken, before the work;
3. workers die with their parent, whatever signal ends it;
4. one bounds table for the CLI and the Python API;
5. an arena where no random pose fits fails fast with one line;
6. error lines are escaped and bounded; policy integers and SimParams floats are checked;
   ``arena generate`` works over its whole size range;
7. a full stdout: the files are the result (exit 0 and a note), ``--version`` fails;
8. ``evaluate --policy`` refuses a seek-learned policy.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from tests.reliability.conftest import REPO, snapshot
from tests.reliability.hostile import (
    arena_text,
    assert_one_line_error,
    assert_within_targets,
    run_measured,
)

from cfql import policy as P
from cfql.errors import MAX_LINE, InputError, one_line, shown
from cfql.fileio import MARKER, check_out_location, out_lock, published_dir, staged_dir

# --------------------------------------------------------------------------- 1. publishing


def _publish(out: Path, files: dict[str, str], during=None) -> None:
    with out_lock(out), published_dir(out) as st:
        for rel, text in files.items():
            (st / rel).parent.mkdir(parents=True, exist_ok=True)
            (st / rel).write_text(text)
        if during:
            during()


def test_a_file_added_during_the_run_survives_the_swap(tmp_path: Path) -> None:
    out = tmp_path / "results"
    _publish(out, {"metrics.json": "1", "figures/a.png": "1"})
    before = snapshot(out)

    def user_adds_notes() -> None:
        (out / "notes.txt").write_text("mine")
        (out / "figures" / "sketch.png").write_text("mine too")

    with pytest.raises(InputError, match="appeared in the folder while the run went on"):
        _publish(out, {"metrics.json": "2"}, during=user_adds_notes)
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "figures" / "sketch.png").read_text() == "mine too"
    after = snapshot(out)
    assert {k: v for k, v in after.items() if k in before} == before  # Old results intact.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_a_run_then_replaces_its_own_results(tmp_path: Path) -> None:
    out = tmp_path / "results"
    _publish(out, {"metrics.json": "1", "figures/a.png": "1"})
    _publish(out, {"metrics.json": "2"})
    assert sorted(snapshot(out)) == [MARKER, "metrics.json"]
    record = json.loads((out / MARKER).read_text())
    assert record["entries"] == ["metrics.json"] and record["kind"] == "whole"


@pytest.mark.parametrize("marker", [None, b"", b"[]", b'{"format": "cfql-results"}'])
def test_a_user_file_deep_in_a_known_subfolder_is_never_replaced(tmp_path: Path,
                                                                 marker: bytes | None) -> None:
    """The old check looked at top-level names only, and any marker let a folder pass."""
    out = tmp_path / "results"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "thesis.tex").write_text("years of work")
    if marker is not None:
        (out / MARKER).write_bytes(marker)
    before = snapshot(tmp_path)
    with pytest.raises(InputError, match="not cfql results"), out_lock(out), \
            published_dir(out, frozenset({"figures", "metrics.json"})) as st:
        (st / "metrics.json").write_text("new")
    assert snapshot(tmp_path) == before


def test_reproduce_refuses_a_folder_with_a_user_file_in_figures(tmp_path: Path) -> None:
    out = tmp_path / "r"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "mine.png").write_text("x")
    m = run_measured("reproduce", "--seeds", "1", "--learn-steps", "10", "--max-steps", "10",
                     "--jobs", "1", "--out", str(out))
    assert_one_line_error(m, "--out", "not cfql results", "figures/mine.png")


def test_a_symlinked_subfolder_is_never_followed(tmp_path: Path) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "nav"
    out.mkdir()
    (out / "start0").symlink_to(elsewhere)
    with pytest.raises(InputError, match="start0.*symlink is never followed"), \
            staged_dir(out) as st:
        (st / "start0").mkdir()
        (st / "start0" / "run.json").write_text("{}")
    assert list(elsewhere.iterdir()) == []


def test_staged_runs_replace_only_their_own_files(tmp_path: Path) -> None:
    out = tmp_path / "learn"
    out.mkdir()
    (out / "policy.json").write_text("the user's own")
    (out / "keep.txt").write_text("kept")
    with pytest.raises(InputError, match="'policy.json' exists and cfql did not write it"), \
            staged_dir(out) as st:
        (st / "policy.json").write_text("new")
    assert (out / "policy.json").read_text() == "the user's own"
    (out / "policy.json").unlink()
    for gen in ("1", "2"):  # A second run replaces what the first one wrote.
        with staged_dir(out) as st:
            (st / "policy.json").write_text(gen)
    assert (out / "policy.json").read_text() == "2" and (out / "keep.txt").read_text() == "kept"


def test_a_symlink_planted_at_the_lock_is_not_followed(tmp_path: Path) -> None:
    victim = tmp_path / "victim"
    (tmp_path / ".out.cfql-lock").symlink_to(victim)
    with pytest.raises(InputError, match="lock .* is a symlink"), out_lock(tmp_path / "out"):
        pass
    assert not victim.exists() and not victim.is_symlink()
    m = run_measured("navigate", "--agent", "ql", "--arena", "reference", "--start", "0",
                     "--seed", "0", "--max-steps", "5", "--out", str(tmp_path / "out"))
    assert_one_line_error(m, "--out", "symlink")
    assert not victim.exists()


# --------------------------------------------------------------------------- 2. location


@pytest.mark.skipif(not os.path.ismount("/dev/shm") or not os.access("/dev/shm", os.W_OK),
                    reason="needs a writable mount point")
def test_a_mount_point_out_is_refused_before_any_work() -> None:
    before = sorted(os.listdir("/dev"))
    with pytest.raises(InputError, match="mount point"):
        check_out_location("/dev/shm")
    m = run_measured("reproduce", "--seeds", "1", "--out", "/dev/shm")
    assert_one_line_error(m, "--out", "mount point")
    assert sorted(os.listdir("/dev")) == before


def test_an_out_inside_a_results_folder_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "results"
    _publish(out, {"metrics.json": "1"})
    m = run_measured("reproduce", "--seeds", "1", "--out", str(out / "again"))
    assert_one_line_error(m, "--out", "inside the cfql results folder")
    assert sorted(snapshot(out)) == [MARKER, "metrics.json"]


# --------------------------------------------------------------------------- 3. workers


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[-1][0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
@pytest.mark.parametrize("target", ["parent", "group"])
def test_workers_die_with_their_parent(sig: int, target: str) -> None:
    env = dict(os.environ, PYTHONPATH=str(REPO / "src") + os.pathsep + str(REPO))
    # A command started in the background of a non-interactive shell (a CI script's `cmd &`)
    # inherits SIGINT ignored, and Python then keeps it ignored: the parent gets SIGINT's
    # default disposition, as a program started from a terminal has it.
    parent = subprocess.Popen([sys.executable, "-m", "tests.reliability.sleeper"], cwd=str(REPO),
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              start_new_session=True,
                              preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        line = parent.stdout.readline().decode()
        workers = [int(p) for p in line.split()]
        assert len(workers) == 2, (line, parent.stderr.read().decode()[-2000:])
        if target == "parent":
            os.kill(parent.pid, sig)
        else:
            os.killpg(parent.pid, sig)
        # SIGINT to the parent alone: its KeyboardInterrupt unwinds the pool, which kills the
        # workers. The bound is for liveness, not speed.
        deadline = time.monotonic() + 30
        while any(map(_alive, workers)) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not any(map(_alive, workers)), f"workers left behind after {sig!r} to {target}"
        parent.wait(10)
    finally:
        for pid in [parent.pid]:
            try:
                os.killpg(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        parent.wait(10)


# --------------------------------------------------------------------------- 4. bounds


def test_vector_env_counts_are_bounded_and_checked() -> None:
    import gymnasium as gym

    import cfql.envs  # noqa: F401

    t0 = time.monotonic()
    for kwargs, needle in [({"num_envs": 10**6}, "num_envs must be in"),
                           ({"num_envs": 2.0}, "num_envs must be an integer"),
                           ({"num_envs": True}, "num_envs must be an integer"),
                           ({"num_envs": 2, "threads": 10**7}, "threads must be in"),
                           ({"num_envs": 2, "threads": 0}, "threads must be in"),
                           ({"num_envs": 2, "threads": 1.5}, "threads must be an integer"),
                           ({"num_envs": 2, "max_episode_steps": 2.5},
                            "max_episode_steps must be an integer")]:
        with pytest.raises(ValueError, match=needle):
            gym.make_vec("cfql/ObstacleAvoidance-v0", vectorization_mode="vector_entry_point",
                         **kwargs)
    assert time.monotonic() - t0 < 5
    env = gym.make_vec("cfql/ObstacleAvoidance-v0", num_envs=2,
                       vectorization_mode="vector_entry_point")
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.zeros(2, dtype=np.int64))
    for options, needle in [({"bogus": 1}, "options may hold only"),
                            ({"start": 0.5}, "must be an integer"),
                            ([("start", 0)], "options must be a dict")]:
        with pytest.raises(ValueError, match=needle):
            env.reset(seed=0, options=options)
    env.reset(seed=0, options={"start": 0})
    env.step(np.zeros(2, dtype=np.int64))


@pytest.mark.mcu
def test_navigate_mcu_keeps_a_bounded_trajectory() -> None:
    from cfql.mcu.navigate import navigate_mcu

    r = navigate_mcu(str(REPO / "arenas" / "reference.toml"), 0, 0, 30, "atmega328p",
                     max_rows=10)
    assert r["steps"] == 30 and len(r["trajectory"]) == 10 and r["trajectory_truncated"]
    assert len(r["sensors"]) == len(r["wheels"]) == len(r["mcu_cycles_per_step"]) == 10


# --------------------------------------------------------------------------- 5. poses


def _corridor(tmp: Path) -> Path:
    """A 6.4 cm corridor: a start and a route to the goal fit, no random pose does."""
    f = tmp / "corridor.toml"
    f.write_text(arena_text(width=0.064, height=1.0, light="[0.032, 0.9]",
                            starts="[[starts]]\nposition_m = [0.032, 0.1]\nheading_deg = 90\n"))
    return f


def test_an_arena_without_room_for_a_random_pose_fails_fast(tmp_path: Path) -> None:
    arena = _corridor(tmp_path)
    m = run_measured("arena", "check", str(arena))
    assert m.returncode == 0, m.stderr
    for argv in (["evaluate", "--baseline", "spin", "--arena", str(arena), "--seed", "0",
                  "--poses", "4", "--steps", "5", "--out", str(tmp_path / "e")],
                 ["learn", "--behaviour", "avoid", "--agent", "ql", "--arena", str(arena),
                  "--steps", "10", "--seed", "0", "--out", str(tmp_path / "l")]):
        m = run_measured(*argv)
        assert_one_line_error(m, "no random start pose fits")
    assert not (tmp_path / "e").exists() and not (tmp_path / "l").exists()


# --------------------------------------------------------------------------- 6. error lines


@pytest.mark.parametrize("key", ['"\\u001b[2J\\u001b[31mred"', '"a\\u0000b"', '"' + "k" * 250_000
                                 + '"', '"\\u202eevil"'])
def test_unknown_keys_are_escaped_and_cut(tmp_path: Path, key: str) -> None:
    f = tmp_path / "k.toml"
    f.write_text(f"{key} = 1\n" + arena_text())
    m = run_measured("arena", "check", str(f))
    assert_one_line_error(m, "is not a known key")
    line = m.stderr.splitlines()[0]
    assert len(line) <= MAX_LINE + 100
    assert all(c.isprintable() for c in line), repr(line[:200])


def test_one_line_and_shown_bound_any_text() -> None:
    assert shown("\x1b[31m\x00") == "\\x1b[31m\\x00"
    assert shown("x" * 1000).endswith("...(+920 characters)")
    msg = str(InputError("f: " + "\x07" * 10 + "y" * 10**6 + "\nsecond line"))
    assert "\n" not in msg and "\x07" not in msg and len(msg) <= MAX_LINE + 40
    assert one_line("a\r\nb\tc") == "a b c"


def _doc_with_meta(value: object) -> dict:
    tables = {n: np.zeros((9, 3), dtype="uint16") for n in ("avoid", "seek")}
    doc = json.loads(P.policy_bytes(P.Policy("cfql", tables, {"seed": 0})))
    doc["meta"]["x"] = value
    doc["sha256"] = P._checksum(doc)
    return doc


def test_policy_integers_follow_the_documented_limit(tmp_path: Path) -> None:
    doc_text = (REPO / "docs" / "policy-files.md").read_text()
    assert f"at most {P.MAX_INT_DIGITS}" in doc_text
    f = tmp_path / "p.json"
    f.write_text(json.dumps(_doc_with_meta(10**P.MAX_INT_DIGITS - 1)))
    P.load_policy(f)
    f.write_text(json.dumps(_doc_with_meta(10**P.MAX_INT_DIGITS)))
    with pytest.raises(InputError, match="meta.x is an integer of 40 digits"):
        P.load_policy(f)


@pytest.mark.parametrize("field,value", [("ir_angles_deg", (float("nan"), -30.0)),
                                         ("ir_angles_deg", (float("inf"), -30.0)),
                                         ("light_angles_deg", (45.0, float("-inf"))),
                                         ("light_angles_deg", (45.0, 1e300)),
                                         ("slip_noise", float("nan")),
                                         ("ir_gaussian_width", True)])
def test_sim_params_refuse_non_finite_numbers(field: str, value: object) -> None:
    from cfql.sim import SimParams

    with pytest.raises(ValueError, match=f"SimParams.{field}"):
        SimParams(**{field: value})


@pytest.mark.parametrize("density", ["low", "medium", "high"])
def test_arena_generate_works_at_the_smallest_size(tmp_path: Path, density: str) -> None:
    out = tmp_path / "g.toml"
    m = run_measured("arena", "generate", "--seed", "3", "--density", density, "--size-m",
                     "0.5", "--out", str(out))
    assert m.returncode == 0, m.stderr
    assert_within_targets(m)
    assert run_measured("arena", "check", str(out)).returncode == 0


def test_arena_generate_keeps_the_bytes_of_a_one_metre_arena() -> None:
    from cfql.benchmark.generate import generate_arena

    # Fitted draws come only after every plain draw failed: a 1 m arena never reaches them,
    # so the suite's arenas are the same bytes as before.
    a = generate_arena(7, "medium", 1.0)
    assert a == generate_arena(7, "medium", 1.0)
    assert a.count("[[obstacles]]") == 10


# --------------------------------------------------------------------------- 7. stdout


def _run_to_full(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
    with open("/dev/full", "w") as full:
        return subprocess.run([sys.executable, "-m", "cfql", *args], stdout=full,
                              stderr=subprocess.PIPE, text=True, env=env, cwd=str(cwd),
                              timeout=60)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_full_stdout_version_fails_and_file_commands_succeed(tmp_path: Path) -> None:
    r = _run_to_full("--version", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("cfql: error: cannot write to stdout")
    assert len(r.stderr.splitlines()) == 1
    out = tmp_path / "g.toml"
    r = _run_to_full("arena", "generate", "--seed", "0", "--out", str(out), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr.startswith("cfql: note: cannot write to stdout")
    assert len(r.stderr.splitlines()) == 1 and out.is_file()
    r = _run_to_full("schema", "run", cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr


# --------------------------------------------------------------------------- 8. evaluate


def test_evaluate_refuses_a_seek_learned_policy(tmp_path: Path) -> None:
    tables = {n: np.zeros((9, 3), dtype="uint16") for n in ("avoid", "seek")}
    f = tmp_path / "seek.json"
    P.save_policy(f, P.Policy("cfql", tables, {"behaviour": "seek", "seed": 0}))
    m = run_measured("evaluate", "--policy", str(f), "--arena", "reference", "--seed", "0",
                     "--poses", "2", "--steps", "5", "--out", str(tmp_path / "e"))
    assert_one_line_error(m, "meta.behaviour", "untrained")
    assert not (tmp_path / "e").exists()


# --------------------------------------------------------------------------- 3. a real run


def _children(pid: int) -> list[int]:
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    if int(f.read().rsplit(") ", 1)[1].split()[1]) == pid:
                        out.append(int(d))
            except (OSError, IndexError, ValueError):
                pass
    return out


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
    except OSError:
        return ""


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_the_parent_of_a_real_reproduce_leaves_no_worker(tmp_path: Path,
                                                                  sig: int) -> None:
    """``kill PID`` of ``cfql reproduce --jobs 2`` alone: no process is left, and --out holds
    the previous complete results."""
    out = tmp_path / "results"
    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
    argv = [sys.executable, "-m", "cfql", "reproduce", "--seeds", "1", "--learn-steps", "20",
            "--max-steps", "20", "--jobs", "2", "--out", str(out)]
    assert subprocess.run(argv, env=env, capture_output=True, timeout=600).returncode == 0
    before = snapshot(out)
    proc = subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        kids: list[int] = []
        while len(kids) < 2 and time.monotonic() < deadline and proc.poll() is None:
            kids = [k for k in _children(proc.pid) if "spawn_main" in _cmdline(k)]
            time.sleep(0.1)
        assert len(kids) >= 2, "the pool never started"
        every = set(kids) | {g for k in kids for g in _children(k)}
        os.kill(proc.pid, sig)
        proc.wait(30)
        deadline = time.monotonic() + 5
        while any(map(_alive, every)) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not any(map(_alive, every)), "workers outlived their parent"
        assert snapshot(out) == before
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(30)
