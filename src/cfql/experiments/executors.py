"""Run a list of tasks in this process, in local worker processes, or on Ray.

Every executor returns the same list: one result per task, sorted by task key, so the bytes
written from it never depend on the executor, the number of workers or the order in which
tasks finish. Workers get nothing but the frozen :class:`~cfql.experiments.tasks.Task`, so a
result is a function of the task alone.

:func:`run_tasks` runs one list. :func:`open_executor` keeps one set of workers for several
waves of tasks, submitted while earlier ones still run (``cfql reproduce`` submits its figures
as soon as the runs they draw have finished).
"""

from __future__ import annotations

import collections
import contextlib
import multiprocessing
import os
import queue
import signal
import socket
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any

from cfql.errors import InputError
from cfql.experiments.tasks import Task, run_task

#: Called once per finished task (for a progress bar).
Progress = Callable[[Task], None]

EXECUTORS = ("local", "ray")


def run_tasks(
    tasks: Sequence[Task],
    executor: str = "local",
    jobs: int | None = None,
    ray_address: str | None = None,
    progress: Progress | None = None,
    runner: Callable[[Task], dict[str, Any]] = run_task,
) -> list[dict[str, Any]]:
    """Run ``tasks`` and return their results sorted by task key.

    Args:
        tasks: The tasks; keys must be unique.
        executor: ``"local"`` (``jobs == 1``: in this process; else a process pool) or ``"ray"``.
        jobs: Worker processes for ``"local"`` (default: ``os.cpu_count()``); ignored by Ray,
            which schedules on the cluster's CPUs.
        ray_address: Address of a running Ray cluster; ``None`` starts a local Ray.
        progress: Called with each task as it finishes.
        runner: The function run on each task (module-level, so workers can import it).

    Returns:
        The results, in the order of ``sorted(task.key for task in tasks)``.
    """
    _check_unique(tasks)
    ordered = sorted(tasks, key=lambda t: t.key)
    if len(ordered) <= 1 and executor == "local" and (jobs is None or jobs >= 1):
        jobs = 1  # No worker to spawn for a single task.
    by_key: dict[str, dict[str, Any]] = {}
    with open_executor(executor, jobs, ray_address, runner) as ex:
        ex.submit(ordered)
        for task, result in ex.completed():
            by_key[task.key] = result
            if progress:
                progress(task)
    return [by_key[t.key] for t in ordered]


def _check_unique(tasks: Sequence[Any]) -> None:
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError("task keys must be unique")


