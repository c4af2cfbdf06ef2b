"""Evaluation without learning: a frozen policy driven from many random poses of one arena.

``evaluate(policy, arena, poses, steps, seed)`` places ``poses`` robots at random collision-free
poses (uniform position and heading, drawn from the seed), drives all of them ``steps`` control
steps with the policy (one batched simulator step per control step), and scores each robot:

- ``paper_reward``: the paper's obstacle-avoidance reward summed over the steps (-1/0/+1 per
  step, the QL/FQL scale), computed from the readings after each move.
- ``progress_reward``: the progress reward (:mod:`cfql.rewards`) summed over the
  steps, on the QL/FQL scale (-1 .. +1 per step).
- ``collisions``: refused moves.
- ``coverage_cells``: distinct 5 cm x 5 cm cells the body's centre visited.
- ``met_obstacle``: whether any IR reading was ever above 0, i.e. an obstacle came within the
  sensors' range (a robot that never meets an obstacle tells nothing about avoidance).

The run is a pure function of (policy, arena, poses, steps, seed): the poses, the simulator's
noise and a random policy's choices come from three streams spawned from
``SeedSequence(seed, spawn_key=EVAL_SPAWN_KEY)`` (:mod:`cfql.runs`), never the streams that a
training run of the same seed draws.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cfql.benchmark.policies import BatchPolicy, baseline
from cfql.rewards import forward_step_m, paper_reward, progress_level
from cfql.runs import EVAL_SPAWN_KEY, run_world
from cfql.stats import summarise

#: Side of a coverage cell, metres.
CELL_M = 0.05
#: Clearance of a random start pose from walls and obstacles beyond the body, metres.
POSE_MARGIN_M = 0.005
#: Fields of every per-pose record and of the summary.
FIELDS = ("paper_reward", "progress_reward", "collisions", "coverage_cells")


#: Pitch of the grid that proves, before any sampling, that a random pose fits (metres).
POSE_GRID_M = 0.005
#: Grid points whose exact clearance is checked (the kernel's test flags no centre deep inside
#: an obstacle, so a few are confirmed in Python).
_POSE_PROBES = 2048


def _pose_area_check(world: Any, r: float) -> None:
    """Fail at once, with one line naming the arena, when no pose of clearance ``r`` fits.

    Clearance is 1-Lipschitz, so a fitting pose lies within ``POSE_GRID_M / sqrt 2`` of a
    grid point of clearance at least ``r - POSE_GRID_M / sqrt 2``; no such grid point means no
    pose fits anywhere.
    """
    from dataclasses import replace

    from cfql.errors import InputError
    from cfql.sim import World

    arena, h = world.arena, POSE_GRID_M
    need = r - h / np.sqrt(2)
    xs = np.arange(r, arena.width_m - r + 1e-12, h)
    ys = np.arange(r, arena.height_m - r + 1e-12, h)
    fits = False
    if len(xs) and len(ys):
        # Only its overlap test is used: the generator feeds no draw.
        probe = World(arena, 1, replace(world.params, robot_radius_m=float(need)),
                      np.random.default_rng(0))
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        grid = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
        free = grid[~probe.overlapping(grid, inside=False)]
        pick = free[np.linspace(0, len(free) - 1, min(len(free), _POSE_PROBES)).astype(int)] \
            if len(free) else free
        fits = any(arena.clearance(x, y) >= need for x, y in pick[:, :2].tolist())
    if not fits:
        raise InputError(f"{arena.name}: no random start pose fits (a robot of radius "
                         f"{world.params.robot_radius_m:g} m plus {POSE_MARGIN_M:g} m touches a "
                         "wall or an obstacle everywhere); give an arena with free space")


def random_poses(world: Any, n: int, rng: np.random.Generator) -> np.ndarray:
    """``(n, 3)`` collision-free poses of ``world``'s arena, uniform in position and heading.

    A candidate is kept when the body, grown by ``POSE_MARGIN_M``, touches nothing. Candidates
    are drawn in blocks, so the result is a function of ``rng``'s state only. An arena where no
    pose fits fails at once (:func:`_pose_area_check`), not after a long search.

    Raises:
        InputError: no pose fits, or too few were found (one line naming the arena).
    """
    from cfql.errors import InputError

    arena, r = world.arena, world.params.robot_radius_m + POSE_MARGIN_M
    out: list[np.ndarray] = []
    if min(arena.width_m, arena.height_m) <= 2 * r:
        _pose_area_check(world, r)  # Nothing to draw from: say so before drawing.
    for k in range(1000):
        if k == 1:
            _pose_area_check(world, r)  # Only when the first block came up short.
        m = max(64, 4 * n)
        cand = np.column_stack([
            rng.uniform(r, arena.width_m - r, m), rng.uniform(r, arena.height_m - r, m),
            rng.uniform(-np.pi, np.pi, m)])
        free = np.array([arena.clearance(x, y) >= r for x, y in cand[:, :2]])
        out.extend(cand[free])
        if len(out) >= n:
            return np.array(out[:n])
    raise InputError(f"{arena.name}: could not place {n} random start poses (the free space "
                     "is too small)")


#: Start poses of recent evaluations: ``(id(arena), params, n, seed)`` -> ``(arena, poses)``.
#: Experiments evaluate many policies from the same poses (every checkpoint of a curve, every
#: fixed policy of a seed index), and drawing them tests each candidate's clearance in Python.
#: The arena is held in the value, so its id cannot be reused while the entry lives.
_POSES: dict[tuple[Any, ...], tuple[Any, np.ndarray]] = {}
_POSES_MAX = 512


def _start_poses(world: Any, n: int, seed: int, rng: np.random.Generator) -> np.ndarray:
    """:func:`random_poses` of ``world`` from ``rng``, the pose stream of ``seed``
    (:func:`_streams`), memoised: a pure function of the arena, parameters, n and seed."""
    key = (id(world.arena), world.params, n, seed)
    hit = _POSES.get(key)
    if hit is not None and hit[0] is world.arena:
        return hit[1]
    poses = random_poses(world, n, rng)
    poses.setflags(write=False)
    if len(_POSES) >= _POSES_MAX:
        _POSES.clear()
    _POSES[key] = (world.arena, poses)
    return poses


def _streams(seed: int) -> tuple[np.random.Generator, ...]:
    seqs = np.random.SeedSequence(seed, spawn_key=EVAL_SPAWN_KEY).spawn(3)
    return tuple(np.random.default_rng(s) for s in seqs)


def rollout(policy: BatchPolicy, world: Any, steps: int, rng: np.random.Generator
            ) -> dict[str, np.ndarray]:
    """Drive every robot of ``world`` from its current pose; per-robot totals as arrays."""
    return _rollout([world], steps, lambda sensors: policy.act(sensors, rng))[0]


def rollout_many(policy: BatchPolicy, worlds: list[Any], steps: int,
                 rngs: list[np.random.Generator]) -> list[dict[str, np.ndarray]]:
    """:func:`rollout` of each world with its ``rng``, the same totals.

    A row-wise policy (``policy.row_wise``: its commands for stacked readings are the stack of
    its commands for each block, and it draws nothing from ``rng``) drives every world's
    robots in one :meth:`act` per step, so the Python work of a step is done once for all the
    worlds; any other policy drives each world in turn."""
    if len(worlds) > 1 and getattr(policy, "row_wise", False):
        return _rollout(worlds, steps, lambda sensors: policy.act(sensors, rngs[0]))
    return [rollout(policy, w, steps, r) for w, r in zip(worlds, rngs, strict=True)]


def _wiring(worlds: list[Any]) -> tuple[list[Any], Any, Any]:
    """``(worlds, commands, readings)``: the worlds to step and the maps of the stacked commands
    and readings. Worlds of one robot variant (:class:`~cfql.sim.robot.RobotWorld`) wired
    alike give their inner worlds and the variant's maps, applied once to all the robots."""
    from cfql.sim.robot import RobotWorld

    first = worlds[0]
    if len(worlds) > 1 and isinstance(first, RobotWorld) and all(
            first.wired_like(w) for w in worlds[1:]):
        return [w.inner for w in worlds], first.map_commands, first.map_readings
    return worlds, None, None


