"""Obstacle avoidance and navigation as Gymnasium environments.

Both wrap a one-robot :class:`cfql.sim.World`: the observation is the robot's
four raw sensor readings, the action one of the paper's three actions (turn
left, forward, turn right; Figs. 8 and 9), and one step is one control step
of ``params.dt_s`` = 32 ms (one "iteration" of the paper).
"""

from __future__ import annotations

import io
import math
import numbers
import os
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from cfql.errors import InputError
from cfql.sim import SimParams, World, load_arena, resolve_arena
from cfql.sim.render import render_png

#: The paper's thresholds (DESIGN.md §2): IR <= 100 is "far", light > 300 is "near".
IR_FAR = 100
LIGHT_NEAR = 300


def avoid_reward(obs: np.ndarray) -> float:
    """The paper's QL obstacle-avoidance reward: +1 both IR <= 100, 0 one, -1 none."""
    far = int(obs[0] <= IR_FAR) + int(obs[1] <= IR_FAR)
    return float(far - 1)


def seek_reward(obs: np.ndarray) -> float:
    """The paper's QL search-target reward: +2 both light > 300, -1 one, -2 none."""
    near = int(obs[2] > LIGHT_NEAR) + int(obs[3] > LIGHT_NEAR)
    return (-2.0, -1.0, 2.0)[near]


