"""Policies the benchmark evaluates: baselines and frozen greedy learners, batched over robots.

Every policy maps the ``(n, 4)`` sensor readings of n robots to ``(n, 2)`` wheel commands,
choosing among three actions left, forward, right of an action set
(:func:`cfql.rewards.action_pairs`): ``fig8``, turns on the spot ``(-v, v)``,
``(v, v)``, ``(v, -v)`` (the benchmark's default), or ``fig9``, the robots' forward pivots
``(0, v)``, ``(v, v)``, ``(v, 0)``. Braitenberg's wheel speeds are continuous.

Baselines:

- ``spin``: always ``left``, a constant turn (on the spot, or a pivot with ``fig9``). It
  maximises the paper's reward.
- ``forward``: always ``forward``.
- ``random``: each step one of the three actions, uniformly (from the injected generator).
- ``reactive``: a hand-written table over the 9 states of Table 1 (each IR reading far /
  medium / near at the QL robot's thresholds): forward when both are far, otherwise turn away
  from the nearer side (left when both are equally near). It is what a person would write.
- ``braitenberg``: the classic crossed-inhibition vehicle without phototaxis
  (:func:`cfql.benchmark.braitenberg.braitenberg_wheels`), continuous wheel speeds.

Competent comparators (:data:`COMPARATORS`; beside the study's baselines, not in its protocol):

- ``reflex-left`` / ``reflex-right``: forward unless an IR reading is near (above Table 1's
  near threshold), then turn left (right) on the spot (or pivot, with ``fig9``).
- ``reflex-away``: the same, turning away from the nearer side (left when equally near).
- ``wall-left`` / ``wall-right``: a bang-bang wall follower keeping the wall on that side at a
  reading between Table 1's far and near thresholds (integer wheel commands, its own).
- ``fuzzy-onehot``: the FQL rule base with each rule's q row one-hot on the ``reactive`` table's
  action, never trained (the FQL learner's greedy output, vectorised).
- ``best-constant``, ``best-table``: the best constant wheel command and the best of the 3^9
  tables over Table 1's states on the training arenas (:mod:`cfql.benchmark.best_table`).

Learners (``GreedyPolicy``): the C core's greedy action of a q table, no exploration, no
learning. Greedy ties go to the lowest action index in all three learners, so an untrained
learner (a flat table) is exactly ``spin``.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from cfql.benchmark.braitenberg import braitenberg_wheels
from cfql.rewards import action_pairs, avoid_speed

#: Baseline names, in the order reports show them.
BASELINES = ("spin", "forward", "random", "reactive", "braitenberg")
#: Comparators beside :data:`BASELINES` (the study's protocol runs only the baselines).
COMPARATORS = ("reflex-left", "reflex-right", "reflex-away", "wall-left", "wall-right",
               "fuzzy-onehot", "best-constant", "best-table")
#: Every name :func:`baseline` accepts.
ALL_BASELINES = BASELINES + COMPARATORS
#: Learners and the robot parameters their obstacle-avoidance learner runs with.
LEARNERS = ("ql", "fql", "cfql")


class BatchPolicy(Protocol):
    """What :func:`cfql.benchmark.evaluate.evaluate` drives.

    A policy may also set ``row_wise = True``: each robot's command is a function of its own
    readings only and ``act`` draws nothing from ``rng``, so the evaluation may stack the
    readings of several arenas' robots into one call (every policy here but ``random``)."""

    name: str

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """``(n, 2)`` int16 wheel commands for ``(n, 4)`` readings."""
        ...


def ql_thresholds() -> tuple[int, int]:
    """(far, near) IR thresholds of the QL robot's 9 states (from the core's defaults)."""
    from cfql._core import lib

    avoid = lib.cfql_robot_ql_default_params().avoid
    return int(avoid.low), int(avoid.high)


def table1_state(sensors: np.ndarray) -> np.ndarray:
    """Table 1 state ``3 * level(ir_left) + level(ir_right)`` of each robot (0..8)."""
    low, high = ql_thresholds()
    ir = np.asarray(sensors)[:, :2].astype(np.int64)
    level = (ir > low).astype(np.int64) + (ir > high)
    return 3 * level[:, 0] + level[:, 1]