def _rollout(worlds: list[Any], steps: int, act: Any) -> list[dict[str, np.ndarray]]:
    """Drive ``worlds`` in lockstep, ``act`` mapping the stacked readings to stacked commands."""
    worlds, commands, readings = _wiring(worlds)
    sizes = [w.n_robots for w in worlds]
    cuts = np.cumsum(sizes)[:-1].tolist()
    n = sum(sizes)

    def joined(parts: list[np.ndarray]) -> np.ndarray:
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    step_m = forward_step_m(worlds[0].params) if len(worlds) == 1 else joined(
        [np.full(k, forward_step_m(w.params)) for w, k in zip(worlds, sizes, strict=True)])
    paper = np.zeros(n, dtype=np.int64)
    levels = np.zeros(n, dtype=np.int64)
    collisions = np.zeros(n, dtype=np.int64)
    met = np.zeros(n, dtype=bool)
    pose = joined([w.poses for w in worlds])
    cells = _Cells(n)
    cells.add(pose)

    def sense() -> np.ndarray:
        raw = joined([w.sense() for w in worlds])
        return raw if readings is None else readings(raw)

    sensors = sense()
    met |= (sensors[:, :2] > 0).any(axis=1)
    for _ in range(steps):
        wheels = act(sensors)
        if commands is not None:  # RobotWorld.map_wheels' own check, for the stack.
            wheels = np.asarray(wheels)
            if wheels.dtype.kind not in "iu":
                raise TypeError(f"wheels must be integer speed units (got dtype {wheels.dtype})")
            wheels = commands(wheels)
        blocks = np.split(wheels, cuts) if cuts else [wheels]
        collided = joined([w.step(b) for w, b in zip(worlds, blocks, strict=True)])
        after = joined([w.poses for w in worlds])
        sensors = sense()
        paper += paper_reward(sensors)
        levels += progress_level(pose, after, collided, step_m)
        collisions += collided
        met |= (sensors[:, :2] > 0).any(axis=1)
        cells.add(after)
        pose = after
    totals = {
        "paper_reward": paper,
        "progress_reward": levels / 2.0 - steps,  # Sum of level / 2 - 1 over the steps.
        "collisions": collisions,
        "coverage_cells": cells.counts(),
        "met_obstacle": met,
    }
    if not cuts:
        return [totals]
    split = {k: np.split(v, cuts) for k, v in totals.items()}
    return [{k: split[k][j] for k in totals} for j in range(len(worlds))]


