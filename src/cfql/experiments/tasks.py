"""Experiments as data: small frozen task descriptions, each run by one pure function.

A :class:`Task` says what to run (kind, agent, arena, start, seed index, budget); :func:`run_task`
runs it and returns a JSON-ready dict. The integer seed of every run is derived from the task's
identity by a hash (:func:`derive_seed`), never from the order tasks run in or from Python's
salted ``hash()``, so the same task gives the same result in any process, on any executor.

Kinds:

- ``"learn"``: one learning run of the ``avoid`` or ``seek`` behaviour (``cfql.runs
  .learn_run``), or a baseline on ``avoid``: ``"braitenberg"``, or ``"spin"``, ``"forward"``,
  ``"reactive"`` (:func:`cfql.benchmark.evaluate.baseline_learn_run`).
- ``"navigate"``: one navigation run from start ``start`` with the full controller
  (``runs.navigate_run``) or the Braitenberg baseline.
- ``"plan"``: the shortest collision-free path from start ``start`` to the goal circle.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from typing import Any

LEARNERS = ("ql", "fql", "cfql")


@dataclass(frozen=True, order=True)
class Task:
    """One independent run.

    Attributes:
        kind: ``"learn"``, ``"navigate"`` or ``"plan"``.
        agent: ``ql``, ``fql``, ``cfql``, ``random`` (learn/avoid only), ``braitenberg`` or
            ``planner``.
        arena: Path of the arena TOML file.
        behaviour: ``"avoid"`` or ``"seek"`` for learn tasks, ``""`` otherwise.
        start: Start index (0-based) for navigate/plan tasks, ``-1`` otherwise.
        seed_index: Index of the seed, 0 .. N-1 (``0`` for plan tasks).
        steps: Learning iterations (learn) or the step budget (navigate), in control steps.
        engine: ``"cfql"`` or ``"mujoco"`` (navigate tasks); the seed does not depend on it,
            so a run in MuJoCo is the cfql run's twin (same controller seeds and noise).
        robot: The robot variant of learn and navigate tasks, a shipped name or a robot file
            (:mod:`cfql.sim.robot`). Neither the seed nor, for ``"nominal"``, the key or the
            recorded task depend on it: existing results are unchanged, and a variant's run
            is the nominal run's twin (same controller seeds and noise).
    """

    kind: str
    agent: str
    arena: str
    behaviour: str = ""
    start: int = -1
    seed_index: int = 0
    steps: int = 0
    engine: str = "cfql"
    robot: str = "nominal"

    @property
    def key(self) -> str:
        """A stable, human-readable identity, used to sort results."""
        return (
            f"{self.kind}/{self.agent}/{self.behaviour or '-'}/start{self.start}"
            f"/seed{self.seed_index:04d}/steps{self.steps}"
            + ("" if self.engine == "cfql" else f"/{self.engine}")
            + ("" if self.robot == "nominal" else f"/robot-{self.robot}")
        )

    @property
    def seed(self) -> int:
        """The integer seed of this run (see :func:`derive_seed`)."""
        return derive_seed(self)


def derive_seed(task: Task) -> int:
    """A 31-bit seed from the task's kind, agent, behaviour, start and seed index.

    The arena path and budget are left out, so a quick run and a full run of the same seed
    index differ only in their budget. SHA-256 makes the seed independent of process and
    platform.
    """
    ident = (
        f"cfql-reproduce/{task.kind}/{task.agent}/{task.behaviour}/{task.start}/{task.seed_index}"
    )
    return int.from_bytes(hashlib.sha256(ident.encode()).digest()[:4], "big") & 0x7FFFFFFF


def _canonical(obj: Any) -> Any:
    """A JSON round trip: numpy scalars become Python numbers, tuples become lists."""
    return json.loads(json.dumps(obj, default=_json_default, allow_nan=False))


def _json_default(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


#: Baselines of the paper's obstacle-avoidance experiment that drive the robots' own actions.
PAPER_OA_BASELINES = ("spin", "forward", "reactive")


def run_task(task: Any) -> dict[str, Any]:
    """Run one task and return its result: ``{"task": {...}, "seed": int, "result": {...}}``.

    A pure function of ``task``: no timing, no host data in the result. The benchmark's and
    the seek study's tasks (:mod:`cfql.benchmark`) and render tasks
    (:mod:`cfql.experiments.render`) run through their own runners.
    """
    if not isinstance(task, Task):
        from cfql.experiments.render import RenderTask, run_render_task

        if isinstance(task, RenderTask):
            return run_render_task(task)  # File bytes: not a JSON document.
        from cfql.benchmark.seek import SeekTask, run_seek_task
        from cfql.benchmark.study import run_bench_task
        from cfql.experiments.adapt import AdaptTask, run_adapt_task

        if isinstance(task, AdaptTask):
            return _canonical(run_adapt_task(task))

        result = run_seek_task(task) if isinstance(task, SeekTask) else run_bench_task(task)
        return _canonical(result)
    seed = task.seed
    if task.kind == "plan":
        result = _run_plan(task)
    elif task.kind == "learn":
        result = _run_learn(task, seed)
    elif task.kind == "navigate":
        result = _run_navigate(task, seed)
    else:
        raise ValueError(f"unknown task kind {task.kind!r}")
    result.pop("policy", None)  # Learned tables are not part of the reproduction's outputs.
    recorded = asdict(task)
    if task.robot == "nominal":
        del recorded["robot"]  # Results of runs without a variant stay as they were.
    return _canonical({"task": recorded, "key": task.key, "seed": seed, "result": result})


def _run_plan(task: Task) -> dict[str, Any]:
    from cfql.experiments.planner import scene_from_arena, shortest_path
    from cfql.sim import SimParams, load_arena

    # The goal circle of the plan is the success region of a navigation run (the robot's
    # centre within the arena's goal radius), so path ratios compare like with like.
    arena = load_arena(task.arena)
    params = SimParams()
    x, y, _ = arena.starts[task.start]
    scene = scene_from_arena(arena)
    plan = shortest_path(scene, (x, y), float(params.robot_radius_m))
    if plan is None:
        return {"reachable": False, "length_m": None, "waypoints": [], "goal_radius_m": None}
    return {
        "reachable": True,
        "length_m": plan.length_m,
        "waypoints": plan.waypoints,
        "goal_radius_m": scene.goal_radius_m,
    }


def _run_learn(task: Task, seed: int) -> dict[str, Any]:
    if task.agent in PAPER_OA_BASELINES:
        from cfql.benchmark.evaluate import baseline_learn_run

        return baseline_learn_run(task.arena, task.agent, task.steps, seed, robot=_robot(task))
    if task.agent == "braitenberg":
        from cfql.benchmark.braitenberg import braitenberg_avoid_run

        return braitenberg_avoid_run(task.arena, task.steps, seed, robot=_robot(task))
    from cfql.runs import learn_run

    return dict(learn_run(task.arena, task.agent, task.behaviour, task.steps, seed,
                          robot=_robot(task)))


def _run_navigate(task: Task, seed: int) -> dict[str, Any]:
    if task.agent == "braitenberg":
        from cfql.benchmark.braitenberg import braitenberg_navigate_run

        return braitenberg_navigate_run(task.arena, task.start, seed, task.steps,
                                        robot=_robot(task))
    from cfql.runs import navigate_run

    return dict(navigate_run(task.arena, task.agent, task.start, seed, task.steps,
                             engine=task.engine, robot=_robot(task)))


def _robot(task: Task) -> str | None:
    """The task's robot for the run functions (None: the nominal robot, no wrapper)."""
    return None if task.robot == "nominal" else task.robot
