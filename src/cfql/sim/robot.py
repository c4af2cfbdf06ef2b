"""Robots that are not the robot the controller was written for: wiring, gains and geometry.

A :class:`Robot` describes how one physical robot differs from the nominal one: a motor wired
backwards, the two motor or sensor cables swapped, a sensor that reads half as much, a dead
sensor, a weak motor, a bigger body. The controller is never told: :class:`RobotWorld` wraps a
world (either engine) and maps what the firmware would see and do through the variant, so the
controller's code and constants stay those of the nominal robot.

Conventions (docs/robots.md). Index 0 is left, 1 is right.

* Sensors (IR and light alike): physical sensor ``s`` measures the true reading ``v`` of the
  simulator at its own angle; its ADC value is ``round(gain[s] * v + offset[s])`` clamped to
  ``0..adc_max`` (0 when ``dead[s]``), and it is wired to ADC channel ``channel[s]``, i.e. it
  appears as reading ``channel[s]`` of ``sense()``. Gains and offsets apply after the
  simulator's sensor noise.
* Motors: wheel command ``i`` (0 = the controller's left) drives physical motor
  ``motor_channel[i]``; physical motor ``m`` turns at ``round(motor_sign[m] * motor_gain[m] *
  command)`` speed units, clamped to ``+-speed_limit``.
* Geometry: ``ir_angles_deg`` / ``light_angles_deg`` are absolute directions in degrees (None:
  the simulator parameters' own); ``body_scale`` and ``wheel_scale`` multiply the simulator
  parameters' body and wheel radius (scales, not metres, so a variant composes with any
  :class:`~cfql.sim.params.SimParams`).

A robot whose every field is the default (whatever its name) is the nominal robot:
:func:`cfql.sim.engines.make_world` then returns the plain world, so the nominal variant is the
same as no variant, bit for bit.
"""

from __future__ import annotations

import math
import numbers
import os
import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from cfql.errors import InputError, shown
from cfql.fileio import read_regular_file
from cfql.sim.params import MAX_ANGLE_DEG, SimParams

#: Largest robot file read, bytes (a full description is under 1 KB).
MAX_FILE_BYTES = 1 << 16
#: Longest robot name, characters.
MAX_NAME_CHARS = 80
#: Largest sensor gain (a reading can at most be scaled by 100).
MAX_SENSOR_GAIN = 100.0
#: Largest motor gain (a motor at most twice as fast as nominal).
MAX_MOTOR_GAIN = 2.0
#: Range of the body and wheel scales.
SCALE_RANGE = (0.1, 10.0)

Pair = tuple[Any, Any]


def _real(v: object) -> bool:
    return (not isinstance(v, bool) and isinstance(v, numbers.Real)
            and math.isfinite(float(v)))


def _listed(value: object) -> object:
    """A tuple shown as the list a TOML file holds."""
    return list(value) if isinstance(value, tuple) else value


def _pair(name: str, value: object, ok: Any, what: str) -> None:
    if not (isinstance(value, tuple | list) and len(value) == 2 and all(ok(v) for v in value)):
        raise ValueError(f"Robot.{name} must be 2 {what} (got {shown(_listed(value))})")


def _perm(name: str, value: object) -> None:
    _pair(name, value, lambda v: isinstance(v, int) and not isinstance(v, bool),
          "integers, a permutation of [0, 1]")
    if sorted(value) != [0, 1]:  # type: ignore[arg-type]
        raise ValueError(f"Robot.{name} must be a permutation of [0, 1] (got {list(value)})")  # type: ignore[call-overload]