class _Cells:
    """The distinct :data:`CELL_M` grid cells each of n robots has visited.

    Poses are buffered and folded into one sorted array of distinct (robot, cell) codes every
    :attr:`FOLD` steps, so memory stays bounded by the cells visited, not the steps."""

    FOLD = 256
    #: Cell indices are offset by this and packed with the robot index into 63 bits.
    _HALF = 1 << 20

    def __init__(self, n: int) -> None:
        if n >= 1 << 21:
            raise ValueError(f"at most {(1 << 21) - 1} robots (got {n})")
        self.n = n
        self._robot = np.arange(n, dtype=np.int64) << 42
        self._seen = np.zeros(0, dtype=np.int64)
        self._buffer: list[np.ndarray] = []

    def add(self, poses: np.ndarray) -> None:
        """Visit each robot's cell at ``poses`` (n, >= 2) [x_m, y_m, ...]."""
        ij = np.floor_divide(poses[:, :2], CELL_M).astype(np.int64) + self._HALF
        self._buffer.append(self._robot | (ij[:, 0] << 21) | ij[:, 1])
        if len(self._buffer) >= self.FOLD:
            self._fold()

    def _fold(self) -> None:
        self._seen = np.unique(np.concatenate([self._seen, *self._buffer]))
        self._buffer = []

    def counts(self) -> np.ndarray:
        """(n,) int64: the number of distinct cells each robot has visited."""
        self._fold()
        return np.bincount(self._seen >> 42, minlength=self.n).astype(np.int64)


def summary_of(values: np.ndarray) -> dict[str, Any]:
    """``{median, mean, ci95}`` of one measure over poses (:func:`cfql.stats
    .summarise`; ci95: bootstrap of the median)."""

    s = summarise(values)
    return {k: s[k] for k in ("median", "mean", "ci95")}


def evaluate(policy: BatchPolicy, arena: Any, poses: int = 40, steps: int = 1000,
             seed: int = 0, params: Any = None, engine: str = "cfql",
             robot: Any = None) -> dict[str, Any]:
    """Evaluate a frozen policy from ``poses`` random poses, ``steps`` steps each.

    Args:
        policy: A baseline or a :class:`~cfql.benchmark.policies.GreedyPolicy`.
        arena: A loaded :class:`~cfql.sim.Arena`.
        poses: Number of random start poses (robots), >= 1.
        steps: Control steps from each pose, >= 1.
        seed: Seed of the poses, the simulator noise and a random policy's draws.
        params: Simulator parameters (default :class:`~cfql.sim.SimParams`).
        engine: ``"cfql"`` (the kinematic kernel) or ``"mujoco"``
            (:func:`cfql.sim.engines.make_world`); the same poses and noise streams in both.
        robot: The robot variant (:mod:`cfql.sim.robot`; None: the nominal robot); recorded
            as ``robot`` unless nominal.

    Returns:
        The ``eval.json`` content: ``summary`` (each of :data:`FIELDS` as ``{median, mean,
        ci95}``, plus ``ceiling_runs`` and ``no_obstacle_runs`` counts) and ``per_pose``.
    """
    return evaluate_many(policy, [arena], poses, steps, [seed], params, engine, robot)[0]