class Executor:
    """Tasks submitted at any time, results collected as they finish, on one set of workers.

    Submitted tasks wait in a local queue; at most ``window`` of them are handed to the workers
    at once, so tasks submitted later with ``first=True`` (rendering that became possible when
    its data arrived) overtake those still waiting instead of queueing behind them. The order
    in which tasks run changes only timing: callers sort results by key.
    """

    def __init__(self, window: int) -> None:
        self.window = window
        self._queue: collections.deque[Any] = collections.deque()
        self._keys: set[str] = set()

    def submit(self, tasks: Sequence[Any], first: bool = False) -> None:
        """Queue ``tasks`` (keys unique among everything submitted); ``first``: ahead of the
        tasks still waiting, in the given order."""
        for t in tasks:
            if t.key in self._keys:
                raise ValueError("task keys must be unique")
            self._keys.add(t.key)
        if first:
            self._queue.extendleft(reversed(list(tasks)))
        else:
            self._queue.extend(tasks)

    def completed(self) -> Iterator[tuple[Any, dict[str, Any]]]:
        """Yield ``(task, result)`` as tasks finish, until none is queued or running; tasks
        submitted while iterating are run too."""
        raise NotImplementedError

    def close(self, abort: bool = False) -> None:
        """Release the workers; ``abort``: at once, dropping the tasks still running."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        # Leaving on an exception (Ctrl-C, SIGTERM turned into one, an error in a task) must
        # not wait for tasks that may run for minutes: the workers are ended.
        self.close(abort=exc_type is not None)


class _InProcess(Executor):
    def __init__(self, runner: Callable[[Any], dict[str, Any]]) -> None:
        super().__init__(window=1)
        self.runner = runner

    def completed(self) -> Iterator[tuple[Any, dict[str, Any]]]:
        while self._queue:
            t = self._queue.popleft()
            yield t, self.runner(t)


#: How often a worker's watchdog checks that its parent is alive, seconds.
WATCHDOG_S = 1.0


def _die_with(parent: int) -> None:
    """Worker initializer: end this worker when the process ``parent`` ends.

    A worker blocked on its task queue would otherwise outlive a parent killed by a signal it
    cannot handle (SIGKILL) or one that skips the pool's shutdown, holding its memory for ever.
    On Linux the kernel sends SIGKILL at the parent's death (``PR_SET_PDEATHSIG``); everywhere, a
    daemon thread also polls the parent pid, since the kernel's signal follows the parent
    *thread* that spawned the worker, and a re-parented worker sees another ``getppid()``.
    """
    import signal
    import sys
    import threading
    import time

    if sys.platform.startswith("linux"):
        import ctypes

        pr_set_pdeathsig = 1
        try:
            ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    # SIGINT at the terminal goes to the whole group: the parent reports it and shuts the pool
    # down; a worker ends at once and quietly (a traceback per worker would bury that line).
    signal.signal(signal.SIGINT, lambda *_: os._exit(130))

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCHDOG_S)
        os._exit(1)

    if os.getppid() != parent:  # The parent died before the signal was armed.
        os._exit(1)
    threading.Thread(target=watch, name="cfql-parent-watchdog", daemon=True).start()


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT (and any signal with a Python handler) off while the main thread is inside
    ``concurrent.futures``: run its handler on the way out.

    Python raises ``KeyboardInterrupt`` between any two bytecodes, also inside the library's
    ``with lock:`` statements and lock-acquiring loops, where it leaves a future's lock or the
    pool's shutdown lock held for ever; the pool's manager thread then blocks on it and
    ``shutdown`` never returns. Blocking waits stay outside (they wait on a
    :class:`queue.SimpleQueue`, whose C code releases its lock when interrupted), so Ctrl-C
    still acts at once.
    """
    if threading.current_thread() is not threading.main_thread():
        yield  # Python runs signal handlers in the main thread only.
        return
    caught: list[int] = []
    saved: dict[int, Any] = {}
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            if callable(signal.getsignal(sig)):
                saved[sig] = signal.signal(sig, lambda n, _frame: caught.append(n))
        yield
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)
        for sig in caught[:1]:
            saved[sig](sig, None)


class _Pool(Executor):
    def __init__(self, jobs: int, runner: Callable[[Any], dict[str, Any]]) -> None:
        # Two tasks per worker in flight keep every worker busy between hand-overs.
        super().__init__(window=2 * jobs)
        # Spawned workers start from a clean interpreter: no state inherited from the parent can
        # leak into a result, which is what makes results independent of the executor.
        ctx = multiprocessing.get_context("spawn")
        self.pool = ProcessPoolExecutor(max_workers=jobs, mp_context=ctx,
                                        initializer=_die_with, initargs=(os.getpid(),))
        self.runner = runner
        self._running: dict[Future[dict[str, Any]], Any] = {}
        # Finished futures, put there by the pool's threads.
        self._done: queue.SimpleQueue[Future[dict[str, Any]]] = queue.SimpleQueue()

    def _fill(self) -> None:
        while self._queue and len(self._running) < self.window:
            with _signals_held():
                t = self._queue.popleft()
                f = self.pool.submit(self.runner, t)
                self._running[f] = t
                f.add_done_callback(self._done.put)

    def _finished(self) -> list[Future[dict[str, Any]]]:
        """Block until a future finishes; return it and every other one finished by then."""
        done = [self._done.get()]
        with contextlib.suppress(queue.Empty):
            while True:
                done.append(self._done.get_nowait())
        return done

    def completed(self) -> Iterator[tuple[Any, dict[str, Any]]]:
        self._fill()
        while self._running:
            for f in sorted(self._finished(), key=lambda f: self._running[f].key):
                t = self._running.pop(f)
                with _signals_held():
                    result = f.result()
                yield t, result
            self._fill()

    def close(self, abort: bool = False) -> None:
        try:
            if not abort:  # Drop the queued tasks, let the running ones finish.
                with _signals_held():
                    for f in self._running:
                        f.cancel()
                while True:
                    with _signals_held():
                        if all(f.done() for f in self._running):
                            break
                    self._finished()
        except BaseException:
            abort = True
            raise
        finally:
            with _signals_held():
                if abort:  # End the workers first: nothing below may wait for a task.
                    for proc in list((self.pool._processes or {}).values()):
                        with contextlib.suppress(OSError, AttributeError):
                            proc.kill()
                self.pool.shutdown(wait=True, cancel_futures=True)  # Drops the queued tasks.


