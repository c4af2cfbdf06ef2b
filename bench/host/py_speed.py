"""Host speed of the controller steps through the Python bindings (``cfql.controller``).

Called by ``bench/run_bench.py``; the figures go to ``bench/results/host.json`` under
``python``. Each figure is the median over repeats of the wall time of replaying the whole
recorded trace, divided by the number of (robot) steps, in nanoseconds:

- ``robot_ns_per_step``: ``Robot(agent).step(x)`` once per step (one robot; the per-call
  cost of the binding dominates).
- ``batch_ns_per_robot_step``: ``RobotBatch(agent, N).step(X)`` with N robots all given the
  trace's reading (one C call per step for all robots), per robot and step.

Rows ``controller_AGENT`` use navigation mode (the whole controller); rows ``avoid_AGENT``
use ``mode="avoid"``, where the obstacle-avoidance learner (QL, FQL or CFQL) drives and
learns at every step: the learner's step through the bindings, plus the robot wrapper's
few comparisons (there is no separate learner binding yet).
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

AGENTS = ("ql", "fql", "cfql")
#: Robots of the batch figure.
BATCH = 256
REPEATS = 5


def load_trace(trace: Path) -> np.ndarray:
    """(T, 4) uint16 readings of a trace CSV (its first five columns)."""
    data = np.loadtxt(trace, delimiter=",", skiprows=1, dtype=np.int64, ndmin=2)
    return data[:, 1:5].astype(np.uint16)


def _median_ns(fn: Any, repeats: int) -> float:
    """Median wall time of ``fn()`` over ``repeats`` runs after one warm-up, ns."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        fn()
        times.append(time.perf_counter_ns() - t0)
    return statistics.median(times)


def python_speed(trace: Path, repeats: int = REPEATS) -> dict[str, Any]:
    """Python-binding figures per agent, or ``{"skipped": reason}`` without the bindings."""
    try:
        from cfql.controller import Robot, RobotBatch  # noqa: PLC0415
    except ImportError as exc:
        return {"skipped": f"cfql.controller unavailable: {exc}"}
    xs = load_trace(trace)
    rows = [x for x in xs]
    batches = [np.ascontiguousarray(np.broadcast_to(x, (BATCH, 4))) for x in xs]
    out: dict[str, Any] = {"repeats": repeats, "trace_steps": len(xs), "batch_robots": BATCH}
    for mode, agent in [(m, a) for m in ("navigate", "avoid") for a in AGENTS]:
        def single(agent: str = agent, mode: str = mode) -> None:
            robot = Robot(agent, mode=mode, seed=0)
            for x in rows:
                robot.step(x)

        def batch(agent: str = agent, mode: str = mode) -> None:
            robots = RobotBatch(agent, BATCH, seeds=list(range(BATCH)), mode=mode)
            for x in batches:
                robots.step(x)

        key = f"controller_{agent}" if mode == "navigate" else f"avoid_{agent}"
        out[key] = {
            "robot_ns_per_step": round(_median_ns(single, repeats) / len(xs), 1),
            "batch_ns_per_robot_step": round(_median_ns(batch, repeats) / (len(xs) * BATCH), 2),
        }
    return out
