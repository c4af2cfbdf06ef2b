"""Learning obstacle avoidance with the bare learners of the core, no hand-written help.

``train(agent, arena, steps, seed, reward)`` drives one robot whose obstacle-avoidance learner
(QL, FQL or CFQL, the C core's code with its robot's parameters) chooses every action and learns
from every step, the reward of each action arriving with the next readings (eq. 1's (s, a, r, s')).
Unlike the robots' avoid mode there is no escape reflex and no stuck watch: nothing but the
learner drives, so whatever the frozen policy does afterwards was learned.

Training runs in episodes of ``episode_steps`` control steps, each from a fresh random
collision-free pose of the training arena (the learner forgets its last action at a reset, so no
update spans two episodes); the q table carries over. At every checkpoint the frozen greedy
policy can be evaluated by a callback, which gives the learning curve.

Rewards: ``progress`` (:mod:`cfql.rewards`; CFQL learns from the level 0..4, QL and
FQL from ``level / 2 - 1``) or ``paper`` (+1 / 0 / -1 from the IR readings; CFQL learns from its
+1-shifted design 2 / 1 / 0). CFQL's q values start at the fixed point that makes it the exact
affine image of FQL started at 0 under the same reward (``q_init = (level of reward 0) *
2**Q_SHIFT / (1 - gamma)``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cfql.benchmark.evaluate import random_poses
from cfql.benchmark.policies import LEARNERS, make_learner
from cfql.benchmark.schedules import DEFAULT_SCHEDULE, learner_params
from cfql.rewards import REWARDS, action_pairs, forward_step_m, progress_level
from cfql.runs import TRAIN_SPAWN_KEY

#: Control steps per training episode (one random start pose each).
EPISODE_STEPS = 500


def _cfql_q_init(zero_level: int, q_shift: int, gamma_shift: int) -> int:
    """CFQL's q value of receiving level ``zero_level`` for ever (fixed point)."""
    return (zero_level << q_shift) << gamma_shift


def new_learner(agent: str, reward: str, seed: int, actions: str = "fig8", core: Any = None,
                **params: Any) -> Any:
    """The learner of ``agent`` for training under ``reward`` over ``actions``.

    ``params`` override the learner's defaults (C field names, e.g. ``alpha_shift`` or
    ``decay_period``); CFQL's ``q_init`` follows its discount. ``core`` (CFQL only) is the
    compiled core to run on.
    """
    if agent not in LEARNERS:
        raise ValueError(f"agent must be one of {', '.join(LEARNERS)} (got {agent!r})")
    if reward not in REWARDS:
        raise ValueError(f"reward must be one of {', '.join(REWARDS)} (got {reward!r})")
    if agent == "cfql":
        if core is None:
            from cfql import _core as core
        zero = 2 if reward == "progress" else 1  # The compact image of reward 0.
        gamma = params.get("gamma_shift", core.lib.cfql_cfql_default_params().gamma_shift)
        q_init = _cfql_q_init(zero, int(core.lib.CFQL_Q_SHIFT), int(gamma))
        return make_learner(agent, seed, actions, core=core, **{"q_init": q_init, **params})
    if core is not None:
        raise ValueError("only the cfql learner runs on another core")
    return make_learner(agent, seed, actions, **params)


def _reward(agent: str, reward: str, before: np.ndarray, after: np.ndarray, collided: bool,
            sensors: np.ndarray, step_m: float) -> tuple[float | int, float]:
    """One step's reward of one robot: ``(the learner's own, the QL/FQL scale)`` (the rules of
    :mod:`cfql.rewards` and :mod:`cfql.rules`, on arrays of one row)."""
    from cfql import rules

    if reward == "paper":
        paper = float(rules.reward_avoid(sensors)[0])
        if agent == "cfql":  # CFQL learns the compact, non-negative design.
            return int(rules.reward_avoid_compact(sensors)[0]), paper
        return paper, paper
    level = int(progress_level(before, after, np.array([collided]), step_m)[0])
    scaled = level / 2.0 - 1.0
    return (level if agent == "cfql" else scaled), scaled