def open_executor(
    executor: str = "local",
    jobs: int | None = None,
    ray_address: str | None = None,
    runner: Callable[[Any], dict[str, Any]] = run_task,
) -> Executor:
    """An :class:`Executor` (a context manager) for ``"local"`` or ``"ray"``.

    ``"local"`` with ``jobs == 1`` runs each task in this process when it is collected;
    otherwise ``jobs`` spawned worker processes (default: ``os.cpu_count()``). ``"ray"`` runs
    on the cluster at ``ray_address`` (``None``: a local Ray started here and shut down on
    close).
    """
    if executor == "ray":
        return _Ray(ray_address, runner)
    if executor != "local":
        raise InputError(f"--executor must be one of {', '.join(EXECUTORS)} (got {executor!r})")
    n = (os.cpu_count() or 1) if jobs is None else jobs
    if n < 1:
        raise InputError(f"--jobs must be >= 1 (got {n})")
    return _InProcess(runner) if n == 1 else _Pool(n, runner)


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as exc:
        raise InputError(
            "--executor ray needs Ray: pip install 'cfql[ray]' (or pip install 'ray>=2.9')"
        ) from exc
    return ray


def _probe_ray_address(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast with one line if nothing listens at ``address`` (``ray.init`` retries for minutes).

    ``"auto"`` and addresses without a port are left to Ray.
    """
    if address == "auto":
        return
    hostport = address.split("://", 1)[-1]
    host, sep, port = hostport.rpartition(":")
    if not sep or not port.isdigit():
        return
    try:
        with socket.create_connection((host, int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise InputError(
            f"--ray-address: no Ray cluster reachable at {address} ({exc.strerror or exc})"
        ) from None


class _Ray(Executor):
    def __init__(self, address: str | None, runner: Callable[[Any], dict[str, Any]]) -> None:
        ray = _import_ray()
        if address:
            _probe_ray_address(address)
        self.started_here = False
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
            if address:
                kwargs["address"] = address
            try:
                ray.init(**kwargs)
            except (ConnectionError, ValueError, RuntimeError) as exc:
                raise InputError(
                    f"--ray-address: cannot connect to Ray at {address!r} ({exc})"
                ) from exc
            self.started_here = True
        cpus = int(ray.cluster_resources().get("CPU", 1))
        super().__init__(window=2 * max(1, cpus))
        self.ray = ray
        self.remote = ray.remote(runner)
        self._running: dict[Any, Any] = {}

    def _fill(self) -> None:
        while self._queue and len(self._running) < self.window:
            t = self._queue.popleft()
            self._running[self.remote.remote(t)] = t

    def completed(self) -> Iterator[tuple[Any, dict[str, Any]]]:
        self._fill()
        while self._running:
            done, _ = self.ray.wait(list(self._running), num_returns=1)
            for ref in done:
                t = self._running.pop(ref)
                yield t, self.ray.get(ref)
            self._fill()

    def close(self, abort: bool = False) -> None:
        for ref in self._running:
            self.ray.cancel(ref)
        self._running.clear()
        if self.started_here:
            self.ray.shutdown()
