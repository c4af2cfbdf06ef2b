"""A batch of independent simulated robots in one arena.

``World.sense`` and ``World.step`` are each one call into the compiled kernel
for all robots. Robots do not see or hit one another: a World with N robots is
N copies of the same single-robot world, stepped together for speed.

Randomness: every noise value is drawn in NumPy from the injected
``numpy.random.Generator``, in blocks of several steps (one NumPy call costs
microseconds, so drawing per step would dominate small batches). The same
seed and the same calls give the same trajectory, bit for bit.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from cfql.sim.params import SimParams
from cfql.sim.scene import Scene

if TYPE_CHECKING:
    from cfql.sim.arena import Arena

#: Target number of random values drawn per NumPy call.
_BLOCK_VALUES = 1 << 16


class _Draws:
    """Blocks of raw 32-bit random words for ``n`` robots, consumed one step at a time.

    The words come from ``rng.bit_generator.random_raw`` (the injected Generator's own
    bit stream); the kernel turns them into uniform (slip) or normal (sensor noise)
    deviates, so the number of words per step is fixed and C holds no random state.
    """

    def __init__(self, rng: np.random.Generator, n: int, k: int) -> None:
        self.rng, self.shape = rng, (n, k)
        self.steps = max(1, min(64, _BLOCK_VALUES // (n * k)))
        self.buf = np.empty((0, n, k), dtype=np.uint32)
        self.pos = 0
        self._ptr: Any = None  # cffi pointer to buf (not pickled).

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "_ptr"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._ptr = None

    def _refill(self) -> None:
        count = self.steps * self.shape[0] * self.shape[1]
        raw = self.rng.bit_generator.random_raw((count + 1) // 2)
        words = np.ascontiguousarray(raw, dtype=np.uint64).view(np.uint32)[:count]
        self.buf = words.reshape(self.steps, *self.shape)
        self.pos = 0
        self._ptr = None

    def next(self) -> np.ndarray:
        """The next (n, k) C-contiguous uint32 array of random words."""
        if self.pos >= len(self.buf):
            self._refill()
        out = self.buf[self.pos]
        self.pos += 1
        return out

    def next_ptr(self, ffi: Any) -> Any:
        """Like :meth:`next`, as a ``uint32_t *`` into the block (no array made)."""
        if self.pos >= len(self.buf):
            self._refill()
        if self._ptr is None:
            self._ptr = ffi.cast("uint32_t *", ffi.from_buffer(self.buf))
        out = self._ptr + self.pos * self.shape[0] * self.shape[1]
        self.pos += 1
        return out


class PoseChecks:
    """What every engine's world does alike with poses (``arena``, ``params``, ``n_robots``,
    the ``_pose`` and ``_collisions`` arrays, ``overlapping`` and ``reset`` are the engine's)."""

    arena: Arena
    params: SimParams
    n_robots: int
    _pose: np.ndarray
    _collisions: np.ndarray

    @property
    def poses(self) -> np.ndarray:
        """(N, 3) float64 copy of [x_m, y_m, heading_rad] (heading in (-pi, pi])."""
        return self._pose.copy()

    @property
    def collisions(self) -> np.ndarray:
        """(N,) int64 copy of the running count of collision events since the last reset."""
        return self._collisions.copy()

    def overlapping(self, poses: np.ndarray, inside: bool = True) -> np.ndarray:
        raise NotImplementedError

    def reset(self, poses: Any) -> None:
        raise NotImplementedError

    def checked_poses(self, poses: Any) -> np.ndarray:
        """``poses`` as an (N, 3) float array, each body inside the arena and clear of obstacles.

        Raises:
            ValueError: Wrong shape, non-finite values, or a body overlapping something.
        """
        q = np.array(poses, dtype=np.float64)
        if q.shape == (3,) and self.n_robots == 1:
            q = q.reshape(1, 3)
        if q.shape != (self.n_robots, 3):
            raise ValueError(f"poses must have shape ({self.n_robots}, 3) (got {q.shape})")
        if not np.all(np.isfinite(q)):
            raise ValueError("poses must be finite")
        bad = np.flatnonzero(self._blocked(q))
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"poses[{i}] = {q[i].tolist()} puts the body in a wall or obstacle")
        return q

    def _blocked(self, q: np.ndarray) -> np.ndarray:
        """(M,) bool: does the body at each of the (M, 3) finite poses ``q`` leave the arena or
        overlap a wall or obstacle?"""
        r = self.params.robot_radius_m
        out = ((q[:, 0] < r) | (q[:, 0] > self.arena.width_m - r)
               | (q[:, 1] < r) | (q[:, 1] > self.arena.height_m - r))
        return out | self.overlapping(q)

    def blocked_starts(self) -> list[int]:
        """The indices of the arena's starts where this world's body does not fit (a robot
        variant's bigger body, :mod:`cfql.sim.robot`)."""
        if not self.arena.starts:
            return []
        return [int(i) for i in np.flatnonzero(
            self._blocked(np.asarray(self.arena.starts, dtype=np.float64)))]

    def misfit(self, starts: Any = None) -> str | None:
        """Why the body cannot stand at one of ``starts`` (start indices; default every start):
        ``"its body (radius R m) does not fit at start k (x, y)"`` for the first such start, or
        None when it fits at all of them."""
        blocked = set(self.blocked_starts())
        for k in range(len(self.arena.starts)) if starts is None else starts:
            if k in blocked:
                x, y, _ = self.arena.starts[k]
                return (f"its body (radius {self.params.robot_radius_m:g} m) does not fit at "
                        f"start {k} ({x:g}, {y:g})")
        return None

    def place_at_first_start(self) -> None:
        """At construction: every robot at ``arena.starts[0]`` when the body fits there;
        otherwise (no start, or a body too big for it) they wait for :meth:`reset`."""
        if self.arena.starts and 0 not in self.blocked_starts():
            self.reset_to_start(0)

    def reset_to_start(self, k: int | Any = 0) -> None:
        """Put robot i at ``arena.starts[k]`` (or ``arena.starts[k[i]]`` for a sequence).

        Raises:
            ValueError: A start index out of range.
            InputError: The body does not fit at a chosen start (one line naming the arena,
                the start and the body's radius).
        """
        from cfql.errors import InputError

        idx = np.broadcast_to(np.asarray(k, dtype=np.int64), (self.n_robots,))
        if np.any((idx < 0) | (idx >= len(self.arena.starts))):
            raise ValueError(f"start index must be in 0..{len(self.arena.starts) - 1} (got {k})")
        blocked = sorted(set(self.blocked_starts()) & {int(i) for i in idx})
        if blocked:
            x, y, _ = self.arena.starts[blocked[0]]
            raise InputError(f"{self.arena.name}: start {blocked[0]} ({x:g}, {y:g}) does not fit "
                             f"a body of radius {self.params.robot_radius_m:g} m (it would touch "
                             "a wall or obstacle)")
        starts = np.asarray(self.arena.starts, dtype=np.float64)
        self.reset(starts[idx])


