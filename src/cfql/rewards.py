"""Rewards of the obstacle-avoidance benchmark, vectorised over robots.

The paper's reward (``paper_reward``: +1 when both IR readings are far, 0 when one is, -1 when
neither is) is maximised by a robot that pivots on the spot in free space: it never meets an
obstacle, so it never loses a point. It cannot tell avoidance from avoiding the question.

The ``progress`` reward is this project's extension. It asks for what obstacle avoidance is for,
moving on without hitting things:

- ``f`` is the body's displacement in one control step projected on its heading at the start of
  the step, divided by the distance the forward action covers in one step (``v R dt``). The
  forward action earns ``f ~ 1``, each of Fig. 9's pivots ``(0, v)`` / ``(v, 0)`` ``f ~ 0.5``
  (one wheel turns, the body moves at v/2), turning on the spot ``0``, reversing ``< 0``.
- ``f`` is quantised to halves, ``level = clip(floor(2 f + 1/2) + 2, 0, 4)``, and a refused move
  (a collision: the body would have entered a wall or obstacle) is level 0 however far it got.
- The reward is ``level / 2 - 1`` in ``{-1, -1/2, 0, 1/2, 1}`` for QL and FQL, and the level
  itself, ``{0, 1, 2, 3, 4}``, for CFQL, whose rewards must be non-negative integers. The two
  are affine images (``level = 2 r + 2``), so every learner sees the same information, and the
  benchmark reports every score on the QL/FQL scale.

Why it discriminates: a constant pivot earns 1/2 per step (half the ceiling), driving forward
earns 1 until the first wall and then -1 per step pressed against it, a uniformly random choice
of the three actions falls in between; only a policy that drives forward in free space and turns
away before contact approaches 1 per step. The quantisation to halves keeps slip noise (+-10 %)
from turning into reward noise: the forward action always scores level 4, a pivot level 3.
"""

from __future__ import annotations

import numpy as np

#: Reward names accepted by ``cfql learn --reward``.
REWARDS = ("paper", "progress")


def paper_reward(sensors: np.ndarray) -> np.ndarray:
    """The paper's obstacle-avoidance reward of each robot, ``(n,)`` in ``{-1, 0, 1}``
    (:func:`cfql.rules.reward_avoid`).

    Args:
        sensors: ``(n, 4)`` readings ``[ir_left, ir_right, light_left, light_right]`` seen
            after the action (the reward of the action that led there).
    """
    from cfql import rules

    return rules.reward_avoid(sensors)


def fig9_actions() -> np.ndarray:
    """``(3, 2)`` int16 wheel pairs of the actions left, forward, right (from the core).

    Fig. 9's ``(0, v)``, ``(v, v)``, ``(v, 0)`` at the speed ``v`` all three robots' obstacle
    avoidance uses; the QL robot's default actions are exactly these.
    """
    from cfql._core import lib

    pairs = lib.cfql_robot_ql_default_params().avoid_actions
    return np.array([[pairs[k][0], pairs[k][1]] for k in range(3)], dtype=np.int16)


def avoid_speed() -> int:
    """``v`` of the obstacle-avoidance actions, speed units (the forward pair's wheels)."""
    return int(fig9_actions()[1, 0])


#: Action sets of the benchmark: Fig. 8's turns on the spot (the paper's FQL actions; CFQL
#: reaches them with its ``spin`` option) and Fig. 9's forward pivots (the robots' actions).
ACTION_SETS = ("fig8", "fig9")


def action_pairs(actions: str) -> np.ndarray:
    """``(3, 2)`` int16 wheel pairs of left, forward, right in the action set ``actions``.

    ``fig9``: ``(0, v)``, ``(v, v)``, ``(v, 0)``; ``fig8``: ``(-v, v)``, ``(v, v)``, ``(v, -v)``,
    which is CFQL's ``spin`` mapping ``w' = 2 w - v`` of the Fig. 9 pairs.
    """
    pairs = fig9_actions()
    if actions == "fig9":
        return pairs
    if actions == "fig8":
        return (2 * pairs.astype(np.int32) - avoid_speed()).astype(np.int16)
    raise ValueError(f"actions must be one of {', '.join(ACTION_SETS)} (got {actions!r})")


def forward_step_m(params, speed: int | None = None) -> float:
    """Distance the forward action ``(v, v)`` covers in one control step without slip, metres;
    ``v`` is ``speed`` (speed units), by default the robots' :func:`avoid_speed`."""
    v = avoid_speed() if speed is None else speed
    return float(v * params.speed_unit_rad_s * params.wheel_radius_m * params.dt_s)


def progress_level(before: np.ndarray, after: np.ndarray, collided: np.ndarray,
                   step_m: float) -> np.ndarray:
    """The progress level ``0..4`` of one control step of each robot, ``(n,)`` uint8.

    Args:
        before: ``(n, 3)`` poses ``[x_m, y_m, heading_rad]`` at the start of the step.
        after: ``(n, 3)`` poses at its end.
        collided: ``(n,)`` bool, the move was refused (``World.step``'s result).
        step_m: The forward action's distance per step (:func:`forward_step_m`), metres.
    """
    b, a = np.asarray(before, dtype=np.float64), np.asarray(after, dtype=np.float64)
    along = (a[:, 0] - b[:, 0]) * np.cos(b[:, 2]) + (a[:, 1] - b[:, 1]) * np.sin(b[:, 2])
    # np.minimum / np.maximum: the same values as np.clip at a fraction of its call overhead
    # (this runs once per control step of every evaluation).
    level = np.minimum(np.maximum(np.floor(2.0 * along / step_m + 0.5) + 2.0, 0.0),
                       4.0).astype(np.uint8)
    level[np.asarray(collided, dtype=bool)] = 0
    return level


def progress_reward(level: np.ndarray) -> np.ndarray:
    """The progress reward on the QL/FQL scale, ``level / 2 - 1`` (float64)."""
    return np.asarray(level, dtype=np.float64) / 2.0 - 1.0
