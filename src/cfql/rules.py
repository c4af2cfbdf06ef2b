"""The controller's rules as the compiled core defines them: constants, enums, rewards, goal.

Every number here is read from the C core (``cfql._core``, built from ``core/include/cfql/*.h``
with the build's compile-time options), never typed again in Python: a core built with
``CFQL_CORE_DEFINES="CFQL_IR_FAR_THRESHOLD=60"`` gives :data:`IR_FAR_THRESHOLD` = 60 and
rewards that switch at 60. Code that needs a threshold, a behaviour name or a reward imports it
from here.

Rewards (Wicaksono et al., Section 4) are vectorised over the last axis of a sensor array laid
out as the controller reads it, ``[ir_left, ir_right, light_left, light_right]`` (ADC units).
Each design is written once, on one primitive (:func:`count_at_most`, the core's own), as
scikit-fuzzy builds ``trapmf`` on ``trimf``:

======================  ===================  =====================================
function                scale                 C function (``cfql/rewards.h``)
======================  ===================  =====================================
:func:`reward_avoid`          ``+1 / 0 / -1``     ``cfql_reward_avoid``
:func:`reward_avoid_compact`  ``2 / 1 / 0``       ``cfql_reward_avoid_compact``
:func:`reward_seek`           ``+2 / -1 / -2``    ``cfql_reward_seek``
:func:`reward_seek_compact`   ``4 / 1 / 0``       ``cfql_reward_seek_compact``
======================  ===================  =====================================

:func:`at_goal` is the success test of a navigation run: the robot's centre within the arena's
goal radius of the light (a run succeeds when the stop behaviour is active there,
:func:`reached`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cfql import _core

if TYPE_CHECKING:
    from cfql.sim.arena import Arena

_lib = _core.lib

# -- sizes ----------------------------------------------------------------------------------

#: Fuzzy rules of the FQL / CFQL learners (Table 1: 3 x 3 sets).
RULES: int = int(_lib.CFQL_RULES)
#: Discrete states of the tabular learners.
STATES: int = int(_lib.CFQL_STATES)
#: Candidate actions per rule or state (turn left, forward, turn right).
ACTIONS: int = int(_lib.CFQL_ACTIONS)
#: Largest wheel-speed command magnitude, speed units (0.1 rad/s).
SPEED_LIMIT: int = int(_lib.CFQL_SPEED_LIMIT)
#: Fixed point of the compact learners: reward 1 = ``2**Q_SHIFT``.
Q_SHIFT: int = int(_lib.CFQL_Q_SHIFT)

# -- thresholds (ADC units) -----------------------------------------------------------------

#: An IR value <= this is "far" from obstacles (paper Section 4.2).
IR_FAR_THRESHOLD: int = int(_lib.CFQL_IR_FAR_THRESHOLD)
#: A light value > this is "near" the target (paper Section 4.2).
LIGHT_NEAR_THRESHOLD: int = int(_lib.CFQL_LIGHT_NEAR_THRESHOLD)
#: Default activation of obstacle avoidance: either IR value above it.
AVOID_LEVEL_DEFAULT: int = int(_lib.CFQL_AVOID_LEVEL_DEFAULT)
#: Default activation of the search target: either light value above it.
SEEK_LEVEL_DEFAULT: int = int(_lib.CFQL_SEEK_LEVEL_DEFAULT)

# -- enums ----------------------------------------------------------------------------------

#: Behaviour names indexed by the C ``cfql_behaviour_t`` values, lowest priority first.
BEHAVIOURS: tuple[str, ...] = tuple(
    name for _, name in sorted(
        (int(getattr(_lib, f"CFQL_BEHAVIOUR_{name.upper()}")), name)
        for name in ("wander", "seek", "stop", "avoid")
    )
)
#: Behaviour name -> C ``cfql_behaviour_t`` value.
BEHAVIOUR_INDEX: dict[str, int] = {name: i for i, name in enumerate(BEHAVIOURS)}
#: Mode name -> C ``cfql_mode_t`` value.
MODES: dict[str, int] = {
    name: int(getattr(_lib, f"CFQL_MODE_{name.upper()}")) for name in ("navigate", "avoid", "seek")
}
#: Action name -> C ``cfql_action_t`` value.
ACTION_INDEX: dict[str, int] = {
    name: int(getattr(_lib, f"CFQL_ACTION_{name.upper()}")) for name in ("left", "forward", "right")
}
#: Bits of a robot's ``last_learned``: which learner applied an update in a step.
LEARNED_AVOID: int = int(_lib.CFQL_LEARNED_AVOID)
LEARNED_SEEK: int = int(_lib.CFQL_LEARNED_SEEK)
#: Messages of the C status codes (``cfql_status_t``, negative on error).
STATUS: dict[int, str] = {
    int(_lib.CFQL_OK): "ok",
    int(_lib.CFQL_ERR_NULL): "a required pointer was NULL",
    int(_lib.CFQL_ERR_PARAM): "a parameter is outside its documented range",
    int(_lib.CFQL_ERR_RANGE): "an index is out of range",
}

# -- rewards --------------------------------------------------------------------------------


def _pair(sensors: np.ndarray | list, first: int) -> tuple[np.ndarray, np.ndarray]:
    s = np.asarray(sensors)
    if s.ndim < 1 or s.shape[-1] < first + 2:
        raise ValueError(f"sensors need columns {first} and {first + 1} (got shape {s.shape})")
    return s[..., first].astype(np.int64), s[..., first + 1].astype(np.int64)


def count_at_most(a: np.ndarray, b: np.ndarray, threshold: int) -> np.ndarray:
    """How many of the two values are ``<= threshold`` (0, 1 or 2), element-wise, int64."""
    return (np.asarray(a) <= threshold).astype(np.int64) + (np.asarray(b) <= threshold)


def reward_avoid_compact(sensors: np.ndarray | list) -> np.ndarray:
    """CFQL obstacle-avoidance reward: 2 both IR far, 1 one, 0 none (the QL design + 1).

    Args:
        sensors: ``(..., >= 2)`` array whose last axis starts ``ir_left, ir_right``.

    Returns:
        int64 array of shape ``sensors.shape[:-1]``.
    """
    return count_at_most(*_pair(sensors, 0), IR_FAR_THRESHOLD)


def reward_avoid(sensors: np.ndarray | list) -> np.ndarray:
    """QL / FQL obstacle-avoidance reward: +1 both IR far, 0 one, -1 none (int64 array)."""
    return reward_avoid_compact(sensors) - 1


def reward_seek(sensors: np.ndarray | list) -> np.ndarray:
    """QL search-target reward: -2 both light dark, -1 one, +2 both near (int64 array).

    Args:
        sensors: ``(..., 4)`` array ``[ir_left, ir_right, light_left, light_right]``.
    """
    dark = count_at_most(*_pair(sensors, 2), LIGHT_NEAR_THRESHOLD)
    return np.where(dark == 2, -2, np.where(dark == 1, -1, 2)).astype(np.int64)


def reward_seek_compact(sensors: np.ndarray | list) -> np.ndarray:
    """Compact search-target reward: 0 / 1 / 4 (the QL design + 2, int64 array)."""
    return reward_seek(sensors) + 2


#: Reward function of each design, by name.
REWARDS = {
    "avoid": reward_avoid,
    "avoid_compact": reward_avoid_compact,
    "seek": reward_seek,
    "seek_compact": reward_seek_compact,
}


def light_near(sensors: np.ndarray | list) -> np.ndarray:
    """The stop behaviour's activation: both light values ``> LIGHT_NEAR_THRESHOLD`` (bool)."""
    return count_at_most(*_pair(sensors, 2), LIGHT_NEAR_THRESHOLD) == 0


# -- goal -----------------------------------------------------------------------------------


def at_goal(arena: Arena, poses: np.ndarray | list) -> np.ndarray:
    """Whether each robot's centre lies within ``arena.goal_radius_m`` of the light.

    Args:
        arena: The arena (light position and goal radius, metres).
        poses: ``(..., >= 2)`` array whose last axis starts ``x_m, y_m`` (a heading may follow).

    Returns:
        bool array of shape ``poses.shape[:-1]`` (a 0-d array for one pose).
    """
    p = np.asarray(poses, dtype=np.float64)
    lx, ly = arena.light_position_m
    return (p[..., 0] - lx) ** 2 + (p[..., 1] - ly) ** 2 <= arena.goal_radius_m**2


def reached(arena: Arena, poses: np.ndarray | list, behaviours: np.ndarray | list) -> np.ndarray:
    """A navigation run's success test: the stop behaviour active :func:`at_goal` (bool)."""
    return (np.asarray(behaviours) == BEHAVIOUR_INDEX["stop"]) & at_goal(arena, poses)