class World(PoseChecks):
    """N robots in one arena, stepped and sensed in the compiled kernel.

    Args:
        arena: The validated arena (:func:`cfql.sim.load_arena`).
        n_robots: Number of independent robots N.
        params: Robot and sensor parameters (default :class:`SimParams`).
        rng: Source of all noise; required when ``params`` has any noise on.
        threads: Kernel threads for batches of 256 robots or more (OpenMP builds). The
            default 1 suits machines shared with other work; results are identical
            for any value.

    Attributes:
        arena, params, n_robots: As given.
    """

    def __init__(self, arena: Arena, n_robots: int = 1, params: SimParams | None = None,
                 rng: np.random.Generator | None = None, threads: int = 1) -> None:
        if int(n_robots) < 1:
            raise ValueError(f"n_robots must be >= 1 (got {n_robots})")
        self.arena, self.n_robots = arena, int(n_robots)
        self.params = params if params is not None else SimParams()
        if rng is None and self.params.noisy:
            raise ValueError("World needs rng=numpy.random.Generator when any noise is on "
                             "(use SimParams.noiseless() for a noise-free world)")
        if int(threads) < 1:
            raise ValueError(f"threads must be >= 1 (got {threads})")
        self.rng, self.threads = rng, int(threads)
        self._setup()
        self.place_at_first_start()

    def _setup(self) -> None:
        from cfql.sim._kernel import ffi, lib

        n, p = self.n_robots, self.params
        self._ffi, self._lib = ffi, lib
        self._scene = Scene(self.arena, p, self.threads)
        self._pose = np.zeros((n, 3), dtype=np.float64)
        self._cs = np.zeros((n, 2), dtype=np.float64)  # cos, sin of each heading.
        self._sensors = np.zeros((n, 4), dtype=np.uint16)
        self._collided = np.zeros(n, dtype=np.uint8)
        self._collisions = np.zeros(n, dtype=np.int64)
        self._p_pose = ffi.cast("double *", ffi.from_buffer(self._pose))
        self._p_cs = ffi.cast("double *", ffi.from_buffer(self._cs))
        self._p_sensors = ffi.cast("uint16_t *", ffi.from_buffer(self._sensors))
        self._p_collided = ffi.cast("uint8_t *", ffi.from_buffer(self._collided))
        self._p_collisions = ffi.cast("int64_t *", ffi.from_buffer(self._collisions))
        sensor_noise = any(r[2] > 0 for r in p.ir_table + p.light_table)
        self._noise = _Draws(self.rng, n, 4) if sensor_noise else None
        self._slip = _Draws(self.rng, n, 2) if p.slip_noise else None

    def reseed(self, rng: np.random.Generator) -> None:
        """Take all further noise from ``rng`` (drops any buffered draws of the old one)."""
        if rng is None and self.params.noisy:
            raise ValueError("World.reseed needs a numpy.random.Generator when noise is on")
        self.rng = rng
        if self._noise is not None:
            self._noise = _Draws(rng, self.n_robots, 4)
        if self._slip is not None:
            self._slip = _Draws(rng, self.n_robots, 2)

    # Pickling: the cffi scene is rebuilt from the arena and parameters.
    def __getstate__(self) -> dict[str, Any]:
        state = {k: v for k, v in self.__dict__.items() if not k.startswith("_")}
        state["pose"], state["collisions"] = self._pose.copy(), self._collisions.copy()
        state["draws"] = (self._noise, self._slip)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        pose, coll = state.pop("pose"), state.pop("collisions")
        noise, slip = state.pop("draws")
        self.__dict__.update(state)
        self._setup()
        self._pose[:] = pose
        self._lib.cfql_sim_headings(self.n_robots, self._p_pose, self._p_cs)
        self._collisions[:] = coll
        self._noise, self._slip = noise, slip
        for d in (noise, slip):
            if d is not None:
                d.rng = self.rng

    # ------------------------------------------------------------------ state

    def overlapping(self, poses: np.ndarray, inside: bool = True) -> np.ndarray:
        """(M,) bool: does the body at each pose overlap a wall or an obstacle?

        With ``inside=False`` a centre deep inside an obstacle (farther than the body radius
        from its edges) is not flagged, which skips a per-pose Python test; such centres are
        unreachable from outside anyway.
        """
        q = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3)
        out = np.zeros(len(q), dtype=np.uint8)
        self._lib.cfql_sim_overlap(self._scene.cdata, len(q),
                                   self._ffi.cast("double *", self._ffi.from_buffer(q)),
                                   self._ffi.cast("uint8_t *", self._ffi.from_buffer(out)))
        hit = out.astype(bool)
        if not inside:
            return hit
        # The Python test runs once per distinct centre the kernel did not flag: a batch that
        # starts many robots at the same poses (the table search: every table from each pose)
        # asks it a few dozen times, not once per robot.
        rest = np.flatnonzero(~hit)
        if rest.size:
            centres, where = np.unique(q[rest, :2], axis=0, return_inverse=True)
            within = np.array([any(o.contains(x, y) for o in self.arena.obstacles)
                               for x, y in centres.tolist()], dtype=bool)
            hit[rest] = within[where.reshape(-1)]
        return hit

    def reset(self, poses: Any) -> None:
        """Place the robots and zero the collision counts.

        Args:
            poses: (N, 3) [x_m, y_m, heading_rad] (or (3,) when N == 1); each body must
                be inside the arena and clear of obstacles.

        Raises:
            ValueError: Wrong shape, non-finite values, or a body overlapping something.
        """
        q = self.checked_poses(poses)
        wrap = (q[:, 2] > np.pi) | (q[:, 2] <= -np.pi)
        q[wrap, 2] = np.pi - np.mod(np.pi - q[wrap, 2], 2 * np.pi)  # Into (-pi, pi].
        self._pose[:] = q
        self._lib.cfql_sim_headings(self.n_robots, self._p_pose, self._p_cs)
        self._collisions[:] = 0
        self._collided[:] = 0

    def place(self, indices: Any, poses: Any) -> None:
        """Move only robots ``indices`` to ``poses`` and zero their collision counts.

        The other robots keep their poses and counts. Unlike :meth:`reset`, the poses are not
        checked: they must be known-free poses, such as the arena's starts.

        Args:
            indices: (M,) robot indices.
            poses: (M, 3) [x_m, y_m, heading_rad], headings in (-pi, pi].
        """
        idx = np.asarray(indices, dtype=np.int64)
        self._pose[idx] = poses
        self._lib.cfql_sim_headings(self.n_robots, self._p_pose, self._p_cs)
        self._collisions[idx] = 0
        self._collided[idx] = 0

    def prepared_wheels(self, wheels: Any) -> Any:
        """``wheels`` checked and converted once, for repeated :meth:`step` /
        :meth:`step_sense` calls with the same commands (saves the per-call conversion)."""
        return _Prepared(self, wheels)

    # ------------------------------------------------------------------ stepping

    def sense(self) -> np.ndarray:
        """(N, 4) uint16 readings [ir_left, ir_right, light_left, light_right] (a new array)."""
        pz = self._noise.next_ptr(self._ffi) if self._noise is not None else self._ffi.NULL
        self._lib.cfql_sim_sense(self._scene.cdata, self.n_robots, self._p_pose, self._p_cs, pz,
                                 self._p_sensors)
        return self._sensors.copy()

    def _wheels(self, wheels: Any) -> Any:
        """The wheel commands as a ``int16_t *`` (after checking and converting them)."""
        if wheels.__class__ is _Prepared and wheels.world is self:
            return wheels.ptr
        w = np.asarray(wheels)
        if w.dtype != np.int16:
            if w.dtype.kind not in "iu":
                raise TypeError(f"wheels must be integer speed units (got dtype {w.dtype})")
            w = np.clip(w, -32768, 32767).astype(np.int16)
        if w.shape != (self.n_robots, 2):
            if w.shape == (2,) and self.n_robots == 1:
                w = w.reshape(1, 2)
            else:
                raise ValueError(f"wheels must have shape ({self.n_robots}, 2) (got {w.shape})")
        if not w.flags.c_contiguous:
            w = np.ascontiguousarray(w)
        self._w_keep = w  # Alive until the kernel call returns.
        return self._ffi.cast("int16_t *", self._ffi.from_buffer(w))

    def step(self, wheels: Any) -> np.ndarray:
        """Advance every robot by ``params.dt_s`` seconds.

        Args:
            wheels: (N, 2) integer wheel commands [left, right] in speed units
                (1 unit = ``params.speed_unit_rad_s``); clamped to +-``params.speed_limit``.

        Returns:
            (N,) bool: True where the move was cut short, because the body would have
            overlapped a wall or obstacle (a collision event). Such a robot goes only as far
            along its commanded arc as is free, heading and position together: no turn
            without the translation that goes with it, no sliding along the contact.
        """
        pw = self._wheels(wheels)
        ps = self._slip.next_ptr(self._ffi) if self._slip is not None else self._ffi.NULL
        self._lib.cfql_sim_step(self._scene.cdata, self.n_robots, self._p_pose, self._p_cs, pw,
                                ps, self._p_collided, self._p_collisions)
        return self._collided.view(bool).copy()

    def step_sense(self, wheels: Any) -> tuple[np.ndarray, np.ndarray]:
        """``step(wheels)`` then ``sense()`` in one kernel call, with the same results and the
        same random draws as the two calls: ``(collided (N,) bool, readings (N, 4) uint16)``.

        A control loop that senses once, then alternates controller and ``step_sense``,
        saves one call into the kernel per step.
        """
        pw = self._wheels(wheels)
        ffi = self._ffi
        ps = self._slip.next_ptr(ffi) if self._slip is not None else ffi.NULL
        pz = self._noise.next_ptr(ffi) if self._noise is not None else ffi.NULL
        self._lib.cfql_sim_step_sense(self._scene.cdata, self.n_robots, self._p_pose, self._p_cs,
                                      pw, ps, self._p_collided, self._p_collisions, pz,
                                      self._p_sensors)
        return self._collided.view(bool).copy(), self._sensors.copy()


class _Prepared:
    """Wheel commands converted once for one World (see :meth:`World.prepared_wheels`)."""

    def __init__(self, world: World, wheels: Any) -> None:
        self.world = world
        world._wheels(wheels)
        self.array = world._w_keep
        self.ptr = world._ffi.cast("int16_t *", world._ffi.from_buffer(self.array))
