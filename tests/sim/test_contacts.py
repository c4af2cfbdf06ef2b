"""The contact rule: a step into a wall stops on its own arc (no free turn, no sliding).

The bounds come from a MuJoCo model of the same robot (against a wall the pivot (0, 80)
turned 0.37 rad in 64 steps, nose in a corner 0.31 rad; forward into a wall at 45 degrees it
stopped within 2 cm). The figures cfql.sim gives, and those of the MuJoCo engine of this
repository on the same manoeuvres, are in docs/simulator.md ("Contacts").
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cfql.sim import Box, SimParams, World, load_arena
from cfql.sim.manoeuvres import (
    CONTACT_GAP_M,
    MANOEUVRES,
    Manoeuvre,
    default_world,
    run_all,
    run_manoeuvre,
)

from .helpers import ARENAS, free_poses

P = SimParams.noiseless()


@pytest.fixture(scope="module")
def outcomes() -> dict:
    return run_all(P)


def _free_step_m(wheels: tuple[int, int]) -> tuple[float, float]:
    """(path per step m, turn per step rad) of a wheel command in open space, closed form."""
    wl, wr = (w * P.speed_unit_rad_s for w in wheels)
    v = P.wheel_radius_m * (wl + wr) / 2
    om = P.wheel_radius_m * (wr - wl) / P.axle_length_m
    dth = om * P.dt_s
    chord = v * P.dt_s * (math.sin(dth / 2) / (dth / 2) if dth else 1.0)
    return chord, abs(dth)


def test_pivot_against_a_wall_and_in_a_corner_barely_turns(outcomes) -> None:
    free = outcomes["free_pivot"].turn_rad
    assert free == pytest.approx(2.473, abs=1e-3)  # The full 64-step pivot in open space.
    for name in ("wall_pivot", "corner_pivot"):
        o = outcomes[name]
        assert o.turn_rad < 0.4, name  # MuJoCo: 0.37 rad (wall), 0.31 rad (corner).
        assert o.collided_steps >= 60, name  # Pressed against the wall nearly all along.
        # The body turned only while its centre could still advance: its path is the gap.
        assert o.path_m < 2 * CONTACT_GAP_M, name


def test_no_sliding_along_a_wall_at_45_degrees(outcomes) -> None:
    o = outcomes["wall_forward_45"]
    free_path = outcomes["free_forward"].path_m
    assert free_path == pytest.approx(64 * _free_step_m((80, 80))[0], rel=1e-12)
    dx, dy = o.displacement_m
    assert abs(dy) < 0.02  # Along the wall: MuJoCo stops within 2 cm.
    # It stops where the 45-degree line meets the wall: gap / cos 45 along it, no further.
    assert o.path_m == pytest.approx(CONTACT_GAP_M * math.sqrt(2), rel=1e-3)
    assert o.turn_rad == 0.0 and o.collided_steps == 64


def test_forward_into_a_wall_stops_at_the_wall() -> None:
    m = MANOEUVRES["wall_forward"](P)
    o = run_manoeuvre(m, P)
    gap = o.final_pose[0] - P.robot_radius_m  # Distance left between body and wall.
    # The contact search's precision: within 2^-15 of a step of contact, never inside.
    assert 0.0 <= gap <= _free_step_m(m.wheels)[0] * 2.0**-15
    assert o.turn_rad == 0.0 and o.collided_steps == 64


@pytest.mark.parametrize("name", ["wall_spin", "corner_spin"])
def test_spin_on_the_spot_against_a_wall_turns_as_in_open_space(outcomes, name: str) -> None:
    free, o = outcomes["free_spin"], outcomes[name]
    assert o.turn_rad == free.turn_rad == pytest.approx(64 * _free_step_m((-80, 80))[1])
    assert o.path_m == 0.0 and o.collided_steps == 0


def test_spin_while_touching_turns_fully() -> None:
    # Driven into the wall first (touching within the bisection's precision), then a spin:
    # a round body cannot collide by turning, so all of it is applied.
    world = World(MANOEUVRES["wall_forward"](P).arena, 1, P)
    world.reset([[P.robot_radius_m + CONTACT_GAP_M, 0.5, math.pi]])
    for _ in range(5):
        assert world.step([[80, 80]])[0]
    th0 = world.poses[0, 2]
    for k in range(1, 65):
        assert not world.step([[-80, 80]])[0]
        turned = math.remainder(world.poses[0, 2] - th0, 2 * math.pi)
        assert turned == pytest.approx(math.remainder(k * _free_step_m((-80, 80))[1],
                                                      2 * math.pi), abs=1e-9)


def test_free_motion_is_the_closed_form(outcomes) -> None:
    for name, wheels in (("free_forward", (80, 80)), ("free_pivot", (0, 80)),
                         ("free_spin", (-80, 80))):
        chord, turn = _free_step_m(wheels)
        o = outcomes[name]
        assert o.collided_steps == 0, name
        assert o.turn_rad == pytest.approx(64 * turn, rel=1e-12, abs=1e-15), name
        assert o.path_m == pytest.approx(64 * chord, rel=1e-9, abs=1e-15), name


def test_a_stopped_robot_backs_out_freely() -> None:
    # Pressed into the corner: the move away from it is not refused.
    m = MANOEUVRES["corner_pivot"](P)
    world = World(m.arena, 1, P)
    world.reset([m.start])
    for _ in range(m.steps):
        world.step([m.wheels])
    hits = [bool(world.step([[-80, -80]])[0]) for _ in range(20)]
    assert not any(hits)
    assert world.poses[0, 0] > m.start[0] and world.poses[0, 1] > m.start[1]


def test_a_convex_corner_does_not_trap_the_body() -> None:
    # Nose against a box corner, driving forward at 45 degrees to both faces, then a pivot
    # and backing off: the body leaves.
    from cfql.sim import Arena

    r = P.robot_radius_m
    box = Box((0.5, 0.5), (0.2, 0.2))
    arena = Arena("corner", 1.0, 1.0, (0.9, 0.9), obstacles=[box])
    d = (r + 0.001) / math.sqrt(2)
    world = World(arena, 1, P)
    world.reset([[0.6 + d, 0.6 + d, -0.75 * math.pi]])
    for _ in range(30):
        assert world.step([[60, 60]])[0]
    assert arena.clearance(*world.poses[0, :2]) >= r
    for _ in range(40):
        world.step([[-60, -40]])
    assert arena.clearance(*world.poses[0, :2]) > r + 0.01


@pytest.mark.parametrize("noisy", [False, True])
def test_the_body_never_overlaps_after_any_step(noisy: bool) -> None:
    arena = load_arena(ARENAS / "cluttered.toml")
    rng = np.random.default_rng(17)
    n = 400
    params = SimParams() if noisy else P
    world = World(arena, n, params, rng=np.random.default_rng(2))
    world.reset(free_poses(arena, n, rng, near=0.01))
    hits = 0
    for _ in range(120):
        # Forward-biased commands, so robots near things keep pressing into them.
        wheels = (50 + rng.integers(-60, 61, size=(n, 2))).astype(np.int16)
        hits += int(world.step(wheels).sum())
        assert not world.overlapping(world.poses).any()
    assert hits > 1000  # Many contacts were resolved.


def test_results_are_a_pure_function_of_the_seed() -> None:
    noisy = SimParams()
    for name in ("wall_pivot", "corner_pivot", "wall_forward_45"):
        m = MANOEUVRES[name](noisy)
        a, b = run_manoeuvre(m, noisy, seed=5), run_manoeuvre(m, noisy, seed=5)
        assert a == b, name
        assert run_manoeuvre(m, noisy, seed=6) != a, name
    arena = load_arena(ARENAS / "cluttered.toml")
    runs = []
    for seed in (3, 3):
        world = World(arena, 64, noisy, rng=np.random.default_rng(seed))
        world.reset(free_poses(arena, 64, np.random.default_rng(1), near=0.005))
        for _ in range(50):
            world.step(np.full((64, 2), 70, np.int16))
        runs.append((world.poses.tobytes(), world.collisions.tobytes()))
    assert runs[0] == runs[1]


def test_the_runner_drives_any_engine_with_worlds_interface() -> None:
    # An engine built by the caller's factory (here World with 2 threads, a different
    # build of the same engine) goes through exactly the same script.
    made: list[tuple] = []

    def factory(arena, params, rng):
        made.append((arena.name, params))
        return World(arena, 1, params, rng=rng, threads=2)

    m: Manoeuvre = MANOEUVRES["corner_pivot"](P)
    assert run_manoeuvre(m, P, factory) == run_manoeuvre(m, P, default_world)
    assert made == [("corner_pivot", P)]
    assert sorted(MANOEUVRES) == sorted(
        ["free_forward", "free_pivot", "free_spin", "wall_forward", "wall_pivot", "wall_spin",
         "wall_forward_45", "corner_pivot", "corner_spin"])


def test_the_outcomes_print_one_line_per_manoeuvre(outcomes) -> None:
    from cfql.sim.manoeuvres import format_outcomes

    lines = format_outcomes(outcomes).splitlines()
    assert [ln.split()[0] for ln in lines] == list(MANOEUVRES)
    assert "collided  64/64" in lines[list(MANOEUVRES).index("wall_pivot")]


def test_overlapping_tests_each_distinct_centre_as_every_pose() -> None:
    """The check asks its Python test once per distinct centre; its answer is the per-pose
    one, for repeated centres (every table of a search starts from the same poses), centres
    deep inside an obstacle and free ones, in any order."""
    arena = load_arena(ARENAS / "cluttered.toml")
    world = World(arena, n_robots=1, params=SimParams.noiseless())
    rng = np.random.default_rng(3)
    centres = np.column_stack([rng.uniform(0.0, arena.width_m, 300),
                               rng.uniform(0.0, arena.height_m, 300), rng.uniform(-3, 3, 300)])
    poses = centres[rng.integers(0, len(centres), 2000)]
    one_by_one = np.array([world.overlapping(p.reshape(1, 3))[0] for p in poses])
    assert 0 < one_by_one.sum() < len(poses)  # Both answers occur.
    deep = [o for o in arena.obstacles if o.contains(*_centre(o))]
    assert deep
    assert world.overlapping(np.array([[*_centre(deep[0]), 0.0]] * 3)).all()
    np.testing.assert_array_equal(world.overlapping(poses), one_by_one)


def _centre(obstacle) -> tuple[float, float]:
    if hasattr(obstacle, "center_m"):
        return tuple(obstacle.center_m)
    v = obstacle.vertices()
    return (sum(p[0] for p in v) / len(v), sum(p[1] for p in v) / len(v))