# Action of the reactive table for each Table 1 state (0 left, 1 forward, 2 right): far/far
# drives on; an obstacle nearer on the left turns right, nearer on the right (or equally
# near) turns left.
_REACTIVE = np.array([1, 0, 0, 2, 0, 0, 2, 2, 0], dtype=np.int64)


class ConstantPolicy:
    """One fixed action index at every step (``spin`` = left, ``forward``)."""

    row_wise = True

    def __init__(self, name: str, action: int, actions: str = "fig8") -> None:
        self.name, self._pair = name, action_pairs(actions)[action]

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return np.broadcast_to(self._pair, (len(sensors), 2)).copy()


class RandomPolicy:
    """A uniformly random action index per robot and step, from ``rng``."""

    name = "random"
    row_wise = False

    def __init__(self, actions: str = "fig8") -> None:
        self._pairs = action_pairs(actions)

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return self._pairs[rng.integers(0, 3, size=len(sensors))]


class ReactivePolicy:
    """The hand-written table over Table 1's 9 states."""

    name = "reactive"
    row_wise = True

    def __init__(self, actions: str = "fig8") -> None:
        self._pairs = action_pairs(actions)

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return self._pairs[_REACTIVE[table1_state(sensors)]]


class BraitenbergPolicy:
    """Crossed inhibition by the IR readings, no phototaxis."""

    name = "braitenberg"
    row_wise = True

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        out = np.empty((len(sensors), 2), dtype=np.int16)
        for i, s in enumerate(np.asarray(sensors)):
            left, right, _ = braitenberg_wheels(s, phototaxis=False)
            out[i] = (left, right)
        return out


class TablePolicy:
    """A deterministic table over Table 1's 9 states: action index ``table[state]``."""

    row_wise = True

    def __init__(self, name: str, table: np.ndarray, actions: str = "fig8") -> None:
        t = np.asarray(table, dtype=np.int64)
        if t.shape != (9,) or np.any((t < 0) | (t > 2)):
            raise ValueError(f"table must be 9 action indices in 0..2 (got {table!r})")
        self.name, self.table, self._pairs = name, t, action_pairs(actions)

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return self._pairs[self.table[table1_state(sensors)]]


class WheelsPolicy:
    """One fixed wheel command ``(left, right)``, speed units, at every step."""

    row_wise = True

    def __init__(self, name: str, wheels: tuple[int, int]) -> None:
        self.name, self.wheels = name, np.asarray(wheels, dtype=np.int16).reshape(2)

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return np.broadcast_to(self.wheels, (len(sensors), 2)).copy()


#: Turn of each reflex when a reading is near: ``left``/``right`` action, or ``away``.
REFLEX_TURNS = ("left", "right", "away")


class ReflexPolicy:
    """Forward unless either IR reading is above Table 1's near threshold, then turn.

    ``turn``: ``"left"`` or ``"right"`` (always that way), or ``"away"`` from the nearer side
    (left when both read the same, as the ``reactive`` table does).
    """

    row_wise = True

    def __init__(self, turn: str, actions: str = "fig8") -> None:
        if turn not in REFLEX_TURNS:
            raise ValueError(f"turn must be one of {', '.join(REFLEX_TURNS)} (got {turn!r})")
        self.name, self.turn, self._pairs = f"reflex-{turn}", turn, action_pairs(actions)
        self.near = ql_thresholds()[1]

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        ir = np.asarray(sensors)[:, :2].astype(np.int64)
        near = (ir > self.near).any(axis=1)
        if self.turn == "away":
            turn = np.where(ir[:, 0] > ir[:, 1], 2, 0)  # Nearer on the left: turn right.
        else:
            turn = np.full(len(ir), 0 if self.turn == "left" else 2)
        return self._pairs[np.where(near, turn, 1)]


