"""Python bindings of the C99 subsumption controller (``core/include/cfql/robot.h``).

The robot *is* firmware: behaviours (wander, obstacle avoidance, search target, stop), the
subsumption arbiter and the online learners run in C, exactly the code that is cross-compiled
for an 8-bit MCU. This module only allocates the robot structs, fills their parameters and moves
NumPy arrays in and out.

Three robot builds (paper, Sections 3-4):

=========  =============================  ===================================
agent      obstacle avoidance (OA)        search target
=========  =============================  ===================================
``ql``     tabular Q-learning, float      tabular Q-learning, float
``fql``    Fuzzy Q-learning, float        tabular Q-learning, float
``cfql``   Compact FQL, integers only     compact integer Q-learning
=========  =============================  ===================================

Modes: ``"navigate"`` (full subsumption: obstacle sensed -> avoid; else light very near -> stop;
else light sensed -> seek; else wander), ``"avoid"`` (OA drives and learns at every step, the
paper's OA experiments) and ``"seek"`` (the search target drives and learns at every step).

Units: sensors are raw ADC integers ``[ir_left, ir_right, light_left, light_right]`` (IR rises as
an obstacle gets closer, light rises towards the light); wheels are speed units (1 unit =
0.1 rad/s of wheel angular speed, ``|speed| <= 100``), ``[left, right]``.

Rewards of step ``t`` are computed from the sensors of step ``t``: they are the rewards of the
action taken at step ``t - 1`` (the learners apply eq. (1) with them before acting again).

Randomness: every robot has three seeded generators in C (wander turns, OA exploration, seek
exploration; xorshift32 in the QL and FQL robots, xorshift16 for the CFQL robot's
learners), seeded from one ``seed`` per robot through
``numpy.random.SeedSequence`` (or drawn from an injected ``numpy.random.Generator``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cfql.rules import ACTIONS as _ACTIONS
from cfql.rules import BEHAVIOURS, LEARNED_AVOID, LEARNED_SEEK, MODES
from cfql.rules import STATES as _STATES

__all__ = ["AGENTS", "BEHAVIOURS", "LEARNED_AVOID", "LEARNED_SEEK", "MODES", "Robot",
           "RobotBatch", "StepResult", "component_seeds"]

#: Agent names, in the order of the paper.
AGENTS: tuple[str, ...] = ("ql", "fql", "cfql")


@dataclass(frozen=True)
class _Build:
    """Static description of one robot build."""

    prefix: str  # C name prefix, e.g. "cfql_robot_ql".
    q_dtype: type  # dtype of both q tables.


_BUILDS: dict[str, _Build] = {
    "ql": _Build("cfql_robot_ql", np.float32),
    "fql": _Build("cfql_robot_fql", np.float32),
    "cfql": _Build("cfql_robot_cfql", np.uint16),
}

#: Robot-level parameter names (fields of ``cfql_robot_*_params_t``).
_TOP_FIELDS = ("avoid_level", "seek_prior", "seek_actions", "avoid_actions")
#: Search-target encoding parameters, keyword -> field of ``seek_enc``.
_SEEK_ENC = {
    "seek_level": "level",
    "seek_bright_low": "bright_low",
    "seek_bright_high": "bright_high",
    "seek_diff_band": "diff_band",
}
_WANDER = ("speed", "turn_speed", "turn_shift", "turn_bits", "seed", "stuck_steps", "stuck_band",
           "unstick_steps")
#: Escape reflex of the avoid layer, keyword ``escape_<field>`` (cfql/behaviours.h).
_ESCAPE = ("level", "patience", "steps", "speed")
#: Explore layer (the wall follower), keyword ``explore_<field>`` (cfql/behaviours.h);
#: ``explore_follow_steps=0`` turns it off.
_EXPLORE = ("level", "speed", "turn", "lost_steps", "follow_steps", "cool_steps")


def _core() -> tuple[Any, Any]:
    """The compiled core (``cfql._core``): its ``ffi`` and ``lib``."""
    from cfql._core import ffi, lib

    return ffi, lib


def _check_agent(agent: str) -> _Build:
    if agent not in _BUILDS:
        raise ValueError(f"agent must be one of {', '.join(AGENTS)} (got {agent!r})")
    return _BUILDS[agent]


def _check_mode(mode: str) -> int:
    if mode not in MODES:
        raise ValueError(f"mode must be one of {', '.join(MODES)} (got {mode!r})")
    return MODES[mode]


def component_seeds(seed: int | np.random.Generator) -> tuple[int, int, int]:
    """The (wander, avoid, seek) PRNG seeds of one robot.

    Args:
        seed: A non-negative integer (expanded with ``numpy.random.SeedSequence``) or a
            ``numpy.random.Generator`` (three 32-bit draws).

    Returns:
        Three 32-bit seeds for the C xorshift generators.
    """
    if isinstance(seed, np.random.Generator):
        vals = seed.integers(0, 2**32, size=3, dtype=np.uint64)
    else:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer (got {seed!r})")
        vals = np.random.SeedSequence(int(seed)).generate_state(3, dtype=np.uint32)
    return int(vals[0]), int(vals[1]), int(vals[2])


def _set_field(obj: Any, field: str, value: Any, key: str) -> None:
    """Assign one C struct field, turning cffi conversion errors into ValueError."""
    try:
        setattr(obj, field, value)
    except AttributeError:
        raise TypeError(f"unknown controller parameter {key!r}") from None
    except (OverflowError, TypeError) as exc:
        raise ValueError(f"controller parameter {key} = {value!r} is invalid: {exc}") from None


def _make_params(
    agent: str, mode: str, seed: int | np.random.Generator, learning: bool,
    overrides: dict[str, Any],
) -> Any:
    """A filled ``cfql_robot_<agent>_params_t`` (owned cffi object)."""
    ffi, lib = _core()
    build = _check_agent(agent)
    p = ffi.new(f"{build.prefix}_params_t *")
    p[0] = getattr(lib, f"{build.prefix}_default_params")()
    p.mode = _check_mode(mode)
    p.learning = 1 if learning else 0
    getattr(lib, f"{build.prefix}_set_seeds")(p, *component_seeds(seed))

    def learner(which: str) -> Any:
        # The learner parameter blocks are typed struct fields (declared from the headers).
        return getattr(p, which)

    for key, value in overrides.items():
        if key in _TOP_FIELDS:
            if key == "avoid_actions" and agent != "ql":
                # FQL's actions are a learner parameter (avoid_actions below); CFQL's are fixed.
                if agent == "cfql":
                    raise ValueError("the cfql robot's avoid actions are fixed (Fig. 9)")
                _set_field(learner("avoid"), "actions", value, key)
                continue
            _set_field(p, key, value, key)
        elif key in _SEEK_ENC:
            _set_field(p.seek_enc, _SEEK_ENC[key], value, key)
        elif key.startswith("wander_") and key[7:] in _WANDER:
            _set_field(p.wander, key[7:], value, key)
        elif key.startswith("escape_") and key[7:] in _ESCAPE:
            _set_field(p.escape, key[7:], value, key)
        elif key.startswith("explore_") and key[8:] in _EXPLORE:
            _set_field(p.explore, key[8:], value, key)
        elif key.startswith("avoid_"):
            _set_field(learner("avoid"), key[6:], value, key)
        elif key.startswith("seek_"):
            _set_field(learner("seek"), key[5:], value, key)
        else:
            raise TypeError(f"unknown controller parameter {key!r}")
    return p


@dataclass(frozen=True)
class StepResult:
    """What one control step of one robot produced.

    Attributes:
        wheels: ``(left, right)`` wheel command, speed units (0.1 rad/s).
        behaviour: Index of the winning behaviour (see :data:`BEHAVIOURS`).
        reward_avoid: OA reward on the agent's own scale (QL/FQL ``-1/0/+1``, CFQL ``0/1/2``).
        reward_avoid_paper: OA reward on the QL/FQL scale ``-1/0/+1``.
        reward_seek: Search-target reward, own scale (QL ``-2/-1/+2``, compact ``0/1/4``).
        reward_seek_paper: Search-target reward on the QL scale ``-2/-1/+2``.
        learned: :data:`LEARNED_AVOID` / :data:`LEARNED_SEEK` bits of the updates applied.
    """

    wheels: tuple[int, int]
    behaviour: int
    reward_avoid: int
    reward_avoid_paper: int
    reward_seek: int
    reward_seek_paper: int
    learned: int

    @property
    def behaviour_name(self) -> str:
        """``"wander"``, ``"seek"``, ``"stop"`` or ``"avoid"``."""
        return BEHAVIOURS[self.behaviour]


class RobotBatch:
    """N independent controllers of one build in one C array, stepped with one call per step.

    Args:
        agent: ``"ql"``, ``"fql"`` or ``"cfql"``.
        n: Number of robots (>= 1).
        seeds: One seed per robot (non-negative ints), or a ``numpy.random.Generator`` from
            which every robot's three PRNG seeds are drawn.
        mode: ``"navigate"``, ``"avoid"`` or ``"seek"``.
        learning: ``False`` freezes the learners (greedy actions, no updates).
        **overrides: Parameter overrides applied to every robot: ``avoid_level``,
            ``seek_prior``, ``seek_actions`` (3 x (left, right)), ``avoid_actions`` (ql, fql),
            ``seek_level``, ``seek_bright_low``,
            ``seek_bright_high``, ``seek_diff_band``, ``wander_<field>``, ``escape_<field>``
            (``level``, ``patience``, ``steps``, ``speed``), ``explore_<field>`` (``level``,
            ``speed``, ``turn``, ``lost_steps``, ``follow_steps``, ``cool_steps``; the
            wall follower, ``explore_follow_steps=0`` turns it off), and learner parameter
            fields as ``avoid_<field>`` / ``seek_<field>`` (e.g. ``avoid_epsilon=0.1``,
            ``seek_alpha_shift=3``). Defaults and their sources are in docs/controller.md.

    Raises:
        ValueError: Unknown agent or mode, bad seeds, parameters rejected by the C init.
        TypeError: An unknown parameter name.
    """

    def __init__(self, agent: str, n: int, seeds: Sequence[int] | np.random.Generator,
                 mode: str = "navigate", learning: bool = True, **overrides: Any) -> None:
        ffi, lib = _core()
        self.agent, self.mode, self._build = agent, mode, _check_agent(agent)
        _check_mode(mode)
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n must be an integer >= 1 (got {n!r})")
        self.n = int(n)
        if isinstance(seeds, np.random.Generator):
            seed_list: list[int | np.random.Generator] = [seeds] * self.n
        else:
            seed_list = list(seeds)
            if len(seed_list) != self.n:
                raise ValueError(f"seeds must have n = {self.n} entries (got {len(seed_list)})")
        self._ffi, self._lib = ffi, lib
        prefix = self._build.prefix
        self._robots = ffi.new(f"{prefix}_t[]", self.n)
        init = getattr(lib, f"{prefix}_init")
        for i, s in enumerate(seed_list):
            p = _make_params(agent, mode, s, learning, overrides)
            rc = init(ffi.addressof(self._robots, i), p)
            if rc != 0:
                raise ValueError(
                    f"controller parameters rejected by {prefix}_init (code {rc}): {overrides}"
                )
        self._step = getattr(lib, f"{prefix}_step_batch")
        size = ffi.sizeof(f"{prefix}_t")
        self._raw = np.frombuffer(ffi.buffer(self._robots), dtype=np.uint8).reshape(self.n, size)
        self._offsets = {
            f: ffi.offsetof(f"{prefix}_t", f)
            for f in ("last_behaviour", "last_learned", "last_reward_avoid",
                      "last_reward_avoid_paper", "last_reward_seek", "last_reward_seek_paper")
        }

    # -- stepping ---------------------------------------------------------------------------

    def step(self, sensors: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One control step of every robot.

        Args:
            sensors: ``(n, 4)`` integer array ``[ir_left, ir_right, light_left, light_right]``
                with values in 0..65535 (ADC units).

        Returns:
            ``(wheels, behaviours, rewards)``: ``(n, 2)`` int16 wheel commands (speed units),
            ``(n,)`` uint8 behaviour indices (:data:`BEHAVIOURS`), and ``(n,)`` int8 rewards on
            the paper scale of the behaviour the mode trains: the search-target reward
            (``-2/-1/+2``) in ``"seek"`` mode, otherwise the OA reward (``-1/0/+1``), computed
            from these sensors (i.e. the reward of the previous step's action).
        """
        s = np.asarray(sensors)
        if s.shape != (self.n, 4):
            raise ValueError(f"sensors must have shape ({self.n}, 4) (got {s.shape})")
        if s.dtype != np.uint16:
            if not np.issubdtype(s.dtype, np.integer):
                raise ValueError(f"sensors must be integers (got dtype {s.dtype})")
            if s.size and (s.min() < 0 or s.max() > 65535):
                raise ValueError("sensors must be in 0..65535")
        s = np.ascontiguousarray(s, dtype=np.uint16)
        wheels = np.empty((self.n, 2), dtype=np.int16)
        behaviours = np.empty(self.n, dtype=np.uint8)
        rewards = np.empty(self.n, dtype=np.int8)
        ffi = self._ffi
        self._step(
            self._robots, self.n,
            ffi.from_buffer("uint16_t[]", s),
            ffi.from_buffer("int16_t[]", wheels, require_writable=True),
            ffi.from_buffer("uint8_t[]", behaviours, require_writable=True),
            ffi.from_buffer("int8_t[]", rewards, require_writable=True),
        )
        return wheels, behaviours, rewards

    def _field(self, name: str, dtype: type) -> np.ndarray:
        off = self._offsets[name]
        return self._raw[:, off].view(dtype).copy()

    def last_info(self) -> dict[str, np.ndarray]:
        """Per-robot details of the last step, each an ``(n,)`` array.

        Keys: ``behaviour``, ``learned`` (uint8), ``reward_avoid``, ``reward_avoid_paper``,
        ``reward_seek``, ``reward_seek_paper`` (int8; own scale and paper scale, see
        :class:`StepResult`).
        """
        return {
            "behaviour": self._field("last_behaviour", np.uint8),
            "learned": self._field("last_learned", np.uint8),
            "reward_avoid": self._field("last_reward_avoid", np.int8),
            "reward_avoid_paper": self._field("last_reward_avoid_paper", np.int8),
            "reward_seek": self._field("last_reward_seek", np.int8),
            "reward_seek_paper": self._field("last_reward_seek_paper", np.int8),
        }

    # -- learning flag ----------------------------------------------------------------------

    @property
    def learning(self) -> bool:
        """Whether the robots learn online (``False``: greedy, frozen tables)."""
        return bool(self._robots[0].p.learning)

    @learning.setter
    def learning(self, value: bool) -> None:
        for i in range(self.n):
            self._robots[i].p.learning = 1 if value else 0

    @property
    def steps(self) -> np.ndarray:
        """``(n,)`` number of steps each robot has taken."""
        return np.array([self._robots[i].steps for i in range(self.n)], dtype=np.int64)

    # -- q tables ---------------------------------------------------------------------------

    @property
    def q_dtype(self) -> type:
        """dtype of the q tables: float32 (ql, fql) or uint16 fixed point (cfql)."""
        return self._build.q_dtype

    def _q_view(self, which: str, i: int) -> np.ndarray:
        if which not in ("avoid", "seek"):
            raise ValueError(f"which must be 'avoid' or 'seek' (got {which!r})")
        if not 0 <= i < self.n:
            raise IndexError(f"robot index {i} out of range 0..{self.n - 1}")
        buf = self._ffi.buffer(getattr(self._robots[i], which).q)
        return np.frombuffer(buf, dtype=self._build.q_dtype).reshape(_STATES, _ACTIONS)

    def get_q(self, which: str, i: int = 0) -> np.ndarray:
        """A copy of robot ``i``'s q table of the ``"avoid"`` or ``"seek"`` learner, ``(9, 3)``.

        Rows are the 9 rules (FQL/CFQL) or states (QL) in Table 1 order, columns the actions
        turn left, forward, turn right.
        """
        return self._q_view(which, i).copy()

    def get_q_all(self, which: str) -> np.ndarray:
        """``(n, 9, 3)`` copy of every robot's q table of one learner."""
        return np.stack([self._q_view(which, i) for i in range(self.n)])

    def set_q(self, which: str, table: np.ndarray, i: int | None = None) -> None:
        """Overwrite a q table (robot ``i``, or every robot when ``i`` is None).

        Args:
            which: ``"avoid"`` or ``"seek"``.
            table: ``(9, 3)`` array; finite floats for ql/fql, integers 0..65535 for cfql.
        """
        t = np.asarray(table)
        if t.shape != (_STATES, _ACTIONS):
            raise ValueError(f"q table must have shape (9, 3) (got {t.shape})")
        if self._build.q_dtype is np.uint16:
            if not np.issubdtype(t.dtype, np.integer):
                if not (np.issubdtype(t.dtype, np.floating) and np.all(t == np.round(t))):
                    raise ValueError("cfql q tables hold integers 0..65535")
            if t.size and (t.min() < 0 or t.max() > 65535):
                raise ValueError("cfql q tables hold integers 0..65535")
        elif not np.all(np.isfinite(t.astype(np.float64))):
            raise ValueError("q tables must be finite")
        t = t.astype(self._build.q_dtype)
        for k in range(self.n) if i is None else [i]:
            self._q_view(which, k)[...] = t


