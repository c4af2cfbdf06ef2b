"""Robot variants (cfql.sim.robot): each variant's effect on a hand-built scene, in both engines,
and the nominal variant equal to no variant, bit for bit."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cfql.controller import RobotBatch
from cfql.errors import InputError
from cfql.sim import Arena, SimParams, load_arena
from cfql.sim.engines import ENGINES, make_world
from cfql.sim.robot import NOMINAL, Robot, RobotWorld, load_robot, shipped_robots

from .helpers import ARENAS

try:
    import mujoco  # noqa: F401
    HAVE_MUJOCO = True
except ImportError:  # pragma: no cover - depends on the environment
    HAVE_MUJOCO = False

BOTH = [pytest.param(e, marks=pytest.mark.skipif(e == "mujoco" and not HAVE_MUJOCO,
                                                 reason="mujoco not installed"))
        for e in ENGINES]
SHIPPED = ("nominal", "left-motor-reversed", "motors-swapped", "ir-swapped", "ir-wide",
           "ir-gain-half", "ir-gain-double", "dead-left-ir", "weak-left-motor", "big-body")
QUIET = SimParams.noiseless()
# A robot heading +x whose left side is 1.5 cm from the top wall (y = 1): the nominal 30 degree
# left sensor's ray meets the wall 5.85 cm away (beyond its 5 cm range: reads 0); a 60 degree one
# meets it 2.2 cm away.
Y_WALL = 1.0 - 0.0285 - 0.015


def _empty() -> Arena:
    return Arena(name="empty", width_m=1.0, height_m=1.0, light_position_m=(0.9, 0.5),
                 starts=[(0.5, 0.5, 0.0)])


def _world(engine: str, robot, arena: Arena | None = None, n: int = 1):
    return make_world(engine, arena or _empty(), n, QUIET, np.random.default_rng(0), robot=robot)


def _drive(world, wheels, steps: int) -> np.ndarray:
    w = np.asarray(wheels, dtype=np.int16).reshape(1, 2)
    for _ in range(steps):
        world.step(w)
    return world.poses[0]


def _read(engine: str, robot, pose) -> np.ndarray:
    w = _world(engine, robot)
    w.reset(np.asarray(pose, dtype=np.float64).reshape(1, 3))
    return w.sense()[0].astype(np.int64)


def test_every_listed_variant_ships_and_only_nominal_is_nominal() -> None:
    assert set(SHIPPED) <= set(shipped_robots())
    for name in SHIPPED:
        robot = load_robot(name)
        assert robot.name == name
        assert robot.is_nominal == (name == "nominal")


@pytest.mark.parametrize("engine", BOTH)
def test_a_reversed_left_motor_turns_the_robot_on_a_straight_command(engine: str) -> None:
    straight = _drive(_world(engine, None), (50, 50), 30)
    assert straight[0] > 0.53 and abs(straight[2]) < 0.02  # Nominal: straight ahead.
    rev = _drive(_world(engine, "left-motor-reversed"), (50, 50), 30)
    # Left wheel back, right wheel forward: a turn on the spot, counter-clockwise.
    assert math.hypot(rev[0] - 0.5, rev[1] - 0.5) < 0.01
    assert rev[2] > 0.5
    # The same as the nominal robot commanded (-50, 50), bit for bit.
    assert np.array_equal(rev, _drive(_world(engine, None), (-50, 50), 30))


@pytest.mark.parametrize("engine", BOTH)
def test_swapped_motor_channels_swap_the_turn_direction(engine: str) -> None:
    nominal = _drive(_world(engine, None), (30, 60), 20)
    swapped = _drive(_world(engine, "motors-swapped"), (30, 60), 20)
    assert nominal[2] > 0.1 and swapped[2] < -0.1
    assert np.array_equal(swapped, _drive(_world(engine, None), (60, 30), 20))


@pytest.mark.parametrize("engine", BOTH)
def test_a_weak_left_motor_makes_a_straight_command_curve_left(engine: str) -> None:
    weak = _drive(_world(engine, "weak-left-motor"), (50, 50), 20)
    assert weak[2] > 0.05
    assert np.array_equal(weak, _drive(_world(engine, None), (35, 50), 20))


@pytest.mark.parametrize("engine", BOTH)
def test_swapped_ir_channels_swap_the_readings(engine: str) -> None:
    pose = (0.5, 1.0 - 0.0285 - 0.005, 0.0)  # The top wall close on the left.
    nominal = _read(engine, None, pose)
    assert nominal[0] > 0 and nominal[1] == 0
    swapped = _read(engine, "ir-swapped", pose)
    assert list(swapped) == [nominal[1], nominal[0], nominal[2], nominal[3]]


@pytest.mark.parametrize("engine", BOTH)
def test_a_dead_left_sensor_reads_0_and_the_others_are_unchanged(engine: str) -> None:
    pose = (0.5, 0.5, math.pi / 2)  # Facing the top wall from 0.5 m: both IR far, walls unseen.
    near = (0.5, 1.0 - 0.0285 - 0.004, math.pi / 2)  # Facing the wall from 4 mm: both see it.
    for p in (pose, near):
        nominal, dead = _read(engine, None, p), _read(engine, "dead-left-ir", p)
        assert dead[0] == 0
        assert list(dead[1:]) == list(nominal[1:])
    assert _read(engine, None, near)[0] > 0


@pytest.mark.parametrize("engine", BOTH)
def test_ir_gain_scales_the_reading_and_clamps_to_the_adc_range(engine: str) -> None:
    mid = (0.5, 1.0 - 0.0285 - 0.02, math.pi / 2)
    near = (0.5, 1.0 - 0.0285 - 0.004, math.pi / 2)
    for pose in (mid, near):
        v = _read(engine, None, pose)
        half, double = _read(engine, "ir-gain-half", pose), _read(engine, "ir-gain-double", pose)
        assert 0 < v[0] < 1023
        assert list(half[:2]) == [int(np.rint(x / 2)) for x in v[:2]]
        assert list(double[:2]) == [min(1023, 2 * int(x)) for x in v[:2]]
        assert list(half[2:]) == list(v[2:]) == list(double[2:])  # Light sensors untouched.
    # Close to the wall the nominal reading is above half the range: doubled, it saturates.
    assert _read(engine, None, near)[0] > 512 and _read(engine, "ir-gain-double", near)[0] == 1023


@pytest.mark.parametrize("engine", BOTH)
def test_wide_ir_sensors_see_a_wall_beside_the_robot(engine: str) -> None:
    pose = (0.5, Y_WALL, 0.0)
    assert _read(engine, None, pose)[0] == 0
    assert _read(engine, "ir-wide", pose)[0] > 300


@pytest.mark.parametrize("engine", BOTH)
def test_a_big_body_collides_earlier(engine: str) -> None:
    def first_collision(robot) -> int:
        world = _world(engine, robot)
        for t in range(400):
            if world.step(np.array([[60, 60]], dtype=np.int16))[0]:
                return t
        raise AssertionError("never reached the wall")

    nominal, big = first_collision(None), first_collision("big-body")
    # The body edge meets the wall at x = 1: 0.0285 * 0.5 m = 1.425 cm earlier, 64 us/step.
    assert big < nominal
    step_m = 60 * 0.1 * 0.008 * 0.032
    assert (nominal - big) == pytest.approx(0.0285 * 0.5 / step_m, abs=2)


@pytest.mark.parametrize("engine", BOTH)
def test_a_body_too_big_for_a_start_waits_for_a_reset(engine: str) -> None:
    """A world whose body does not fit at the arena's first start is still built (its
    robots are placed by the first reset); a reset to that start says why it cannot be."""
    arena = Arena(name="tight", width_m=1.0, height_m=1.0, light_position_m=(0.9, 0.5),
                  starts=[(0.06, 0.5, 0.0), (0.5, 0.5, 0.0)])
    world = _world(engine, Robot(name="wide", body_scale=2.5), arena)  # radius 7.1 cm
    assert world.blocked_starts() == [0]
    with pytest.raises(InputError, match=r"tight: start 0 \(0.06, 0.5\) does not fit a body "
                                         r"of radius 0.07125 m"):
        world.reset_to_start(0)
    world.reset_to_start(1)
    assert world.poses[0].tolist() == [0.5, 0.5, 0.0]
    assert _world(engine, None, arena).blocked_starts() == []


def _rollout(world, steps: int, seed: int):
    robot = RobotBatch("cfql", world.n_robots, [seed + i for i in range(world.n_robots)],
                       mode="navigate")
    rows = []
    readings = world.sense()
    for _ in range(steps):
        wheels, _, _ = robot.step(readings)
        collided = world.step(wheels)
        readings = world.sense()
        rows.append((readings.copy(), world.poses, world.collisions, collided))
    return rows


@pytest.mark.parametrize("engine", BOTH)
def test_nominal_equals_no_variant_bit_for_bit(engine: str) -> None:
    arena = load_arena(ARENAS / "cluttered.toml")
    steps = 300 if engine == "cfql" else 80
    runs = {}
    for key, robot in (("none", None), ("nominal", "nominal"), ("wrapped", "force")):
        rng = np.random.default_rng(7)  # Full noise: slip and sensor noise on.
        if robot == "force":  # The wrapper itself, with the identity robot: also the same.
            world = RobotWorld(make_world(engine, arena, 3, SimParams(), rng), NOMINAL)
        else:
            world = make_world(engine, arena, 3, SimParams(), rng, robot=robot)
        world.reset_to_start([0, 1, 2])
        runs[key] = _rollout(world, steps, 5)
    assert sum(int(r[2].sum()) for r in runs["none"]) > 0 or engine == "mujoco"
    for key in ("nominal", "wrapped"):
        for a, b in zip(runs["none"], runs[key], strict=True):
            for x, y in zip(a, b, strict=True):
                assert x.dtype == y.dtype and np.array_equal(x, y)


def test_a_variant_changes_the_rollout() -> None:
    """The test above would prove nothing if no variant changed anything. (Not ir-swapped: in
    this rollout the controller, learning from all-zero tables, is blind to the relabelling of
    its IR states and drives the nominal path, bit for bit.)"""
    arena = load_arena(ARENAS / "cluttered.toml")
    out = {}
    for robot in (None, "motors-swapped", "ir-gain-half"):
        world = make_world("cfql", arena, 3, SimParams(), np.random.default_rng(7), robot=robot)
        world.reset_to_start([0, 1, 2])
        out[robot] = _rollout(world, 300, 5)[-1][1]
    assert not np.array_equal(out[None], out["motors-swapped"])
    assert not np.array_equal(out[None], out["ir-gain-half"])


def test_step_sense_and_prepared_wheels_map_like_step_and_sense() -> None:
    robot = Robot(name="mixed", motor_sign=(1, -1), motor_gain=(0.5, 1.5), motor_channel=(1, 0),
                  ir_gain=(2.0, 0.7), ir_offset=(10.0, -5.0), light_channel=(1, 0))
    a, b, c = (_world("cfql", robot) for _ in range(3))
    cmd = np.array([[40, 20]], dtype=np.int16)
    prepared = c.prepared_wheels(cmd)
    for _ in range(25):
        a.step(cmd)
        ra = a.sense()
        _, rb = b.step_sense(cmd)
        _, rc = c.step_sense(prepared)
        assert np.array_equal(ra, rb) and np.array_equal(ra, rc)
    assert np.array_equal(a.poses, b.poses) and np.array_equal(a.poses, c.poses)
    # Command 0 (40) drives motor 1 at -1.5 * 40 = -60; command 1 (20) motor 0 at 0.5 * 20.
    assert np.array_equal(a.map_wheels(cmd), [[10, -60]])


def test_sensor_mapping_offset_clamps_and_light_channels() -> None:
    robot = Robot(name="x", ir_offset=(-50.0, 2000.0), light_channel=(1, 0), light_gain=(1, 0.5))
    world = _world("cfql", robot)
    true = np.array([[30, 400, 100, 201]], dtype=np.uint16)
    assert world.map_readings(true).tolist() == [[0, 1023, 100, 100]]


def test_motor_commands_are_clamped_to_the_speed_limit() -> None:
    world = _world("cfql", Robot(name="fast", motor_gain=(2.0, 2.0)))
    assert world.map_wheels(np.array([[80, -30]])).tolist() == [[100, -60]]


def test_geometry_goes_into_the_simulator_parameters() -> None:
    p = load_robot("big-body").sim_params(QUIET)
    assert p.robot_radius_m == pytest.approx(0.0285 * 1.5)
    assert replace(p, robot_radius_m=QUIET.robot_radius_m) == QUIET
    assert load_robot("ir-wide").sim_params().ir_angles_deg == (60.0, -60.0)
    assert load_robot("nominal").sim_params(QUIET) is QUIET


@pytest.mark.parametrize("kwargs, field", [
    ({"motor_sign": (1, 0)}, "motor_sign"),
    ({"motor_gain": (2.5, 1.0)}, "motor_gain"),
    ({"motor_channel": (0, 0)}, "motor_channel"),
    ({"ir_channel": (1, 2)}, "ir_channel"),
    ({"ir_gain": (float("nan"), 1.0)}, "ir_gain"),
    ({"ir_dead": (1, 0)}, "ir_dead"),
    ({"body_scale": -1.0}, "body_scale"),
    ({"wheel_scale": float("inf")}, "wheel_scale"),
    ({"light_angles_deg": (1e9, 0.0)}, "light_angles_deg"),
    ({"name": ""}, "name"),
])
def test_bad_fields_are_refused_naming_the_field(kwargs, field) -> None:
    with pytest.raises(ValueError, match=f"^Robot.{field} ") as info:
        Robot(**kwargs)
    assert "\n" not in str(info.value)


def test_a_geometry_the_simulator_cannot_step_is_refused() -> None:
    # Wheels 3x bigger on a body 5x smaller: one step would move farther than the body radius.
    with pytest.raises(ValueError, match="wheel_scale"):
        Robot(name="w", wheel_scale=3.0, body_scale=0.2).sim_params()


def test_an_unknown_robot_name_lists_the_shipped_ones() -> None:
    with pytest.raises(InputError, match="shipped: .*big-body"):
        load_robot("no-such-robot")


def _reference_readings(robot: Robot, true: list[int], adc_max: int = 1023) -> list[int]:
    """One robot's wired readings, element by element (the mapping's definition)."""
    out = [0, 0, 0, 0]
    for base, kind in ((0, "ir"), (2, "light")):
        for s in (0, 1):
            gain, offset = getattr(robot, f"{kind}_gain")[s], getattr(robot, f"{kind}_offset")[s]
            v = 0 if getattr(robot, f"{kind}_dead")[s] else \
                min(max(round(gain * true[base + s] + offset), 0), adc_max)
            out[base + getattr(robot, f"{kind}_channel")[s]] = v
    return out


def _reference_wheels(robot: Robot, cmd: list[int], limit: int) -> list[int]:
    out = [0, 0]
    for i in (0, 1):
        m = robot.motor_channel[i]
        out[m] = min(max(round(robot.motor_sign[m] * robot.motor_gain[m] * cmd[i]), -limit),
                     limit)
    return out


@pytest.mark.parametrize("robot", [load_robot(n) for n in SHIPPED] + [
    Robot(name="mixed", ir_gain=(0.37, 2.5), ir_offset=(-20.5, 7.5), ir_dead=(False, True),
          light_gain=(1.0, 0.5), light_offset=(3.0, 0.0), light_channel=(1, 0),
          motor_sign=(-1, 1), motor_gain=(0.7, 1.3), motor_channel=(1, 0))],
    ids=lambda r: r.name)
def test_the_batched_mappings_equal_the_element_by_element_definition(robot: Robot) -> None:
    world = RobotWorld(_world("cfql", None, n=64), robot)  # Mapping only: no geometry needed.
    rng = np.random.default_rng(7)
    true = rng.integers(0, 1024, size=(64, 4)).astype(np.uint16)
    cmd = rng.integers(-100, 101, size=(64, 2))
    limit = int(world.params.speed_limit)
    assert world.map_readings(true).tolist() == [_reference_readings(robot, t)
                                                 for t in true.tolist()]
    assert world.map_wheels(cmd).tolist() == [_reference_wheels(robot, c, limit)
                                              for c in cmd.tolist()]


def test_worlds_are_wired_alike_only_with_the_same_robot() -> None:
    a, b = (_world("cfql", load_robot("ir-swapped")) for _ in range(2))
    c = _world("cfql", load_robot("left-motor-reversed"))
    assert a.wired_like(b) and not a.wired_like(c) and not a.wired_like(_world("cfql", None))
    cmd = np.array([[40, -20], [7, 80], [0, 0]])
    assert a.map_commands(cmd).tolist() == [_reference_wheels(a.robot, r, 100)
                                            for r in cmd.tolist()]