class WallFollowPolicy:
    """A bang-bang wall follower with the wall on ``side`` (``"left"`` or ``"right"``).

    Speed ``v`` (:func:`cfql.rewards.avoid_speed`), readings in ADC units. With ``s`` the
    reading on the wall's side and ``o`` the other one:

    - either reading above Table 1's near threshold: turn on the spot away from the wall side,
      ``(v, -v)`` for a wall on the left;
    - else ``s`` above the target (the midpoint of Table 1's far and near thresholds): veer
      away, the wall-side wheel at ``v`` and the other at ``v / 2``;
    - else ``s > 0`` (the wall in sight, too far): a gentle arc towards the wall side, the
      wall-side wheel at ``3 v / 4``, the other at ``v``;
    - else (no wall in range): forward ``(v, v)``. An arc here would press the body into an
      obstacle beside it, out of the sensors' sight (they look ahead at +-30 degrees): on the
      training arenas that first design scored -25 against +588 for this one.

    The wheel commands are integers of its own, not an action set's.
    """

    row_wise = True

    def __init__(self, side: str) -> None:
        if side not in ("left", "right"):
            raise ValueError(f"side must be left or right (got {side!r})")
        far, near = ql_thresholds()
        self.name, self.side, self.near, self.target = f"wall-{side}", side, near, (far + near) // 2
        v = avoid_speed()
        # Rows: spin away, veer away, arc towards, forward; columns (wall-side wheel, other).
        rows = np.array([[v, -v], [v, v // 2], [v - v // 4, v], [v, v]], dtype=np.int16)
        self._wheels = rows if side == "left" else rows[:, ::-1].copy()

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        ir = np.asarray(sensors)[:, :2].astype(np.int64)
        wall = ir[:, 0] if self.side == "left" else ir[:, 1]
        near = (ir > self.near).any(axis=1)
        row = np.where(near, 0, np.where(wall > self.target, 1, np.where(wall > 0, 2, 3)))
        return self._wheels[row]


class FuzzyTablePolicy:
    """The FQL learner's greedy output for fixed per-rule choices, vectorised over robots.

    ``choice[i]`` is rule i's action (Table 1's rule order ``3 * set(ir_left) + set(ir_right)``,
    sets far / medium / near); the output is ``round(sum_i phi_i a[choice_i])`` per wheel, with
    the learner's membership breakpoints and float32 arithmetic in the C core's order, so it
    equals ``cfql_fql_greedy`` of a q table whose rows peak at ``choice`` (the tests check it).
    """

    row_wise = True

    def __init__(self, name: str, choice: np.ndarray, actions: str = "fig8") -> None:
        c = np.asarray(choice, dtype=np.int64)
        if c.shape != (9,) or np.any((c < 0) | (c > 2)):
            raise ValueError(f"choice must be 9 action indices in 0..2 (got {choice!r})")
        params = make_learner("fql", actions=actions).params
        self.name, self.choice = name, c
        self._m = np.float32(params["mf_medium"])
        self._n = np.float32(params["mf_near"])
        self._pairs = action_pairs(actions).astype(np.float32)

    def _segment(self, ir: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower set index (0 or 1) and the upper set's degree of each reading (float32)."""
        m, n = self._m, self._n
        x = ir.astype(np.float32)
        upper = np.where(x < m, x / m, np.where(x < n, (x - m) / (n - m), np.float32(1.0)))
        return (x >= m).astype(np.int64), upper.astype(np.float32)

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        ir = np.asarray(sensors)[:, :2]
        s0, u0 = self._segment(ir[:, 0])
        s1, u1 = self._segment(ir[:, 1])
        one = np.float32(1.0)
        base = 3 * s0 + s1
        total = np.zeros((len(ir), 2), dtype=np.float32)
        # The four rules of the active cell, in the core's ascending rule order.
        for offset, phi in ((0, (one - u0) * (one - u1)), (1, (one - u0) * u1),
                            (3, u0 * (one - u1)), (4, u0 * u1)):
            a = self._pairs[self.choice[base + offset]]
            total += phi.astype(np.float32)[:, None] * a
        half = np.float32(0.5)
        rounded = np.where(total >= 0, np.trunc(total + half), np.trunc(total - half))
        return rounded.astype(np.int16)


def make_learner(agent: str, seed: int | np.random.Generator = 1, actions: str = "fig8",
                 core: Any = None, **overrides: Any) -> Any:
    """A bare C learner with the parameters of that robot's obstacle-avoidance learner.

    QL: states at the QL robot's thresholds; its action index selects a pair of ``actions``.
    FQL: the pairs of ``actions`` as its actions. CFQL: the robots' ``v``, with ``spin = 1``
    for ``fig8`` (its own signed mapping of the Fig. 9 pairs), on ``core`` (default: the
    package's build of the C core). Everything else is the learner's default.
    """
    from cfql.learners import CFQL, FQL, QL

    pairs = action_pairs(actions)
    if agent == "ql":
        low, high = ql_thresholds()
        return QL(low=low, high=high, seed=seed, **overrides)
    if agent == "fql":
        return FQL(seed=seed, actions=pairs.tolist(), **overrides)
    if agent == "cfql":
        spin = 1 if actions == "fig8" else 0
        return CFQL(seed=seed, core=core, **{"speed": avoid_speed(), "spin": spin, **overrides})
    raise ValueError(f"agent must be one of {', '.join(LEARNERS)} (got {agent!r})")


class GreedyPolicy:
    """The frozen greedy policy of a learner's obstacle-avoidance q table."""

    row_wise = True

    def __init__(self, agent: str, table: np.ndarray | None = None, name: str | None = None,
                 actions: str = "fig8", core: Any = None) -> None:
        self.agent, self.name = agent, name or agent
        self._learner = make_learner(agent, actions=actions, core=core)
        if table is not None:
            self._learner.q = np.asarray(table)
        self._pairs = action_pairs(actions)
        # The greedy action is a pure function of the two IR readings once the table is fixed,
        # and a batch meets few distinct pairs: each is asked of the learner once.
        self._memo: dict[tuple[int, int], tuple[int, int]] = {}

    def _greedy(self, a: int, b: int) -> tuple[int, int]:
        w = self._learner.greedy(a, b)
        pair = self._pairs[w] if self.agent == "ql" else w
        self._memo[a, b] = out = (int(pair[0]), int(pair[1]))
        return out

    def act(self, sensors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        memo, miss = self._memo, self._greedy
        rows = [memo.get((a, b)) or miss(a, b)
                for a, b in np.asarray(sensors)[:, :2].tolist()]
        return np.array(rows, dtype=np.int16).reshape(len(rows), 2)


def baseline(name: str, actions: str = "fig8") -> BatchPolicy:
    """The baseline policy called ``name`` (one of :data:`ALL_BASELINES`) over ``actions``.

    ``best-constant`` and ``best-table`` run (or load from the cache) their search on the
    benchmark's training arenas (:func:`cfql.benchmark.best_table.comparator`).
    """
    if name not in ALL_BASELINES:
        raise ValueError(f"baseline must be one of {', '.join(ALL_BASELINES)} (got {name!r})")
    if name.startswith("reflex-"):
        return ReflexPolicy(name.removeprefix("reflex-"), actions)
    if name in ("wall-left", "wall-right"):
        return WallFollowPolicy(name.removeprefix("wall-"))
    if name == "fuzzy-onehot":
        return FuzzyTablePolicy(name, _REACTIVE, actions)
    if name in ("best-constant", "best-table"):
        from cfql.benchmark.best_table import comparator

        return comparator(name, actions)
    if name == "spin":
        return ConstantPolicy("spin", 0, actions)
    if name == "forward":
        return ConstantPolicy("forward", 1, actions)
    if name == "random":
        return RandomPolicy(actions)
    if name == "reactive":
        return ReactivePolicy(actions)
    if name == "braitenberg":
        return BraitenbergPolicy()
    raise AssertionError(name)  # Unreachable: every name of ALL_BASELINES is handled above.