class Robot:
    """One controller; a :class:`RobotBatch` of one robot with a per-step result object.

    Args:
        agent: ``"ql"``, ``"fql"`` or ``"cfql"``.
        mode: ``"navigate"``, ``"avoid"`` or ``"seek"``.
        seed: Non-negative integer or ``numpy.random.Generator`` (see :func:`component_seeds`).
        learning: ``False`` freezes the learners.
        **overrides: As for :class:`RobotBatch`.
    """

    def __init__(self, agent: str, mode: str = "navigate", seed: int | np.random.Generator = 0,
                 learning: bool = True, **overrides: Any) -> None:
        self._batch = RobotBatch(agent, 1, [seed] if not isinstance(seed, np.random.Generator)
                                 else seed, mode=mode, learning=learning, **overrides)
        self.agent, self.mode = agent, mode

    def step(self, sensors: Sequence[int] | np.ndarray) -> StepResult:
        """One control step from ``[ir_left, ir_right, light_left, light_right]`` (ADC units)."""
        s = np.asarray(sensors)
        if s.shape != (4,):
            raise ValueError(f"sensors must have 4 values (got shape {s.shape})")
        wheels, _, _ = self._batch.step(s.reshape(1, 4))
        info = self._batch.last_info()
        return StepResult(
            wheels=(int(wheels[0, 0]), int(wheels[0, 1])),
            behaviour=int(info["behaviour"][0]),
            reward_avoid=int(info["reward_avoid"][0]),
            reward_avoid_paper=int(info["reward_avoid_paper"][0]),
            reward_seek=int(info["reward_seek"][0]),
            reward_seek_paper=int(info["reward_seek_paper"][0]),
            learned=int(info["learned"][0]),
        )

    @property
    def learning(self) -> bool:
        """Whether the robot learns online."""
        return self._batch.learning

    @learning.setter
    def learning(self, value: bool) -> None:
        self._batch.learning = value

    @property
    def steps(self) -> int:
        """Steps taken so far."""
        return int(self._batch.steps[0])

    @property
    def q_dtype(self) -> type:
        """float32 (ql, fql) or uint16 (cfql)."""
        return self._batch.q_dtype

    def get_q(self, which: str) -> np.ndarray:
        """Copy of the ``"avoid"`` or ``"seek"`` q table, ``(9, 3)``."""
        return self._batch.get_q(which, 0)

    def set_q(self, which: str, table: np.ndarray) -> None:
        """Overwrite the ``"avoid"`` or ``"seek"`` q table (see :meth:`RobotBatch.set_q`)."""
        self._batch.set_q(which, table, 0)
