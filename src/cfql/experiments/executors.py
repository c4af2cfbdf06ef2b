"""Run a list of tasks in this process, in local worker processes, or on Ray.

Every executor returns the same list: one result per task, sorted by task key, so the bytes
written from it never depend on the executor, the number of workers or the order in which
tasks finish. Workers get nothing but the frozen :class:`~cfql.experiments.tasks.Task`, so a
result is a function of the task alone.
"""

from __future__ import annotations

import multiprocessing
import os
import socket
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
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
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError("task keys must be unique")
    ordered = sorted(tasks, key=lambda t: t.key)
    if executor == "ray":
        results = _run_ray(ordered, ray_address, progress, runner)
    elif executor == "local":
        n = (os.cpu_count() or 1) if jobs is None else jobs
        if n < 1:
            raise InputError(f"--jobs must be >= 1 (got {n})")
        if n == 1 or len(ordered) <= 1:
            results = _run_inprocess(ordered, progress, runner)
        else:
            results = _run_pool(ordered, n, progress, runner)
    else:
        raise InputError(f"--executor must be one of {', '.join(EXECUTORS)} (got {executor!r})")
    return results


def _run_inprocess(
    tasks: Sequence[Task], progress: Progress | None, runner: Callable[[Task], dict[str, Any]]
) -> list[dict[str, Any]]:
    out = []
    for t in tasks:
        out.append(runner(t))
        if progress:
            progress(t)
    return out


def _run_pool(
    tasks: Sequence[Task],
    jobs: int,
    progress: Progress | None,
    runner: Callable[[Task], dict[str, Any]],
) -> list[dict[str, Any]]:
    # Spawned workers start from a clean interpreter: no state inherited from the parent can
    # leak into a result, which is what makes results independent of the executor.
    ctx = multiprocessing.get_context("spawn")
    results: dict[int, dict[str, Any]] = {}
    with ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=ctx) as pool:
        futures = {pool.submit(runner, t): i for i, t in enumerate(tasks)}
        pending = set(futures)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in done:
                    i = futures[f]
                    results[i] = f.result()
                    if progress:
                        progress(tasks[i])
        except BaseException:
            for f in pending:
                f.cancel()
            raise
    return [results[i] for i in range(len(tasks))]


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


def _run_ray(
    tasks: Sequence[Task],
    address: str | None,
    progress: Progress | None,
    runner: Callable[[Task], dict[str, Any]],
) -> list[dict[str, Any]]:
    ray = _import_ray()
    if address:
        _probe_ray_address(address)
    started_here = False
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
        started_here = True
    try:
        remote = ray.remote(runner)
        refs = [remote.remote(t) for t in tasks]
        index = {ref: i for i, ref in enumerate(refs)}
        results: dict[int, dict[str, Any]] = {}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                i = index[ref]
                results[i] = ray.get(ref)
                if progress:
                    progress(tasks[i])
        return [results[i] for i in range(len(tasks))]
    finally:
        if started_here:
            ray.shutdown()