def train(agent: str, arena: Any | Sequence[Any], steps: int, seed: int, reward: str = "progress",
          episode_steps: int = EPISODE_STEPS, checkpoints: Sequence[int] = (),
          on_checkpoint: Callable[[int, np.ndarray], Any] | None = None,
          params: Any = None, actions: str = "fig8", core: Any = None,
          learner_params: dict[str, Any] | None = None, engine: str = "cfql",
          robot: Any = None, q0: np.ndarray | None = None,
          wrap: Callable[[Any], Any] | None = None) -> dict[str, Any]:
    """Train one learner; returns its q table, the reward it collected and checkpoint results.

    Args:
        agent: ``"ql"``, ``"fql"`` or ``"cfql"``.
        arena: The training :class:`~cfql.sim.Arena`, or a sequence of them: episode ``e``
            then runs in ``arena[e % len(arena)]`` (one world per arena, one noise stream).
        steps: Learning steps in all, >= 1.
        seed: Seed of the learner's exploration, the poses and the simulator noise.
        reward: ``"progress"`` or ``"paper"``.
        episode_steps: Steps per episode (a new random pose each), >= 1.
        checkpoints: Step counts (0..steps) after which ``on_checkpoint`` is called.
        on_checkpoint: ``f(step, q_table)``; its results are returned in order.
        params: Simulator parameters (default :class:`~cfql.sim.SimParams`).
        actions: Action set, ``"fig8"`` (turns on the spot) or ``"fig9"`` (forward pivots).
        core: CFQL only: the compiled core to run on (default: the package's).
        learner_params: Overrides of the learner's parameters (C field names, e.g.
            ``epsilon``, ``decay_period``).
        engine: ``"cfql"`` or ``"mujoco"`` (:func:`cfql.sim.engines.make_world`).
        robot: The robot variant (:mod:`cfql.sim.robot`; None: the nominal robot).
        q0: The q table to start from (None: the learner's initial table); set before the
            first step, so the streams are those of a run from the initial table.
        wrap: ``f(learner) -> learner`` with the same ``act``, ``learn``, ``forget`` and ``q``,
            to add to the learning rule around the core's (a benchmark's experiment; None:
            the learner itself).

    Returns:
        ``{"q": (9, 3) table, "rewards_paper_scale": per-step rewards on the QL/FQL scale,
        "collisions": int, "checkpoints": [f(step, q), ...]}``.
    """
    from cfql.sim import SimParams
    from cfql.sim.engines import make_world

    if steps < 1 or episode_steps < 1:
        raise ValueError(f"steps and episode_steps must be >= 1 (got {steps}, {episode_steps})")
    root = np.random.SeedSequence(seed, spawn_key=TRAIN_SPAWN_KEY)
    learner_seed = int(root.generate_state(1)[0])
    pose_seq, sim_seq = root.spawn(2)
    learner = new_learner(agent, reward, int(learner_seed), actions, core,
                          **(learner_params or {}))
    if q0 is not None:
        learner.q = np.asarray(q0)
    if wrap is not None:
        learner = wrap(learner)
    pose_rng, sim_rng = np.random.default_rng(pose_seq), np.random.default_rng(sim_seq)
    arenas = list(arena) if isinstance(arena, Sequence) else [arena]
    if not arenas:
        raise ValueError("train needs at least one arena")
    worlds = [make_world(engine, a, 1, params or SimParams(), sim_rng, robot=robot)
              for a in arenas]
    world = worlds[0]
    step_m, pairs = forward_step_m(world.params), action_pairs(actions)
    marks = sorted(set(int(c) for c in checkpoints))
    results: list[Any] = []
    if marks and marks[0] == 0 and on_checkpoint is not None:
        results.append(on_checkpoint(0, learner.q))
    rewards: list[float] = []
    collisions = 0
    for t in range(steps):
        if t % episode_steps == 0:
            world = worlds[(t // episode_steps) % len(worlds)]
            world.reset(random_poses(world, 1, pose_rng))
            learner.forget()
            sensors = world.sense()
            pose = world.poses
        out = learner.act(int(sensors[0, 0]), int(sensors[0, 1]))
        wheels = pairs[out] if agent == "ql" else out
        collided = bool(world.step(np.asarray(wheels, dtype=np.int16).reshape(1, 2))[0])
        after = world.poses
        sensors = world.sense()
        own, paper_scale = _reward(agent, reward, pose, after, collided, sensors, step_m)
        learner.learn(own, int(sensors[0, 0]), int(sensors[0, 1]))
        rewards.append(paper_scale)
        collisions += collided
        pose = after
        if on_checkpoint is not None and t + 1 in marks:
            results.append(on_checkpoint(t + 1, learner.q))
    return {"q": learner.q, "rewards_paper_scale": rewards, "collisions": collisions,
            "checkpoints": results}


def learn_progress_run(arena_path: str, agent: str, steps: int, seed: int,
                       actions: str = "fig8", engine: str = "cfql",
                       robot: Any = None, schedule: str = DEFAULT_SCHEDULE) -> dict[str, Any]:
    """``cfql learn --reward progress``: one training run in one arena, as ``learn.json``.

    Returns the ``learn.json`` content (``rewards`` on the learner's own scale, CFQL's levels
    0..4; ``rewards_paper_scale`` on the QL/FQL scale) plus ``"policy"``: the learned
    :class:`~cfql.policy.Policy`, whose ``meta`` records the reward and the action set.
    ``schedule``: the learner's exploration and learning-rate schedule
    (:data:`cfql.benchmark.schedules.SCHEDULES`; the benchmark's by default).
    """
    from cfql.policy import Policy
    from cfql.sim import load_arena
    from cfql.sim.robot import recorded_name

    arena = load_arena(arena_path)
    params = learner_params(agent, schedule)
    run = train(agent, arena, steps, seed, reward="progress", actions=actions, engine=engine,
                robot=robot, learner_params=params)
    paper = run["rewards_paper_scale"]
    own = [int(round(2 * r + 2)) for r in paper] if agent == "cfql" else paper
    meta = {"arena": arena.name, "behaviour": "avoid", "seed": int(seed), "steps": int(steps),
            "reward": "progress", "actions": actions, "schedule": schedule}
    empty_seek = make_learner(agent).q  # The robot's seek table is not trained here.
    extra = {} if recorded_name(robot) is None else {"robot": recorded_name(robot)}
    return {
        **extra,
        "agent": agent, "behaviour": "avoid", "reward": "progress", "actions": actions,
        "schedule": schedule, "learner_params": params, "engine": engine,
        "arena": arena.name, "arena_file": str(arena_path), "seed": int(seed),
        "steps": int(steps), "episode_steps": EPISODE_STEPS,
        "rewards": own, "rewards_paper_scale": paper,
        "accumulated": float(sum(own)), "accumulated_paper_scale": float(sum(paper)),
        "collisions": int(run["collisions"]),
        "policy": Policy(agent, {"avoid": run["q"], "seek": empty_seek}, meta),
    }