@dataclass(frozen=True)
class Robot:
    """How one simulated robot differs from the nominal one (module docstring: conventions).

    Attributes:
        name: Recorded in every output (``robot``); 1..80 characters.
        ir_angles_deg: (left, right) IR sensor directions in degrees, counter-clockwise
            positive, or None for the simulator parameters' own (nominal 30, -30).
        ir_gain: Per physical IR sensor, factor on the reading (0..100; nominal 1).
        ir_offset: Per physical IR sensor, ADC units added after the gain (nominal 0).
        ir_channel: ADC channel each physical IR sensor is wired to (permutation of 0, 1).
        ir_dead: Per physical IR sensor, True when it always reads 0.
        light_angles_deg, light_gain, light_offset, light_channel, light_dead: The same for
            the light sensors.
        motor_sign: Per physical motor, +1 or -1 (a motor wired backwards).
        motor_gain: Per physical motor, factor on its speed (0..2; nominal 1).
        motor_channel: Physical motor each wheel command drives (permutation of 0, 1).
        body_scale: Factor on the simulator parameters' body radius (0.1..10; nominal 1).
        wheel_scale: Factor on the simulator parameters' wheel radius (0.1..10; nominal 1).

    Raises:
        ValueError: One line naming the field, for any value out of its range.
    """

    name: str = "nominal"
    ir_angles_deg: tuple[float, float] | None = None
    ir_gain: tuple[float, float] = (1.0, 1.0)
    ir_offset: tuple[float, float] = (0.0, 0.0)
    ir_channel: tuple[int, int] = (0, 1)
    ir_dead: tuple[bool, bool] = (False, False)
    light_angles_deg: tuple[float, float] | None = None
    light_gain: tuple[float, float] = (1.0, 1.0)
    light_offset: tuple[float, float] = (0.0, 0.0)
    light_channel: tuple[int, int] = (0, 1)
    light_dead: tuple[bool, bool] = (False, False)
    motor_sign: tuple[int, int] = (1, 1)
    motor_gain: tuple[float, float] = (1.0, 1.0)
    motor_channel: tuple[int, int] = (0, 1)
    body_scale: float = 1.0
    wheel_scale: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):  # Pairs given as lists compare equal to the tuple defaults.
            if isinstance(getattr(self, f.name), list):
                object.__setattr__(self, f.name, tuple(getattr(self, f.name)))
        if not (isinstance(self.name, str) and 1 <= len(self.name) <= MAX_NAME_CHARS
                and self.name.isprintable()):
            raise ValueError(f"Robot.name must be 1..{MAX_NAME_CHARS} printable characters "
                             f"(got {shown(self.name)!r})")
        for kind in ("ir", "light"):
            angles = getattr(self, f"{kind}_angles_deg")
            if angles is not None:
                _pair(f"{kind}_angles_deg", angles,
                      lambda v: _real(v) and abs(v) <= MAX_ANGLE_DEG,
                      f"finite numbers of at most {MAX_ANGLE_DEG:g} degrees")
            _pair(f"{kind}_gain", getattr(self, f"{kind}_gain"),
                  lambda v: _real(v) and 0 <= v <= MAX_SENSOR_GAIN,
                  f"finite numbers in 0..{MAX_SENSOR_GAIN:g}")
            _pair(f"{kind}_offset", getattr(self, f"{kind}_offset"),
                  lambda v: _real(v) and abs(v) <= 65535, "finite numbers in -65535..65535")
            _perm(f"{kind}_channel", getattr(self, f"{kind}_channel"))
            _pair(f"{kind}_dead", getattr(self, f"{kind}_dead"),
                  lambda v: isinstance(v, bool), "booleans")
        _pair("motor_sign", self.motor_sign, lambda v: v in (1, -1) and not isinstance(v, bool),
              "signs, +1 or -1")
        _pair("motor_gain", self.motor_gain, lambda v: _real(v) and 0 <= v <= MAX_MOTOR_GAIN,
              f"finite numbers in 0..{MAX_MOTOR_GAIN:g}")
        _perm("motor_channel", self.motor_channel)
        lo, hi = SCALE_RANGE
        for name in ("body_scale", "wheel_scale"):
            v = getattr(self, name)
            if not (_real(v) and lo <= v <= hi):
                raise ValueError(f"Robot.{name} must be a finite number in {lo:g}..{hi:g} "
                                 f"(got {shown(v)})")

    @property
    def is_nominal(self) -> bool:
        """True when every field but the name is the default: the robot is the nominal one."""
        return replace(self, name="nominal") == Robot()

    def sim_params(self, params: SimParams | None = None) -> SimParams:
        """``params`` (default :class:`SimParams`) with this robot's geometry: sensor angles,
        body and wheel radius.

        Raises:
            ValueError: The geometry does not fit the simulator (e.g. a wheel so big that one
                step moves farther than the body radius), one line naming the field.
        """
        p = params if params is not None else SimParams()
        changes: dict[str, Any] = {}
        if self.ir_angles_deg is not None:
            changes["ir_angles_deg"] = tuple(float(a) for a in self.ir_angles_deg)
        if self.light_angles_deg is not None:
            changes["light_angles_deg"] = tuple(float(a) for a in self.light_angles_deg)
        if self.body_scale != 1.0:
            changes["robot_radius_m"] = p.robot_radius_m * float(self.body_scale)
        if self.wheel_scale != 1.0:
            changes["wheel_radius_m"] = p.wheel_radius_m * float(self.wheel_scale)
        if not changes:
            return p
        try:
            return replace(p, **changes)
        except ValueError as exc:
            raise ValueError(f"Robot.body_scale, wheel_scale, ir_angles_deg or light_angles_deg "
                             f"do not fit the simulator: {exc}") from None

    def as_dict(self) -> dict[str, Any]:
        """The robot as the TOML file's keys and values (lists for pairs; None left out)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if v is not None:
                out[f.name] = list(v) if isinstance(v, tuple) else v
        return out


#: The nominal robot (the one the controller was written for).
NOMINAL = Robot()


def _sensor_maps(r: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """The four sensors' gains, offsets, live flags and ADC columns (IR then light), and
    whether all gains are 1 and all offsets 0."""
    gain = np.array(r.ir_gain + r.light_gain, dtype=np.float64)
    offset = np.array(r.ir_offset + r.light_offset, dtype=np.float64)
    live = ~np.array(r.ir_dead + r.light_dead, dtype=bool)
    column = np.array([r.ir_channel[0], r.ir_channel[1],
                       2 + r.light_channel[0], 2 + r.light_channel[1]], dtype=np.intp)
    return gain, offset, live, column, bool((gain == 1.0).all() and (offset == 0.0).all())


class RobotWorld:
    """A world (either engine) seen and driven through a :class:`Robot` variant.

    ``sense()`` maps the inner world's true readings through the sensors' gain, offset, dead
    flag and channel wiring; ``step()`` maps the controller's wheel commands through the motor
    wiring, sign and gain before the inner world steps. Everything else (poses, collisions,
    reset, place, ...) is the inner world's. Geometry is not applied here: the inner world must
    be built with :meth:`Robot.sim_params` (:func:`cfql.sim.engines.make_world` does so).

    Args:
        inner: A :class:`~cfql.sim.World` or :class:`~cfql.sim.mujoco.MujocoWorld`.
        robot: The variant.
    """

    def __init__(self, inner: Any, robot: Robot) -> None:
        self.inner, self.robot = inner, robot
        r, p = robot, inner.params
        self._adc_max, self._limit = int(p.adc_max), int(p.speed_limit)
        # Per command i: the physical motor it drives and that motor's sign * gain.
        self._motor = tuple(int(r.motor_channel[i]) for i in (0, 1))
        self._factor = tuple(float(r.motor_sign[m]) * float(r.motor_gain[m]) for m in self._motor)
        self._gain, self._offset, self._live, self._column, self._unit = _sensor_maps(r)

    def __getattr__(self, name: str) -> Any:
        # Only called for names not found on the wrapper: the inner world's state and methods.
        if name == "inner":  # Unpickling: no inner yet.
            raise AttributeError(name)
        return getattr(self.inner, name)

    def __getstate__(self) -> dict[str, Any]:
        return dict(self.__dict__)

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    def map_readings(self, readings: np.ndarray) -> np.ndarray:
        """(N, 4) uint16 true readings -> (N, 4) uint16 readings the firmware sees.

        Each physical sensor's reading becomes ``rint(gain * reading + offset)`` clipped to
        ``0..adc_max`` (0 when dead), on the ADC channel it is wired to."""
        v = np.asarray(readings)
        if self._unit:
            v = np.minimum(v, self._adc_max)
        else:
            v = np.minimum(np.maximum(np.rint(self._gain * v + self._offset), 0),
                           self._adc_max)
        out = np.empty(v.shape, dtype=np.uint16)
        out[:, self._column] = v * self._live
        return out

    def map_wheels(self, wheels: Any) -> np.ndarray:
        """Wheel commands (N, 2) (or (2,) for one robot) -> (N, 2) int16 physical motor speeds.

        Raises:
            TypeError: Non-integer commands.
            ValueError: The wrong shape.
        """
        w = np.asarray(wheels)
        if w.dtype.kind not in "iu":
            raise TypeError(f"wheels must be integer speed units (got dtype {w.dtype})")
        n = self.inner.n_robots
        if w.shape == (2,) and n == 1:
            w = w.reshape(1, 2)
        if w.shape != (n, 2):
            raise ValueError(f"wheels must have shape ({n}, 2) (got {w.shape})")
        return self.map_commands(w)

    def map_commands(self, wheels: np.ndarray) -> np.ndarray:
        """:meth:`map_wheels` of any number of rows, unchecked: (k, 2) integer commands ->
        (k, 2) int16 physical motor speeds. For stacking the robots of several worlds that
        share this robot and its parameters (:meth:`wired_like`)."""
        out = np.empty(wheels.shape, dtype=np.int16)
        out[:, self._motor] = np.minimum(
            np.maximum(np.rint(wheels * self._factor), -self._limit), self._limit)
        return out

    def wired_like(self, other: Any) -> bool:
        """True when ``other`` is a RobotWorld whose readings and commands map as this one's."""
        return (isinstance(other, RobotWorld) and other.robot == self.robot
                and (other._adc_max, other._limit) == (self._adc_max, self._limit))

    def _inner_wheels(self, wheels: Any) -> Any:
        if isinstance(wheels, _RobotPrepared) and wheels.world is self:
            return wheels.inner
        return self.map_wheels(wheels)

    def sense(self) -> np.ndarray:
        """(N, 4) uint16 readings [ir_left, ir_right, light_left, light_right] as wired."""
        return self.map_readings(self.inner.sense())

    def step(self, wheels: Any) -> np.ndarray:
        """The inner world's step with the commands mapped through the motors: (N,) collided."""
        return self.inner.step(self._inner_wheels(wheels))

    def step_sense(self, wheels: Any) -> tuple[np.ndarray, np.ndarray]:
        """``step(wheels)`` then ``sense()``: ``(collided, readings)`` as wired."""
        collided, readings = self.inner.step_sense(self._inner_wheels(wheels))
        return collided, self.map_readings(readings)

    def prepared_wheels(self, wheels: Any) -> Any:
        """``wheels`` mapped and converted once, for repeated :meth:`step` calls."""
        return _RobotPrepared(self, self.inner.prepared_wheels(self.map_wheels(wheels)))