def _whole(name: str, value: Any, lo: int, hi: int) -> int:
    """``value`` as an int in lo..hi; a bool, float or string is refused, never rounded."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(f"{name} must be an integer in {lo}..{hi} (got {value!r})")
    if not lo <= int(value) <= hi:
        raise InputError(f"{name} must be in {lo}..{hi} (got {value!r})")
    return int(value)


class _RobotEnv(gym.Env):
    """Shared machinery of the cfql environments (see the subclasses' docstrings)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 31}

    def __init__(self, arena: str | os.PathLike[str] = "reference",
                 params: SimParams | None = None, forward_speed: int = 50,
                 turn_speed: int = 30, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array' (got {render_mode!r})")
        if params is not None and not isinstance(params, SimParams):
            raise InputError(f"params must be a cfql.sim.SimParams (got {type(params).__name__})")
        self.arena_path = str(resolve_arena(arena))
        self.arena = load_arena(self.arena_path)
        self.params = params if params is not None else SimParams()
        lim = self.params.speed_limit
        forward_speed = _whole("forward_speed", forward_speed, 1, lim)
        turn_speed = _whole("turn_speed", turn_speed, 1, lim)
        self.forward_speed, self.turn_speed = forward_speed, turn_speed
        self.render_mode = render_mode
        # Wheel commands (left, right) in speed units of actions 0, 1, 2.
        self.wheel_actions = np.array([[-turn_speed, turn_speed],
                                       [forward_speed, forward_speed],
                                       [turn_speed, -turn_speed]], dtype=np.int16)
        self.action_space = spaces.Discrete(3)
        self.observation_space = spaces.Box(0, self.params.adc_max, shape=(4,),
                                            dtype=np.uint16)
        self.world = World(self.arena, 1, self.params, rng=np.random.default_rng(0))
        self._trail: list[np.ndarray] = []
        self._obs = np.zeros(4, dtype=np.uint16)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start an episode at one of the arena's starts.

        Args:
            seed: Seeds ``self.np_random``, from which all noise and the start choice flow.
            options: ``{"start": k}`` fixes the start index; otherwise it is drawn
                uniformly from the arena's starts.
        """
        if options is not None and not isinstance(options, dict):
            raise InputError(f"options must be a dict or None (got {type(options).__name__})")
        unknown = sorted(set(options or {}) - {"start"}, key=repr)
        if unknown:
            raise InputError(f"options: {unknown[0]!r} is not a known key (known: start)")
        k = (options or {}).get("start")
        if k is not None:
            k = _whole("options['start']", k, 0, len(self.arena.starts) - 1)
        super().reset(seed=seed)
        self.world.reseed(self.np_random)
        if k is None:
            k = int(self.np_random.integers(len(self.arena.starts)))
        self.start_index = int(k)
        self.world.reset_to_start(self.start_index)
        self._obs = self.world.sense()[0]
        self._trail = [self.world.poses[0]]
        return self._obs.copy(), self._info(False)

    def _info(self, collided: bool) -> dict[str, Any]:
        return {"pose": self.world.poses[0], "collided": bool(collided),
                "collisions": int(self.world.collisions[0]), "start": self.start_index}

    def _advance(self, action: Any) -> tuple[np.ndarray, bool]:
        if not hasattr(self, "start_index"):
            raise ResetNeeded("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be 0, 1 or 2 (got {action!r})")
        collided = bool(self.world.step(self.wheel_actions[int(action)][None, :])[0])
        self._obs = self.world.sense()[0]
        self._trail.append(self.world.poses[0])
        return self._obs.copy(), collided

    def render(self) -> np.ndarray | None:
        """An RGB image (H, W, 3) uint8 of the arena and the episode's path so far."""
        if self.render_mode != "rgb_array":
            return None
        from PIL import Image

        png = render_png(self.arena, [np.array(self._trail)], title=type(self).__name__)
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


class ObstacleAvoidanceEnv(_RobotEnv):
    """Obstacle avoidance with the paper's Q-learning reward (Wicaksono et al., Sec. 4).

    ## Description
    A Khepera-like differential-drive robot (Webots model, :class:`cfql.sim.SimParams`)
    moves in an arena (default ``arenas/reference.toml``) and must keep its two front
    infra-red sensors clear of walls and obstacles. Nothing ends the episode but time.

    ## Action Space
    ``Discrete(3)``; wheel commands (left, right) in speed units of 0.1 rad/s:

    | Num | Action     | Wheels (default)                   |
    |-----|------------|------------------------------------|
    | 0   | turn left  | (-turn_speed, +turn_speed) = (-30, 30) |
    | 1   | forward    | (forward_speed, forward_speed) = (50, 50) |
    | 2   | turn right | (+turn_speed, -turn_speed) = (30, -30) |

    At the defaults, forward is 4 cm/s and a turn 0.91 rad/s on the spot.

    ## Observation Space
    ``Box(0, 1023, (4,), uint16)``: the raw ADC readings the C controller consumes.

    | Num | Observation | Min | Max  | Unit / meaning                                  |
    |-----|-------------|-----|------|-------------------------------------------------|
    | 0   | ir_left     | 0   | 1023 | IR at +30 deg; 0 beyond 5 cm, 100 at 4.5 cm, 1023 touching |
    | 1   | ir_right    | 0   | 1023 | IR at -30 deg, same table                       |
    | 2   | light_left  | 0   | 1023 | light at +45 deg; rises toward the light        |
    | 3   | light_right | 0   | 1023 | light at -45 deg; both > 300 only within ~0.15 m |

    ## Rewards
    The paper's QL/FQL obstacle-avoidance reward on the new readings: ``+1`` when both
    IR readings are <= 100, ``0`` when exactly one is, ``-1`` when both are > 100.

    ## Starting State
    One of the arena's start poses, drawn uniformly (or ``options={"start": k}``).

    ## Episode End
    Never terminated; truncated after 1000 steps (the paper's 1000 iterations) by the
    registered ``TimeLimit``. ``info`` holds ``pose``, ``collided`` (this step's move
    was refused), ``collisions`` (running count) and ``start``.

    ## Arguments
    ``gym.make("cfql/ObstacleAvoidance-v0", arena="reference", params=None,
    forward_speed=50, turn_speed=30, render_mode=None)``: ``arena`` is a TOML path or a
    shipped arena's name; ``params`` a :class:`cfql.sim.SimParams` (default: Webots
    noise on); ``render_mode="rgb_array"`` draws the arena and path.
    """

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Apply action for one control step; returns (obs, reward, False, False, info)."""
        obs, collided = self._advance(action)
        return obs, avoid_reward(obs), False, False, self._info(collided)


class NavigationEnv(_RobotEnv):
    """Reach the light: the paper's search-target task (Wicaksono et al., Sec. 4).

    ## Description
    The robot of :class:`ObstacleAvoidanceEnv` must reach the arena's light. The
    straight line from every reference start to the light is blocked by an obstacle,
    so avoiding and seeking must be combined.

    ## Action Space
    As :class:`ObstacleAvoidanceEnv`: ``Discrete(3)`` = turn left, forward, turn right.

    ## Observation Space
    As :class:`ObstacleAvoidanceEnv`: ``Box(0, 1023, (4,), uint16)`` of
    [ir_left, ir_right, light_left, light_right].

    ## Rewards
    The paper's QL search-target reward on the new readings: ``+2`` when both light
    readings are > 300, ``-1`` when exactly one is, ``-2`` otherwise; minus
    ``collision_penalty`` (default 1) on a step whose move hit something.

    ## Starting State
    One of the arena's start poses, drawn uniformly (or ``options={"start": k}``).

    ## Episode End
    Terminated when both light readings are > 300 with the body centre within the
    arena's ``goal_radius_m`` of the light (the paper's stop rule at the target);
    truncated after 3000 steps (96 s). ``info`` also holds ``distance_m`` to the light.

    ## Arguments
    As :class:`ObstacleAvoidanceEnv`, plus ``collision_penalty=1.0``.
    """

    def __init__(self, arena: str | os.PathLike[str] = "reference",
                 params: SimParams | None = None, forward_speed: int = 50,
                 turn_speed: int = 30, render_mode: str | None = None,
                 collision_penalty: float = 1.0) -> None:
        if (isinstance(collision_penalty, bool) or not isinstance(collision_penalty, numbers.Real)
                or not math.isfinite(collision_penalty) or not 0 <= collision_penalty <= 1e6):
            raise InputError(f"collision_penalty must be a finite number in 0..1e6 "
                             f"(got {collision_penalty!r})")
        super().__init__(arena, params, forward_speed, turn_speed, render_mode)
        self.collision_penalty = float(collision_penalty)

    def _info(self, collided: bool) -> dict[str, Any]:
        info = super()._info(collided)
        x, y, _ = info["pose"]
        lx, ly = self.arena.light_position_m
        info["distance_m"] = float(np.hypot(x - lx, y - ly))
        return info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Apply action for one control step; returns (obs, reward, terminated, False, info)."""
        obs, collided = self._advance(action)
        info = self._info(collided)
        reward = seek_reward(obs) - (self.collision_penalty if collided else 0.0)
        at_light = bool(obs[2] > LIGHT_NEAR and obs[3] > LIGHT_NEAR)
        terminated = at_light and info["distance_m"] <= self.arena.goal_radius_m
        return obs, reward, terminated, False, info
