"""A batch of independent robots simulated by MuJoCo, with the interface of :class:`World`.

One MuJoCo model holds the arena and one robot (:func:`~cfql.sim.mujoco.mjcf.arena_mjcf`);
a world of N robots holds N ``MjData`` of it, so robots never see or hit one another, as in
:class:`cfql.sim.World`. A control step of ``SimParams.dt_s`` is ``MujocoParams.substeps``
physics steps with the wheel servos' targets held.

The readings use the project's own sensor models on MuJoCo's geometry:

* IR: each ray's distance is the ``rangefinder`` of its site (a ray that hits nothing, or
  hits beyond the IR range, counts as the range), averaged with Webots' weights when there
  are several rays, then read through ``SimParams.ir_table`` and the ADC exactly as the
  kernel does (same operations in the same order).
* Light: the kernel's irradiance model, computed from the MuJoCo pose, with the occlusion of
  each sensor facing the light tested by ``mujoco.mj_ray`` from the sensor to the light
  against the obstacles (walls never occlude, as in the kernel).
* Noise: the same 32-bit words as :class:`World` draws (the same blocks from the injected
  Generator), turned into normal deviates by the kernel's own ``cfql_sim_normals``; slip
  scales each wheel's speed target by the kernel's factor ``1 + slip (2 u - 1)``.

``collided`` is True when the chassis is in contact with a wall or an obstacle after any of the
step's physics steps.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from cfql.sim.mujoco import _lazy
from cfql.sim.mujoco.mjcf import (
    CHASSIS,
    LEFT_MOTOR,
    OBSTACLE_GROUP,
    RIGHT_MOTOR,
    arena_mjcf,
    ir_site_names,
)
from cfql.sim.mujoco.params import MujocoParams
from cfql.sim.params import SimParams
from cfql.sim.scene import direction, inverse_widths
from cfql.sim.world import PoseChecks, World, _Draws

if TYPE_CHECKING:
    from cfql.sim.arena import Arena


def _lookup(table: np.ndarray, inv_width: np.ndarray, x: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """Webots lookup of every x, as the kernel's ``lookup``: (value, relative noise)."""
    rows = len(table)
    inputs = table[:, 0]
    # The interval: the number of interior rows whose input is <= x.
    j = np.searchsorted(inputs[1:rows - 1], x, side="right") if rows > 2 \
        else np.zeros(x.shape, dtype=np.intp)
    r0, r1 = table[j], table[j + 1]
    f = (x - r0[..., 0]) * inv_width[j]
    nz = r0[..., 2] + (r1[..., 2] - r0[..., 2]) * f
    v = r0[..., 1] + (r1[..., 1] - r0[..., 1]) * f
    low, high = x <= inputs[0], x >= inputs[rows - 1]
    nz = np.where(high, table[-1, 2], np.where(low, table[0, 2], nz))
    v = np.where(high, table[-1, 1], np.where(low, table[0, 1], v))
    return v, nz


def _adc(value: np.ndarray, noise: np.ndarray, z: np.ndarray, adc_max: float) -> np.ndarray:
    """The kernel's ADC: relative noise, rounding half up, clamping to 0..adc_max."""
    v = value * (1.0 + noise * z)
    v = v + 0.5
    v = np.where(v >= 1.0, v, 0.0)
    v = np.where(v >= adc_max, adc_max, v)
    return v.astype(np.int32).astype(np.uint16)


def _yaw(quat: np.ndarray) -> float:
    """Heading in (-pi, pi] of the body quaternion (w, x, y, z)."""
    w, x, y, z = (float(q) for q in quat)
    a = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return math.pi if a == -math.pi else a


def as_wheels(wheels: Any, n: int) -> np.ndarray:
    """Wheel commands checked and converted as :class:`World` does: (n, 2) int16 (integer
    speed units, clipped to the int16 range; a (2,) array for one robot)."""
    if isinstance(wheels, _Prepared):
        return wheels.array
    w = np.asarray(wheels)
    if w.dtype != np.int16:
        if w.dtype.kind not in "iu":
            raise TypeError(f"wheels must be integer speed units (got dtype {w.dtype})")
        w = np.clip(w, -32768, 32767).astype(np.int16)
    if w.shape != (n, 2):
        if w.shape == (2,) and n == 1:
            w = w.reshape(1, 2)
        else:
            raise ValueError(f"wheels must have shape ({n}, 2) (got {w.shape})")
    return w


class _Prepared:
    """Wheel commands converted once (see :meth:`MujocoWorld.prepared_wheels`)."""

    def __init__(self, world: MujocoWorld, wheels: Any) -> None:
        self.array = as_wheels(wheels, world.n_robots).copy()


