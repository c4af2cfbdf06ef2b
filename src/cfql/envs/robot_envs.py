"""Obstacle avoidance and navigation as Gymnasium environments.

Both wrap a one-robot :class:`cfql.sim.World`: the observation is the robot's
four raw sensor readings, the action one of the paper's three actions (turn
left, forward, turn right; Figs. 8 and 9), and one step is one control step
of ``params.dt_s`` = 32 ms (one "iteration" of the paper).
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from cfql import rules
from cfql._optional import require
from cfql.errors import InputError
from cfql.sim import SimParams, load_arena, resolve_arena
from cfql.sim.engines import ENGINES, make_world
from cfql.sim.robot import load_robot

gym = require("gymnasium", "the Gymnasium environments")
spaces = require("gymnasium.spaces", "the Gymnasium environments")
ResetNeeded = require("gymnasium.error", "the Gymnasium environments").ResetNeeded

#: The paper's thresholds, from the core: IR <= this is "far", light > this is "near".
IR_FAR = rules.IR_FAR_THRESHOLD
LIGHT_NEAR = rules.LIGHT_NEAR_THRESHOLD


def avoid_reward(obs: np.ndarray) -> float:
    """The paper's QL obstacle-avoidance reward: +1 both IR <= 100, 0 one, -1 none.

    The scalar fast path of :func:`cfql.rules.reward_avoid` (the tests check they agree).
    """
    far = int(obs[0] <= IR_FAR) + int(obs[1] <= IR_FAR)
    return float(far - 1)


def seek_reward(obs: np.ndarray) -> float:
    """The paper's QL search-target reward: +2 both light > 300, -1 one, -2 none.

    The scalar fast path of :func:`cfql.rules.reward_seek` (the tests check they agree).
    """
    near = int(obs[2] > LIGHT_NEAR) + int(obs[3] > LIGHT_NEAR)
    return (-2.0, -1.0, 2.0)[near]


#: Half-width in metres of the square around a shipped start in which ``reset()`` places the
#: robot's centre (each coordinate uniform in ``start +- START_OFFSET_M``).
START_OFFSET_M = 0.02
#: Clearance in metres a random start keeps beyond the body radius from every wall and
#: obstacle (so the kernel's own overlap test, which allows touching, always accepts it).
START_MARGIN_M = 0.002
#: Offsets drawn before a reset falls back to the shipped start's own position.
START_TRIES = 32


def free_starts(arena: Any, params: SimParams) -> tuple[bool, ...]:
    """For each shipped start: is every centre :func:`draw_start` can draw around it clear?

    Clearance is a distance, so it falls by at most the offset's length (``START_OFFSET_M``
    times sqrt 2) from the start's own; where that still leaves the margin, no draw around
    that start needs checking, which saves the (Python) clearance test at each reset.
    """
    need = params.robot_radius_m + START_MARGIN_M + START_OFFSET_M * math.sqrt(2.0)
    return tuple(arena.clearance(x, y) >= need for x, y, _ in arena.starts)


def draw_start(arena: Any, params: SimParams, rng: np.random.Generator,
               free: tuple[bool, ...] | None = None) -> tuple[int, np.ndarray]:
    """A random start pose: (index k of the shipped start it is drawn around, (3,) pose).

    ``k`` is uniform over ``arena.starts``; the heading is uniform in (-pi, pi] rad; the centre
    is start k's position plus an offset uniform in ``[-START_OFFSET_M, START_OFFSET_M]`` m on
    each axis, redrawn while the body would come within ``START_MARGIN_M`` of a wall or an
    obstacle (after :data:`START_TRIES` draws, start k's own position, which is clear). Every
    number comes from ``rng``, in this order, so the single and the vector envs draw alike.
    ``free`` (:func:`free_starts`) only skips checks that cannot fail: the pose is the same.
    """
    k = int(rng.integers(len(arena.starts)))
    x0, y0, _ = arena.starts[k]
    heading = math.pi - float(rng.uniform(0.0, 2.0 * math.pi))  # (-pi, pi], as World keeps it.
    need = params.robot_radius_m + START_MARGIN_M
    x, y = x0, y0
    for _ in range(START_TRIES):
        dx, dy = rng.uniform(-START_OFFSET_M, START_OFFSET_M, size=2)
        if (free is not None and free[k]) or arena.clearance(x0 + dx, y0 + dy) >= need:
            x, y = x0 + float(dx), y0 + float(dy)
            break
    return k, np.array([x, y, heading], dtype=np.float64)


def _whole(name: str, value: Any, lo: int, hi: int) -> int:
    """``value`` as an int in lo..hi; a bool, float or string is refused, never rounded."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(f"{name} must be an integer in {lo}..{hi} (got {value!r})")
    if not lo <= int(value) <= hi:
        raise InputError(f"{name} must be in {lo}..{hi} (got {value!r})")
    return int(value)


#: A batch reward: ``fn(env, obs, collided, pose_before, pose_after) -> (N,) float64`` for
#: (N, 4) uint16 readings after the step, (N,) bool refused moves and (N, 3) poses. ``env``
#: is the single env or the vector env (both carry the arguments, e.g. ``collision_penalty``).
BatchReward = Callable[[Any, np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def avoid_reward_batch(env: Any, obs: np.ndarray, collided: np.ndarray, before: np.ndarray,
                       after: np.ndarray) -> np.ndarray:
    """:func:`cfql.rules.reward_avoid` of every row of ``obs``."""
    return rules.reward_avoid(obs).astype(np.float64)


def navigation_reward_batch(env: Any, obs: np.ndarray, collided: np.ndarray,
                            before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """:func:`cfql.rules.reward_seek` of every row, minus ``env.collision_penalty`` where it
    collided."""
    return rules.reward_seek(obs) - env.collision_penalty * collided


class _RobotEnv(gym.Env):
    """Shared machinery of the cfql environments (see the subclasses' docstrings).

    A task with another reward is a subclass that sets :attr:`reward_batch`; its vector twin
    is a subclass of the vector env with ``env_class`` set to it::

        class MyAvoidEnv(ObstacleAvoidanceEnv):
            reward_batch = staticmethod(my_reward_batch)   # (env, obs, collided, before, after)

        class MyAvoidVectorEnv(ObstacleAvoidanceVectorEnv):
            env_class = MyAvoidEnv

    then ``gymnasium.register(id, entry_point=MyAvoidEnv, vector_entry_point=MyAvoidVectorEnv,
    max_episode_steps=1000)``.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 31}
    #: The task's reward over a batch of robots (shared with the vector env).
    reward_batch: ClassVar[BatchReward] = staticmethod(avoid_reward_batch)

    def __init__(self, arena: str | os.PathLike[str] = "reference",
                 params: SimParams | None = None, forward_speed: int = 50,
                 turn_speed: int = 30, render_mode: str | None = None,
                 engine: str = "cfql", robot: Any = None) -> None:
        if engine not in ENGINES:
            raise InputError(f"engine must be one of {', '.join(ENGINES)} (got {engine!r})")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None, 'human' or 'rgb_array' "
                             f"(got {render_mode!r})")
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
        self.engine = engine
        self.robot = load_robot(robot)
        self.world = make_world(engine, self.arena, 1, self.params, np.random.default_rng(0),
                                robot=self.robot)
        self.params = self.world.params  # With the robot's geometry (its body radius).
        why = self.world.misfit()  # Episodes start at and around every start.
        if why is not None:
            raise InputError(f"robot {self.robot.name!r}: {why} of {self.arena_path}")
        self.free_starts = free_starts(self.arena, self.params)
        self._trail: list[np.ndarray] = []
        self._obs = np.zeros(4, dtype=np.uint16)
        self._pose = np.zeros(3)
        self._view: Any = None
        self._prepare()

    def _prepare(self) -> None:
        """Wheel commands converted once per action (the step's fast path)."""
        self._wheels = [self.world.prepared_wheels(self.wheel_actions[a:a + 1])
                        for a in range(3)]

    # Pickling: the prepared commands and any window hold C pointers; rebuild them.
    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in ("_wheels", "_view")}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._view = None
        self._prepare()

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start an episode at a random pose near one of the arena's starts (see
        "Starting State" in the class docstring), or exactly at start k.

        Args:
            seed: Seeds ``self.np_random``, from which all noise and the start pose flow.
            options: ``{"start": k}`` puts the robot exactly at shipped start k (its position
                and heading, no randomisation); otherwise :func:`draw_start` draws the pose.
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
            self.start_index, pose = draw_start(self.arena, self.params, self.np_random,
                                                self.free_starts)
            self.world.reset(pose)
        else:
            self.start_index = k
            self.world.reset_to_start(k)
        self._obs = self.world.sense()[0]
        self._pose = self.world.poses[0]
        self._trail = [self._pose]
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), self._info(False)

    def _info(self, collided: bool) -> dict[str, Any]:
        return {"pose": self._pose, "collided": collided,
                "collisions": int(self.world._collisions[0]), "start": self.start_index}

    def _advance(self, action: Any) -> tuple[np.ndarray, bool]:
        """One control step: (readings after it, whether the move was refused)."""
        if not hasattr(self, "start_index"):
            raise ResetNeeded("call reset() before step()")
        if action.__class__ is int or isinstance(action, np.integer):
            a = int(action)
            ok = 0 <= a <= 2
        else:
            ok = self.action_space.contains(action)
            a = int(action) if ok else -1
        if not ok:
            raise ValueError(f"action must be 0, 1 or 2 (got {action!r})")
        collided, sensors = self.world.step_sense(self._wheels[a])
        self._obs = sensors[0]
        self._before, self._pose = self._pose, self.world.poses[0]
        if self.render_mode is not None:
            self._trail.append(self._pose)
            if self.render_mode == "human":
                self.render()
        return self._obs.copy(), bool(collided[0])

    def _reward(self, obs: np.ndarray, collided: bool) -> float:
        """This step's reward (the batch reward of one robot unless a subclass is faster)."""
        return float(type(self).reward_batch(self, obs[None, :], np.array([collided]),
                                             self._before[None, :], self._pose[None, :])[0])

    def render(self) -> np.ndarray | None:
        """``rgb_array``: an (H, W, 3) uint8 image of the arena, the path so far and the robot.
        ``human``: the same picture in a window (needs pygame: ``pip install 'cfql[gym]'``),
        paced at ``metadata["render_fps"]``."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode="
                            "'rgb_array' or 'human' to gymnasium.make")
            return None
        from cfql.sim.raster import ArenaRaster

        if self._view is None:
            self._view = {"raster": ArenaRaster(self.arena, robot_radius_m=
                                                self.params.robot_radius_m)}
        trail = np.array(self._trail) if len(self._trail) > 1 else None
        frame = self._view["raster"].frame(trail, robot=self._pose, title=type(self).__name__)
        if self.render_mode == "rgb_array":
            return frame
        from cfql.envs.window import show_frame

        show_frame(self._view, frame, self.metadata["render_fps"])
        return None

    def close(self) -> None:
        """Close the ``human`` window, if any."""
        if self._view is not None and "window" in self._view:
            from cfql.envs.window import close_window

            close_window(self._view)
        self._view = None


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
    **A constant action maximises it**: turning on the spot (action 0 for ever) in free
    space never meets an obstacle and scores the ceiling, 1000 in 1000 steps, from every
    shipped start (``options={"start": k}``) and from every random start measured (1000
    episodes in each shipped arena, seeds 0-999), against a mean of 333.6 for the
    hand-written reactive table (reference arena). So no ``reward_threshold`` is
    registered: any bar a spinning robot clears says nothing about avoiding obstacles. Use
    ``cfql/ObstacleAvoidance-v1`` (the progress reward) to learn avoidance; this version
    keeps the paper's reward exactly.

    ## Starting State
    ``reset()`` draws (:func:`draw_start`) one of the arena's shipped starts uniformly
    (``info["start"]``), then a heading uniform in (-pi, pi] rad and a centre uniform in
    the start's position +- 0.02 m on each axis (:data:`START_OFFSET_M`), redrawn while
    the body would come within 2 mm of a wall or an obstacle. The offset is kept small so
    that a robot turning on the spot stays out of IR range of the walls, as at the shipped
    starts (10 cm from them). ``options={"start": k}``
    puts the robot exactly at shipped start k instead (its position and heading, the
    paper's fixed starts). All of it comes from ``self.np_random``: ``reset(seed=s)``
    always gives the same pose.

    ## Episode End
    Never terminated; truncated after 1000 steps (the paper's 1000 iterations) by the
    registered ``TimeLimit``. ``info`` holds ``pose``, ``collided`` (this step's move
    was refused), ``collisions`` (running count) and ``start``.

    ## Arguments
    ``gym.make("cfql/ObstacleAvoidance-v0", arena="reference", params=None,
    forward_speed=50, turn_speed=30, render_mode=None, engine="cfql")``: ``arena`` is a TOML
    path or a shipped arena's name; ``params`` a :class:`cfql.sim.SimParams` (default: Webots
    noise on); ``render_mode="rgb_array"`` returns frames of the arena, the path and the
    robot, ``render_mode="human"`` shows them in a window (needs ``pygame``, installed by
    ``pip install 'cfql[gym]'``); ``engine="mujoco"`` steps the same robot in MuJoCo's
    rigid-body physics instead of the kinematic kernel (``pip install 'cfql[mujoco]'``; single
    envs only: the vector env's one-call stepping is the kernel's); ``robot`` (single envs, both
    engines) is a robot variant, a shipped name such as ``"ir-swapped"``, a robot TOML file or
    a :class:`cfql.sim.robot.Robot` (default: the nominal robot; docs/robots.md): the agent
    sees and drives the variant, as firmware on that robot would.

    ## Version History
    * v0: the paper's task and reward; resets draw a random pose near a shipped start
      (earlier builds of v0 started exactly at a shipped start, which ``options={"start":
      k}`` still does).
    """

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Apply action for one control step; returns (obs, reward, False, False, info)."""
        obs, collided = self._advance(action)
        return obs, self._reward(obs, collided), False, False, self._info(collided)

    def _reward(self, obs: np.ndarray, collided: bool) -> float:
        if type(self).reward_batch is avoid_reward_batch:  # The scalar fast path.
            return avoid_reward(obs)
        return super()._reward(obs, collided)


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
    ``collision_penalty`` (default 1) on a step whose move hit something. No
    ``reward_threshold`` is registered: the return is mostly -2 per step until the light
    and depends on how far the start is from it; success is ``terminated``.

    ## Starting State
    As :class:`ObstacleAvoidanceEnv`: a random heading and a centre within +- 0.02 m of a
    shipped start drawn uniformly, or exactly shipped start k with ``options={"start": k}``.

    ## Episode End
    Terminated when both light readings are > 300 with the body centre within the
    arena's ``goal_radius_m`` of the light (the paper's stop rule at the target);
    truncated after 3000 steps (96 s). ``info`` also holds ``distance_m`` to the light.

    ## Arguments
    ``gym.make("cfql/Navigation-v0", arena="reference", params=None, forward_speed=50,
    turn_speed=30, render_mode=None, collision_penalty=1.0, engine="cfql")``: as
    :class:`ObstacleAvoidanceEnv`, plus ``collision_penalty``, a number in 0..1e6.

    ## Version History
    * v0: the paper's search-target task; resets draw a random pose near a shipped start
      (earlier builds started exactly at one, which ``options={"start": k}`` still does).
    """

    reward_batch = staticmethod(navigation_reward_batch)

    def __init__(self, arena: str | os.PathLike[str] = "reference",
                 params: SimParams | None = None, forward_speed: int = 50,
                 turn_speed: int = 30, render_mode: str | None = None,
                 collision_penalty: float = 1.0, engine: str = "cfql",
                 robot: Any = None) -> None:
        if (isinstance(collision_penalty, bool) or not isinstance(collision_penalty, numbers.Real)
                or not math.isfinite(collision_penalty) or not 0 <= collision_penalty <= 1e6):
            raise InputError(f"collision_penalty must be a finite number in 0..1e6 "
                             f"(got {collision_penalty!r})")
        super().__init__(arena, params, forward_speed, turn_speed, render_mode, engine, robot)
        self.collision_penalty = float(collision_penalty)

    def _info(self, collided: bool) -> dict[str, Any]:
        info = super()._info(collided)
        x, y = float(self._pose[0]), float(self._pose[1])
        lx, ly = self.arena.light_position_m
        dx, dy = x - lx, y - ly
        info["distance_m"] = math.sqrt(dx * dx + dy * dy)
        return info

    def _reward(self, obs: np.ndarray, collided: bool) -> float:
        if type(self).reward_batch is navigation_reward_batch:  # The scalar fast path.
            return seek_reward(obs) - (self.collision_penalty if collided else 0.0)
        return super()._reward(obs, collided)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Apply action for one control step; returns (obs, reward, terminated, False, info)."""
        obs, collided = self._advance(action)
        info = self._info(collided)
        reward = self._reward(obs, collided)
        terminated = bool(rules.light_near(obs)) and bool(rules.at_goal(self.arena, self._pose))
        return obs, reward, terminated, False, info


def progress_reward_batch(env: Any, obs: np.ndarray, collided: np.ndarray, before: np.ndarray,
                          after: np.ndarray) -> np.ndarray:
    """The progress reward (:mod:`cfql.rewards`) of every robot: forward travel of
    the body in units of the forward action's step, quantised to halves, -1 for a refused move."""
    from cfql.rewards import forward_step_m, progress_level, progress_reward

    step_m = forward_step_m(env.params, env.forward_speed)
    return progress_reward(progress_level(before, after, collided, step_m))


class ObstacleAvoidanceProgressEnv(ObstacleAvoidanceEnv):
    """Obstacle avoidance with the progress reward: ``cfql/ObstacleAvoidance-v1``.

    ## Description
    As ``cfql/ObstacleAvoidance-v0`` (same robot, sensors, observation and episode), with a
    reward that no constant action maximises, the benchmark's (docs/learning-benchmark.md).

    ## Action Space
    ``Discrete(3)``: turn left on the spot ``(-turn_speed, turn_speed)``, forward
    ``(forward_speed, forward_speed)``, turn right ``(turn_speed, -turn_speed)``; the defaults
    are the benchmark's, 80 speed units each (6.4 cm/s forward, 2.4 rad/s turning).

    ## Observation Space
    As v0: ``Box(0, 1023, (4,), uint16)`` of [ir_left, ir_right, light_left, light_right].

    ## Rewards
    With ``f`` the body's displacement along its heading in one step over the forward
    action's step (``forward_speed * 0.1 rad/s * wheel radius * 32 ms``): ``-1`` when the move
    was refused (a collision), otherwise ``clip(floor(2 f + 1/2), -2, 2) / 2``, i.e. ``+1``
    forward, ``0`` turning on the spot, ``-1`` reversing. Turning for ever scores 0, driving
    into a wall -1 per step; only avoiding obstacles while moving on approaches +1.

    ``reward_threshold`` is 500 (``cfql.envs.V1_REWARD_THRESHOLD``) per 1000-step episode:
    the level of the project's hand-written reactive table (forward when both IR readings
    are far, else turn away; :class:`cfql.benchmark.policies.ReactivePolicy`), which
    averages 492.3 over 4000 random-start episodes of the reference arena (95 % interval
    480.9-503.7): a policy reaching 500 is at least as good as that reflex. Over the same
    episodes spinning scores 0, random actions -197.7 and driving forward -783.8.

    ## Starting State
    As v0: a random heading and a centre within +- 0.02 m of a shipped start drawn
    uniformly, or exactly shipped start k with ``options={"start": k}``.

    ## Episode End
    As v0: never terminated, truncated after 1000 steps.

    ## Arguments
    ``gym.make("cfql/ObstacleAvoidance-v1", arena="reference", params=None,
    forward_speed=80, turn_speed=80, render_mode=None, engine="cfql")``, as v0.

    ## Version History
    * v1: v0 with the progress reward and 80-unit actions; random start poses as v0's.
    """

    reward_batch = staticmethod(progress_reward_batch)

    def __init__(self, arena: str | os.PathLike[str] = "reference",
                 params: SimParams | None = None, forward_speed: int = 80,
                 turn_speed: int = 80, render_mode: str | None = None,
                 engine: str = "cfql", robot: Any = None) -> None:
        super().__init__(arena, params, forward_speed, turn_speed, render_mode, engine, robot)