class _RobotPrepared:
    """Commands already mapped through one RobotWorld's motors (and prepared for its inner)."""

    def __init__(self, world: RobotWorld, inner: Any) -> None:
        self.world, self.inner = world, inner


# --------------------------------------------------------------------------- files


def robots_dir() -> Path:
    """The folder of shipped robots: ``$CFQL_ROBOTS``, else the copy inside an installed
    package (``cfql/robots``), else the repository's ``robots/`` (editable installs)."""
    env = os.environ.get("CFQL_ROBOTS")
    if env:
        return Path(env)
    packaged = Path(__file__).resolve().parents[1] / "robots"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[3] / "robots"


def shipped_robots() -> list[str]:
    """The names of the shipped robots (the ``.toml`` stems in :func:`robots_dir`), sorted."""
    folder = robots_dir()
    return sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []


def resolve_robot(name_or_path: str | os.PathLike[str]) -> Path:
    """A path for a robot given as a file or as a shipped robot's name (``"ir-swapped"``).

    Raises:
        InputError: Neither a file nor a shipped name (one line listing the shipped robots).
    """
    p = Path(name_or_path)
    known = ", ".join(shipped_robots()) or "none"
    if p.exists():
        return p
    if p.suffix == ".toml" or os.sep in str(name_or_path):
        raise InputError(f"{shown(name_or_path)}: no such robot file (shipped robots, by name: "
                         f"{known})")
    cand = robots_dir() / f"{p.name}.toml"
    if cand.exists():
        return cand
    raise InputError(f"{shown(name_or_path)}: no such robot file or shipped robot (shipped: "
                     f"{known})")