def evaluate_many(policy: BatchPolicy, arenas: list[Any], poses: int = 40, steps: int = 1000,
                  seeds: list[int] | None = None, params: Any = None, engine: str = "cfql",
                  robot: Any = None) -> list[dict[str, Any]]:
    """:func:`evaluate` of ``policy`` on each arena with its seed (default: all 0), the same
    documents; a row-wise policy runs all the arenas together (:func:`rollout_many`)."""
    from cfql.sim import SimParams
    from cfql.sim.engines import make_world
    from cfql.sim.robot import recorded_name

    if poses < 1 or steps < 1:
        raise ValueError(f"poses and steps must be >= 1 (got {poses}, {steps})")
    seeds = [0] * len(arenas) if seeds is None else list(seeds)
    if len(seeds) != len(arenas):
        raise ValueError(f"one seed per arena (got {len(seeds)} for {len(arenas)})")
    extra = {} if recorded_name(robot) is None else {"robot": recorded_name(robot)}
    worlds, starts, rngs = [], [], []
    for arena, seed in zip(arenas, seeds, strict=True):
        pose_rng, sim_rng, policy_rng = _streams(seed)
        world = make_world(engine, arena, poses, params or SimParams(), sim_rng, robot=robot)
        start = _start_poses(world, poses, seed, pose_rng)
        world.reset(start)
        worlds.append(world)
        starts.append(start)
        rngs.append(policy_rng)
    all_totals = rollout_many(policy, worlds, steps, rngs)
    return [_document(policy, arena, engine, poses, steps, seed, start, totals, extra)
            for arena, seed, start, totals in zip(arenas, seeds, starts, all_totals,
                                                  strict=True)]


def _document(policy: BatchPolicy, arena: Any, engine: str, poses: int, steps: int, seed: int,
              start: np.ndarray, totals: dict[str, np.ndarray], extra: dict[str, Any]
              ) -> dict[str, Any]:
    """The ``eval.json`` content of one arena's totals."""
    per_pose = []
    for i in range(poses):
        rec: dict[str, Any] = {"pose": i, "start_pose": [round(float(v), 6) for v in start[i]]}
        for f in FIELDS:
            v = totals[f][i]
            rec[f] = float(v) if f == "progress_reward" else int(v)
        rec["met_obstacle"] = bool(totals["met_obstacle"][i])
        per_pose.append(rec)
    summary: dict[str, Any] = {f: summary_of(totals[f]) for f in FIELDS}
    summary["ceiling_runs"] = int(np.sum(totals["paper_reward"] == steps))
    summary["no_obstacle_runs"] = int(np.sum(~totals["met_obstacle"]))
    return {
        **extra,
        "policy": policy.name, "arena": arena.name, "engine": engine, "poses": int(poses),
        "steps": int(steps), "seed": int(seed), "summary": summary, "per_pose": per_pose,
    }


def baseline_learn_run(arena_path: str, name: str, steps: int, seed: int,
                       start: int | None = None, robot: Any = None) -> dict[str, Any]:
    """A baseline in the paper's obstacle-avoidance experiment, shaped like ``learn.json``.

    The baseline (:data:`~cfql.benchmark.policies.BASELINES` except Braitenberg, over the robots'
    own Fig. 9 actions) drives ``steps`` iterations from ``arena.starts[seed % n]`` with the
    simulator noise of that run seed (:func:`cfql.runs.run_world`), so it sees what
    the learners see; the rewards are the paper's, from the readings after each move.
    ``robot`` is a robot variant (:mod:`cfql.sim.robot`; None: the nominal robot).
    """

    arena, world = run_world(arena_path, seed, robot=robot)
    k = seed % len(arena.starts) if start is None else start
    world.reset_to_start(k)
    policy = baseline(name, "fig9")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(2,)))
    sensors = world.sense()
    rewards: list[int] = []
    ir_max = int(sensors[0, :2].max())
    for _ in range(steps):
        world.step(policy.act(sensors, rng))
        sensors = world.sense()
        rewards.append(int(paper_reward(sensors)[0]))
        ir_max = max(ir_max, int(sensors[0, :2].max()))
    return {"agent": name, "behaviour": "avoid", "arena": arena.name,
            "arena_file": str(arena_path), "start": int(k), "seed": int(seed),
            "steps": int(steps), "rewards": rewards, "rewards_paper_scale": rewards,
            "accumulated": int(sum(rewards)), "accumulated_paper_scale": int(sum(rewards)),
            "collisions": int(world.collisions[0]), "ir_max": ir_max}