class MujocoWorld(PoseChecks):
    """N robots in one arena, each simulated by MuJoCo; the interface of :class:`World`.

    Args:
        arena: The validated arena (:func:`cfql.sim.load_arena`).
        n_robots: Number of independent robots N.
        params: Robot and sensor parameters (default :class:`SimParams`).
        rng: Source of all noise; required when ``params`` has any noise on.
        threads: Accepted for :class:`World`'s signature (>= 1); the robots are stepped one
            after the other, so results never depend on it.
        mujoco_params: The MuJoCo model's own values (default :class:`MujocoParams`).

    Attributes:
        arena, params, mujoco_params, n_robots: As given.
        model: The ``mujoco.MjModel`` (one robot).
        xml: Its MJCF text.
    """

    def __init__(self, arena: Arena, n_robots: int = 1, params: SimParams | None = None,
                 rng: np.random.Generator | None = None, threads: int = 1,
                 mujoco_params: MujocoParams | None = None) -> None:
        _lazy.mujoco()  # A missing engine is reported before anything else.
        if int(n_robots) < 1:
            raise ValueError(f"n_robots must be >= 1 (got {n_robots})")
        self.arena, self.n_robots = arena, int(n_robots)
        self.params = params if params is not None else SimParams()
        self.mujoco_params = mujoco_params if mujoco_params is not None else MujocoParams()
        if rng is None and self.params.noisy:
            raise ValueError("MujocoWorld needs rng=numpy.random.Generator when any noise is "
                             "on (use SimParams.noiseless() for a noise-free world)")
        if int(threads) < 1:
            raise ValueError(f"threads must be >= 1 (got {threads})")
        self.rng, self.threads = rng, int(threads)
        self._setup()
        sensor_noise = any(r[2] > 0 for r in self.params.ir_table + self.params.light_table)
        self._noise = _Draws(self.rng, self.n_robots, 4) if sensor_noise else None
        self._slip = _Draws(self.rng, self.n_robots, 2) if self.params.slip_noise else None
        self.place_at_first_start()

    def _setup(self) -> None:
        """The model, N MjData and the constants of the sensor models."""
        mj = _lazy.mujoco()
        self._mj = mj
        p, mp, n = self.params, self.mujoco_params, self.n_robots
        self.xml = arena_mjcf(self.arena, p, mp)
        self.model = mj.MjModel.from_xml_string(self.xml)
        m = self.model
        self._data = [mj.MjData(m) for _ in range(n)]
        self._chassis = mj.mj_name2id(m, mj.mjtObj.mjOBJ_GEOM, CHASSIS)
        self._motors = [mj.mj_name2id(m, mj.mjtObj.mjOBJ_ACTUATOR, a)
                        for a in (LEFT_MOTOR, RIGHT_MOTOR)]
        self._ir_adr = np.array([m.sensor_adr[mj.mj_name2id(m, mj.mjtObj.mjOBJ_SENSOR, s)]
                                 for s in ir_site_names(p)], dtype=np.intp)
        self._rays = len(p.ir_ray_angles_rad)
        self._ir_weight = np.array(p.ir_ray_weights, dtype=np.float64)
        self._ir_table = np.ascontiguousarray(p.ir_table, dtype=np.float64)
        self._ir_inv = inverse_widths(self._ir_table)
        self._light_table = np.ascontiguousarray(p.light_table, dtype=np.float64)
        self._light_inv = inverse_widths(self._light_table)
        self._light_dir = [direction(a) for a in p.light_angles_deg]
        self._groups = np.zeros(6, dtype=np.uint8)
        self._groups[OBSTACLE_GROUP] = 1
        self._geomid = np.zeros(1, dtype=np.int32)
        self._pose = np.zeros((n, 3), dtype=np.float64)
        self._collisions = np.zeros(n, dtype=np.int64)
        self._collided = np.zeros(n, dtype=bool)
        # The body shapes of the cfql World are the same prisms: it checks start poses.
        self._shapes = World(self.arena, 1, p.without_noise())
        from cfql.sim._kernel import ffi, lib

        self._ffi, self._lib = ffi, lib

    def reseed(self, rng: np.random.Generator) -> None:
        """Take all further noise from ``rng`` (drops any buffered draws of the old one)."""
        if rng is None and self.params.noisy:
            raise ValueError("MujocoWorld.reseed needs a numpy.random.Generator when noise is on")
        self.rng = rng
        if self._noise is not None:
            self._noise = _Draws(rng, self.n_robots, 4)
        if self._slip is not None:
            self._slip = _Draws(rng, self.n_robots, 2)

    # Pickling: the model is rebuilt from the arena and parameters, each MjData from its
    # full integration state (positions, velocities, controls, time, solver warm start).
    def __getstate__(self) -> dict[str, Any]:
        state = {k: v for k, v in self.__dict__.items()
                 if k in ("arena", "params", "mujoco_params", "n_robots", "rng", "threads")}
        spec = self._mj.mjtState.mjSTATE_INTEGRATION
        size = self._mj.mj_stateSize(self.model, spec)
        states = np.zeros((self.n_robots, size))
        for i, d in enumerate(self._data):
            self._mj.mj_getState(self.model, d, states[i], spec)
        state["mj_states"] = states
        state["collisions"], state["collided"] = self._collisions.copy(), self._collided.copy()
        state["draws"] = (self._noise, self._slip)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        states = state.pop("mj_states")
        coll, collided = state.pop("collisions"), state.pop("collided")
        noise, slip = state.pop("draws")
        self.__dict__.update(state)
        self._setup()
        spec = self._mj.mjtState.mjSTATE_INTEGRATION
        for i, d in enumerate(self._data):
            self._mj.mj_setState(self.model, d, states[i], spec)
            self._settle(i)
        self._collisions[:], self._collided[:] = coll, collided
        self._noise, self._slip = noise, slip
        for draws in (noise, slip):
            if draws is not None:
                draws.rng = self.rng

    # ------------------------------------------------------------------ state

    def overlapping(self, poses: np.ndarray, inside: bool = True) -> np.ndarray:
        """(M,) bool: does the body at each pose overlap a wall or an obstacle? (The same
        prisms as :meth:`World.overlapping`, which answers.)"""
        return self._shapes.overlapping(poses, inside)

    def _settle(self, i: int) -> None:
        """Positions, contacts and pose of robot i at its current state (after a change)."""
        mj, m, d = self._mj, self.model, self._data[i]
        mj.mj_kinematics(m, d)
        mj.mj_collision(m, d)
        self._pose[i] = (d.qpos[0], d.qpos[1], _yaw(d.qpos[3:7]))

    def _put(self, i: int, pose: np.ndarray) -> None:
        """Robot i at rest at ``pose``: wheels and casters on the floor, motors off."""
        mj, m, d = self._mj, self.model, self._data[i]
        mj.mj_resetData(m, d)
        x, y, th = (float(v) for v in pose)
        d.qpos[:7] = (x, y, 0.0, math.cos(0.5 * th), 0.0, 0.0, math.sin(0.5 * th))
        self._settle(i)

    def reset(self, poses: Any) -> None:
        """Place the robots at rest and zero the collision counts.

        Args:
            poses: (N, 3) [x_m, y_m, heading_rad] (or (3,) when N == 1); each body must
                be inside the arena and clear of obstacles.

        Raises:
            ValueError: Wrong shape, non-finite values, or a body overlapping something.
        """
        self.place(np.arange(self.n_robots), self.checked_poses(poses))

    def place(self, indices: Any, poses: Any) -> None:
        """Move only robots ``indices`` to ``poses`` (at rest) and zero their collision counts;
        unlike :meth:`reset`, the poses are not checked."""
        idx = np.atleast_1d(np.asarray(indices, dtype=np.int64))
        q = np.asarray(poses, dtype=np.float64).reshape(len(idx), 3)
        for i, pose in zip(idx.tolist(), q, strict=True):
            self._put(i, pose)
        self._collisions[idx] = 0
        self._collided[idx] = False

    def prepared_wheels(self, wheels: Any) -> Any:
        """``wheels`` checked and converted once, for repeated :meth:`step` calls."""
        return _Prepared(self, wheels)

    def chassis_touching(self, i: int) -> bool:
        """True when robot i's chassis is in contact with a wall or an obstacle now (MuJoCo's
        own collision test; only walls and obstacles can touch the chassis)."""
        d = self._data[i]
        if d.ncon == 0:
            return False
        # A list test: a few contacts (wheels and casters on the floor), checked after every
        # physics step, where numpy's per-call overhead is four times the test's.
        return self._chassis in d.contact.geom[: d.ncon].ravel().tolist()

    # ------------------------------------------------------------------ sensing

    def _ir_distances(self) -> np.ndarray:
        """(N, 2) distances in m measured by the IR sensors (the rangefinders)."""
        mj, m = self._mj, self.model
        rng_m = self.params.ir_range_m
        raw = np.empty((self.n_robots, len(self._ir_adr)))
        for i, d in enumerate(self._data):
            mj.mj_sensorPos(m, d)
            raw[i] = d.sensordata[self._ir_adr]
        # No hit (-1) or a hit beyond the range: the range, as the kernel's ray cast.
        ray = np.where((raw < 0) | (raw > rng_m), rng_m, raw).reshape(self.n_robots, 2,
                                                                      self._rays)
        if self._rays == 1:
            return ray[:, :, 0]
        dist = np.zeros((self.n_robots, 2))
        for r in range(self._rays):
            dist = dist + ray[:, :, r] * self._ir_weight[r]
        return dist

    def _irradiance(self) -> np.ndarray:
        """(N, 2) irradiance at the light sensors: the kernel's formula, in its order."""
        a, p = self.arena, self.params
        mj, m = self._mj, self.model
        pose = np.ascontiguousarray(self._pose)
        cs = np.empty((self.n_robots, 2))
        self._lib.cfql_sim_headings(self.n_robots, self._ffi.cast("double *",
                                                                  self._ffi.from_buffer(pose)),
                                    self._ffi.cast("double *", self._ffi.from_buffer(cs)))
        c, sn = cs[:, 0], cs[:, 1]
        x, y = pose[:, 0], pose[:, 1]
        a1, a2, a3 = a.light_attenuation
        lxp, lyp = a.light_position_m
        h = self.mujoco_params.sensor_height_m
        out = np.empty((self.n_robots, 2))
        for side, (lc, ls) in enumerate(self._light_dir):
            nx = c * lc - sn * ls
            ny = sn * lc + c * ls
            px, py = x + p.robot_radius_m * nx, y + p.robot_radius_m * ny
            lx, ly = lxp - px, lyp - py
            d2 = lx * lx + ly * ly
            dd = np.sqrt(d2)
            ndotl = nx * lx + ny * ly
            att = a1 + a2 * dd + a3 * d2
            lit = ndotl > 0.0
            for i in np.flatnonzero(lit).tolist():
                hit = mj.mj_ray(m, self._data[i], np.array([px[i], py[i], h]),
                                np.array([lx[i], ly[i], 0.0]), self._groups, 1, -1,
                                self._geomid)
                lit[i] = not (0.0 <= hit < 1.0)
            lit_num = a.light_ambient * dd + a.light_intensity * ndotl
            lit_den = dd * att
            out[:, side] = np.where(lit, lit_num, a.light_ambient) / np.where(lit, lit_den, att)
        return out

    def sense(self) -> np.ndarray:
        """(N, 4) uint16 readings [ir_left, ir_right, light_left, light_right] (a new array)."""
        z = np.zeros((self.n_robots, 4))
        if self._noise is not None:
            words = np.ascontiguousarray(self._noise.next())
            self._lib.cfql_sim_normals(words.size, self._ffi.cast(
                "uint32_t *", self._ffi.from_buffer(words)), self._ffi.cast(
                "double *", self._ffi.from_buffer(z)))
        adc_max = float(self.params.adc_max)
        out = np.empty((self.n_robots, 4), dtype=np.uint16)
        v, nz = _lookup(self._ir_table, self._ir_inv, self._ir_distances())
        out[:, :2] = _adc(v, nz, z[:, :2], adc_max)
        v, nz = _lookup(self._light_table, self._light_inv, self._irradiance())
        out[:, 2:] = _adc(v, nz, z[:, 2:], adc_max)
        return out

    # ------------------------------------------------------------------ stepping

    def _targets(self, w: np.ndarray) -> np.ndarray:
        """(N, 2) wheel speed targets in rad/s: clamped commands with the kernel's slip."""
        p = self.params
        lim = p.speed_limit
        target = np.clip(w.astype(np.int32), -lim, lim).astype(np.float64) * p.speed_unit_rad_s
        if self._slip is not None:
            bits = self._slip.next().astype(np.float64)
            target = target * (1.0 + p.slip_noise * (2.0 * ((bits + 0.5) * (1.0 / 4294967296.0))
                                                     - 1.0))
        return target

    def step(self, wheels: Any) -> np.ndarray:
        """Advance every robot by ``params.dt_s`` seconds.

        Args:
            wheels: (N, 2) integer wheel commands [left, right] in speed units
                (1 unit = ``params.speed_unit_rad_s``); clamped to +-``params.speed_limit``.
                They set the wheel servos' speed targets for the whole step.

        Returns:
            (N,) bool: True where the chassis touched a wall or an obstacle after any physics
            step of this control step (a collision event).
        """
        target = self._targets(as_wheels(wheels, self.n_robots))
        mj, m = self._mj, self.model
        substeps = self.mujoco_params.substeps
        ml, mr = self._motors
        for i, d in enumerate(self._data):
            d.ctrl[ml], d.ctrl[mr] = target[i]
            hit = False
            # The contacts after mj_step are those of the state before its integration, so
            # step k shows the state after step k - 1; the last state is checked below.
            for k in range(substeps):
                mj.mj_step(m, d)
                if k and not hit:
                    hit = self.chassis_touching(i)
            self._settle(i)
            self._collided[i] = hit or self.chassis_touching(i)
        self._collisions += self._collided
        return self._collided.copy()

    def step_sense(self, wheels: Any) -> tuple[np.ndarray, np.ndarray]:
        """``step(wheels)`` then ``sense()``: ``(collided (N,) bool, readings (N, 4) uint16)``."""
        collided = self.step(wheels)
        return collided, self.sense()