_PAIR_KEYS = {f.name for f in fields(Robot)} - {"name", "body_scale", "wheel_scale"}
_INT_KEYS = {"ir_channel", "light_channel", "motor_channel", "motor_sign"}


def _field_of(message: str) -> str:
    """``"Robot.x must ..."`` -> ``"x must ..."`` (the file's key, not the class)."""
    return message.removeprefix("Robot.")


def parse_robot(doc: dict[str, Any], src: str, default_name: str) -> Robot:
    """A :class:`Robot` from a parsed TOML document; ``default_name`` when it has no name.

    Raises:
        InputError: ``"SRC: FIELD ..."``: an unknown key, a wrong type or a value out of range.
    """
    known = {f.name for f in fields(Robot)}
    for key in doc:
        if key not in known:
            raise InputError(f"{src}: {shown(key)}: unknown key (known: "
                             f"{', '.join(sorted(known))})")
    values: dict[str, Any] = {}
    for key, v in doc.items():
        if key in _PAIR_KEYS:
            if not (isinstance(v, list) and len(v) == 2):
                raise InputError(f"{src}: {key} must be a list of 2 values (got {shown(v)})")
            if key in _INT_KEYS or key.endswith("_dead"):
                values[key] = tuple(v)
            else:
                if not all(_real(x) for x in v):
                    raise InputError(f"{src}: {key} must be 2 finite numbers (got {shown(v)})")
                values[key] = tuple(float(x) for x in v)
        elif key in ("body_scale", "wheel_scale"):
            if not _real(v):
                raise InputError(f"{src}: {key} must be a finite number (got {shown(v)})")
            values[key] = float(v)
        else:
            values[key] = v
    values.setdefault("name", default_name)
    try:
        robot = Robot(**values)
        robot.sim_params()
    except ValueError as exc:
        raise InputError(f"{src}: {_field_of(str(exc))}") from None
    return robot


