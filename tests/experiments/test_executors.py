"""Tasks give byte-identical results in-process, in 2 worker processes and on a local Ray."""

from __future__ import annotations

import importlib.util

import pytest

from cfql.errors import InputError
from cfql.experiments.executors import open_executor, run_tasks
from cfql.experiments.tasks import Task, derive_seed, run_task
from cfql.fileio import dumps_json

ARENA = "arenas/reference.toml"


def _tasks() -> list[Task]:
    tasks = [Task("plan", "planner", ARENA, start=s) for s in range(3)]
    for i in range(2):
        tasks.append(Task("learn", "braitenberg", ARENA, "avoid", seed_index=i, steps=200))
        for s in range(3):
            tasks.append(Task("navigate", "braitenberg", ARENA, start=s, seed_index=i, steps=150))
    # Shuffle deterministically: the executor must sort, not trust the input order.
    return tasks[::-1]


def test_seeds_are_derived_from_identity_only() -> None:
    a = Task("navigate", "fql", ARENA, start=1, seed_index=3, steps=100)
    b = Task("navigate", "fql", "other.toml", start=1, seed_index=3, steps=9999)
    assert derive_seed(a) == derive_seed(b) == a.seed
    assert 0 <= a.seed < 2**31
    seeds = {Task("navigate", "fql", ARENA, start=s, seed_index=i).seed
             for s in range(3) for i in range(20)}
    assert len(seeds) == 60  # No collisions between the runs of one experiment.


def test_task_results_are_reproducible_and_seed_dependent() -> None:
    t0 = Task("navigate", "braitenberg", ARENA, start=0, seed_index=0, steps=150)
    t1 = Task("navigate", "braitenberg", ARENA, start=0, seed_index=1, steps=150)
    r0 = run_task(t0)
    assert dumps_json(run_task(t0)) == dumps_json(r0)
    assert r0["result"]["trajectory"] != run_task(t1)["result"]["trajectory"]  # Noise differs.
    assert r0["seed"] == t0.seed and r0["key"] == t0.key


def test_inprocess_equals_two_processes() -> None:
    tasks = _tasks()
    one = run_tasks(tasks, jobs=1)
    two = run_tasks(tasks, jobs=2)
    assert [r["key"] for r in one] == sorted(t.key for t in tasks)
    assert dumps_json(one) == dumps_json(two)


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray not installed")
def test_local_ray_equals_inprocess() -> None:
    import ray

    tasks = _tasks()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        on_ray = run_tasks(tasks, executor="ray")
    finally:
        ray.shutdown()
    assert dumps_json(on_ray) == dumps_json(run_tasks(tasks, jobs=1))


@pytest.mark.parametrize("jobs", [1, 2])
def test_tasks_submitted_while_collecting_run_first(jobs: int) -> None:
    # A second wave, submitted when the first task finishes, goes ahead of the tasks queued.
    first, *rest = sorted(_tasks(), key=lambda t: t.key)
    wave = [Task("plan", "planner", ARENA, start=s, steps=1) for s in range(2)]
    order = []
    with open_executor(jobs=jobs) as ex:
        ex.submit([first, *rest])
        for task, result in ex.completed():
            order.append(task.key)
            assert result == run_task(task)
            if task is first:
                ex.submit(wave, first=True)
                assert list(ex._queue)[: len(wave)] == wave
        with pytest.raises(ValueError, match="unique"):
            ex.submit([first])
    assert sorted(order) == sorted(t.key for t in [first, *rest, *wave])
    if jobs == 1:
        assert order[:3] == [first.key, wave[0].key, wave[1].key]


def test_bad_executor_options() -> None:
    with pytest.raises(InputError, match="--executor"):
        run_tasks(_tasks(), executor="slurm")
    with pytest.raises(InputError, match="--jobs"):
        run_tasks(_tasks(), jobs=0)
    with pytest.raises(ValueError, match="unique"):
        run_tasks([Task("plan", "planner", ARENA, start=0)] * 2)


def test_a_signal_inside_the_pool_library_is_held_to_its_end() -> None:
    # Ctrl-C raised inside concurrent.futures' own lock handling leaves a lock held, and the
    # pool's shutdown then hangs: the executor holds SIGINT off there and raises it afterwards.
    import signal
    import threading

    from cfql.experiments.executors import _signals_held

    reached = []
    # Python's own handler, as in a program started from a terminal (a test worker, or a job
    # started in the background of a script, may inherit SIGINT ignored).
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with _signals_held():
                signal.raise_signal(signal.SIGINT)
                reached.append("end of block")
        assert reached == ["end of block"]
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
        with _signals_held():  # Nothing caught, nothing raised.
            pass
    finally:
        signal.signal(signal.SIGINT, before)
    errors: list[BaseException] = []

    def off_main() -> None:  # Signals never reach other threads; nothing to swap there.
        try:
            with _signals_held():
                reached.append("thread")
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    t = threading.Thread(target=off_main)
    t.start()
    t.join()
    assert reached[-1] == "thread" and not errors