def load_robot(name_or_path: str | os.PathLike[str] | Robot | None) -> Robot:
    """The robot given by a shipped name (``"nominal"``, ``"ir-swapped"``, ...), a TOML file, a
    :class:`Robot` (returned as is) or None (the nominal robot).

    Raises:
        InputError: One line naming the file and the field for any problem.
    """
    if name_or_path is None:
        return NOMINAL
    if isinstance(name_or_path, Robot):
        return name_or_path
    p = resolve_robot(name_or_path)
    src = str(p)
    raw = read_regular_file(p, MAX_FILE_BYTES, "robot file")
    try:
        doc = tomllib.loads(raw.decode("utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{src}: not valid TOML ({exc})") from None
    except UnicodeDecodeError:
        raise InputError(f"{src}: not valid TOML (not UTF-8 text)") from None
    except (RecursionError, OverflowError):
        raise InputError(f"{src}: not valid TOML (too deep or a number out of range)") from None
    return parse_robot(doc, src, p.stem)


def recorded_name(robot: str | os.PathLike[str] | Robot | None) -> str | None:
    """The name an output records as ``robot``: None (the key is left out) for no robot or the
    shipped nominal robot, so outputs of runs without a variant stay as they were."""
    r = load_robot(robot)
    return None if r == NOMINAL else r.name
