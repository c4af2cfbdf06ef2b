"""The MuJoCo engine (cfql.sim.mujoco): its model of every arena, its readings against the
kernel's, its contacts, its parameters, determinism and the free-space manoeuvres."""

from __future__ import annotations

import math
import os
import pickle
import subprocess
import sys
import textwrap
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from cfql.benchmark.generate import generate  # noqa: E402
from cfql.errors import InputError  # noqa: E402
from cfql.sim import SimParams, World, load_arena, make_world, write_mjcf  # noqa: E402
from cfql.sim.arena import Polygon  # noqa: E402
from cfql.sim.manoeuvres import MANOEUVRES, run_manoeuvre  # noqa: E402
from cfql.sim.mujoco import MujocoParams, MujocoWorld, arena_mjcf, convex_pieces  # noqa: E402

from .helpers import ARENAS, free_poses  # noqa: E402

SHIPPED = sorted(p.stem for p in ARENAS.glob("*.toml"))
ROOT = Path(__file__).resolve().parents[2]
#: Robots per MujocoWorld in the large comparisons (each MjData holds about 0.5 MB).
BATCH = 250


def _arena(name: str):
    if name == "generated":
        return generate(3, "high", 1.0)[1]
    return load_arena(ARENAS / f"{name}.toml")


def _rng(seed: int | None, offset: int) -> np.random.Generator | None:
    return None if seed is None else np.random.default_rng(seed + offset)


def _readings_both(arena, poses: np.ndarray, params: SimParams, seed: int | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Readings of MujocoWorld and World at the same poses (MujocoWorld's own poses), batch by
    batch; with a seed, both draw their noise from generators of that seed."""
    mj_out, cf_out = [], []
    for b in range(0, len(poses), BATCH):
        q = poses[b:b + BATCH]
        mw = MujocoWorld(arena, len(q), params, rng=_rng(seed, b))
        mw.reset(q)
        w = World(arena, len(q), params, rng=_rng(seed, b))
        w.reset(mw.poses)
        mj_out.append(mw.sense())
        cf_out.append(w.sense())
    return np.vstack(mj_out), np.vstack(cf_out)


@pytest.mark.parametrize("name", SHIPPED)
def test_static_readings_equal_the_kernels_at_1000_poses(name: str) -> None:
    arena = load_arena(ARENAS / f"{name}.toml")
    rng = np.random.default_rng(11)
    # Half anywhere, half within 5 cm of a wall or obstacle, so the IR sensors see something.
    poses = np.vstack([free_poses(arena, 500, rng), free_poses(arena, 500, rng, near=0.05)])
    got, want = _readings_both(arena, poses, SimParams.noiseless())
    assert (want[:, :2] > 0).any(), "no pose sees anything: the test would prove nothing"
    assert np.count_nonzero(got != want) == 0, np.argwhere(got != want)[:5]


def test_static_readings_equal_with_noise_and_several_rays() -> None:
    arena = _arena("generated")
    rng = np.random.default_rng(5)
    poses = np.vstack([free_poses(arena, 150, rng), free_poses(arena, 350, rng, near=0.05)])
    for params in (SimParams(), replace(SimParams.noiseless(), ir_rays=3),
                   replace(SimParams(), ir_rays=5, ir_aperture_rad=1.0)):
        got, want = _readings_both(arena, poses, params, seed=2)
        assert np.array_equal(got, want), (params.ir_rays, np.argwhere(got != want)[:5])


@pytest.mark.parametrize("name", [*SHIPPED, "generated"])
def test_the_model_loads_and_no_start_touches_anything(name: str) -> None:
    arena = _arena(name)
    model = mujoco.MjModel.from_xml_string(arena_mjcf(arena))
    pieces = sum(len(convex_pieces(o.vertices())) if isinstance(o, Polygon) else 1
                 for o in arena.obstacles)
    # floor, 4 walls, the obstacles' pieces, chassis, 2 casters, 2 wheels
    assert model.ngeom == 1 + 4 + pieces + 5
    world = MujocoWorld(arena, 1, SimParams.noiseless())
    for k in range(len(arena.starts)):
        world.reset_to_start(k)
        assert not world.chassis_touching(0), f"start {k} is inside something"
        x, y, th = world.poses[0]
        assert (x, y) == pytest.approx(arena.starts[k][:2], abs=1e-12)
        assert math.remainder(th - arena.starts[k][2], 2 * math.pi) == pytest.approx(0, abs=1e-12)


@pytest.mark.parametrize("name", ["reference", "cluttered", "generated"])
def test_mujoco_contacts_agree_with_the_kernels_overlap_test(name: str) -> None:
    """Bodies within 2 mm of touching: MuJoCo's contact test and the kernel's overlap test
    agree on every pose, so the prisms are the arena's shapes."""
    arena = _arena(name)
    rng = np.random.default_rng(3)
    r = SimParams().robot_radius_m
    out: list[tuple[float, float, float]] = []
    while len(out) < 500:
        x, y = rng.uniform(r, arena.width_m - r), rng.uniform(r, arena.height_m - r)
        if 0 < abs(arena.clearance(x, y) - r) < 2e-3:
            out.append((x, y, rng.uniform(-math.pi, math.pi)))
    q = np.array(out)
    world = MujocoWorld(arena, len(q), SimParams.noiseless())
    world.place(np.arange(len(q)), q)
    touching = np.array([world.chassis_touching(i) for i in range(len(q))])
    overlap = world.overlapping(q)
    assert 50 < overlap.sum() < len(q) - 50
    assert np.array_equal(touching, overlap)


def _area(pts) -> float:
    return 0.5 * abs(sum(pts[i][0] * pts[(i + 1) % len(pts)][1]
                         - pts[(i + 1) % len(pts)][0] * pts[i][1] for i in range(len(pts))))


def _is_convex(pts) -> bool:
    n = len(pts)
    cross = [(pts[(k + 1) % n][0] - pts[k][0]) * (pts[(k + 2) % n][1] - pts[k][1])
             - (pts[(k + 1) % n][1] - pts[k][1]) * (pts[(k + 2) % n][0] - pts[k][0])
             for k in range(n)]
    return all(c >= 0 for c in cross)


def test_convex_pieces_cover_a_polygon_exactly() -> None:
    square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    assert len(convex_pieces(square)) == 1
    ell = [(0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0)]
    cw_star = list(reversed([(math.cos(a) * r, math.sin(a) * r) for a, r in zip(
        np.linspace(0, 2 * math.pi, 10, endpoint=False), [1, 0.4] * 5, strict=True)]))
    for poly in (ell, cw_star):
        pieces = convex_pieces(poly)
        assert len(pieces) >= 2
        assert all(_is_convex(p) for p in pieces)
        assert sum(_area(p) for p in pieces) == pytest.approx(_area(poly), rel=1e-12)


@pytest.mark.parametrize("field,value", [("body_mass_kg", -0.07), ("wheel_friction", math.nan),
                                         ("motor_kv", math.inf), ("substeps", 0),
                                         ("caster_friction", 0.0), ("integrator", "leapfrog"),
                                         ("com_offset_m", 0.05), ("caster_clearance_m", -1e-3)])
def test_bad_parameters_raise_one_line_naming_the_field(field: str, value: object) -> None:
    with pytest.raises(ValueError) as info:
        MujocoParams(**{field: value})
    text = str(info.value)
    assert f"MujocoParams.{field}" in text and "\n" not in text


def test_the_model_takes_its_values_from_the_parameters() -> None:
    mp = MujocoParams(body_mass_kg=0.05, wheel_friction=0.8, substeps=8, motor_kv=0.01,
                      motor_torque_limit_nm=0.004, com_offset_m=0.003)
    model = mujoco.MjModel.from_xml_string(arena_mjcf(_arena("open"), SimParams(), mp))
    assert model.body_subtreemass[1] == pytest.approx(mp.total_mass_kg, rel=1e-12)
    assert model.opt.timestep == pytest.approx(SimParams().dt_s / 8, rel=1e-12)
    wheel = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "wheel_left")
    assert model.geom_friction[wheel][0] == 0.8
    assert model.actuator_gainprm[0][0] == 0.01
    assert list(model.actuator_forcerange[0]) == [-0.004, 0.004]
    # The centre of mass is off the axle by the chassis' share of the offset.
    assert model.body_ipos[1][0] == pytest.approx(0.003 * 0.05 / (0.05 + 0.002), rel=1e-12)


def test_parameters_that_do_not_fit_the_body_are_refused() -> None:
    arena = _arena("open")
    with pytest.raises(ValueError, match="MujocoParams.caster_offset_m"):
        arena_mjcf(arena, SimParams(), MujocoParams(caster_offset_m=0.027))
    with pytest.raises(ValueError, match="MujocoParams.sensor_height_m"):
        MujocoParams(sensor_height_m=0.04)


def _drive(world, steps: int, seed: int) -> tuple[list, list, list]:
    rng = np.random.default_rng(seed)
    reads, poses, hits = [world.sense()], [world.poses], []
    for _ in range(steps):
        wheels = rng.integers(20, 101, size=(world.n_robots, 2))
        hits.append(world.step(wheels))
        reads.append(world.sense())
        poses.append(world.poses)
    return reads, poses, hits


#: Poses a few centimetres from walls, heading towards them.
NEAR_WALLS = [[0.06, 0.5, math.pi], [0.5, 0.05, -0.5 * math.pi], [0.95, 0.95, 0.25 * math.pi]]


def test_same_seed_same_readings_and_poses_bit_for_bit() -> None:
    arena = _arena("reference")
    runs = []
    for _ in range(2):
        world = MujocoWorld(arena, 3, SimParams(), rng=np.random.default_rng(9))
        world.reset(NEAR_WALLS)
        runs.append(_drive(world, 120, seed=4))
    for a, b in zip(*runs, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert sum(h.sum() for h in runs[0][2]) > 0, "no collision: the run proves too little"
    other = MujocoWorld(arena, 3, SimParams(), rng=np.random.default_rng(10))
    other.reset(NEAR_WALLS)
    assert not np.array_equal(_drive(other, 120, seed=4)[1][-1], runs[0][1][-1])


def test_a_pickled_world_goes_on_exactly_as_the_original() -> None:
    arena = _arena("reference")
    world = MujocoWorld(arena, 3, SimParams(), rng=np.random.default_rng(1))
    world.reset(NEAR_WALLS)
    _drive(world, 30, seed=2)
    copy = pickle.loads(pickle.dumps(world))
    a, b = _drive(world, 40, seed=3), _drive(copy, 40, seed=3)
    for x, y in zip(a, b, strict=True):
        assert all(np.array_equal(u, v) for u, v in zip(x, y, strict=True))
    assert np.array_equal(world.collisions, copy.collisions)


def test_driving_into_a_wall_is_a_collision_and_free_driving_is_not() -> None:
    arena = _arena("open")
    world = MujocoWorld(arena, 2, SimParams.noiseless())
    world.reset([[0.5, 0.5, 0.0], [0.1, 0.5, math.pi]])
    hits = np.array([world.step([[80, 80], [80, 80]]) for _ in range(60)])
    assert not hits[:, 0].any()
    assert hits[:, 1].any() and world.collisions[1] == hits[:, 1].sum()
    # The body stays out of the wall (soft contacts sink it by well under a millimetre).
    assert world.poses[1, 0] > SimParams().robot_radius_m - 1e-3
    ir = world.sense()[1, :2]
    assert (ir > 800).all()


@pytest.mark.parametrize("name", ["free_forward", "free_pivot", "free_spin", "wall_spin"])
def test_free_manoeuvres_agree_with_the_kernel(name: str) -> None:
    """Away from contacts both engines drive the same kinematics: within 0.3 rad of turn and
    2 cm of path over 64 steps (the contact manoeuvres differ; docs/mujoco.md)."""
    m = MANOEUVRES[name]()
    kernel = run_manoeuvre(m)
    physics = run_manoeuvre(m, make_world=lambda a, p, rng: MujocoWorld(a, 1, p, rng))
    assert abs(kernel.turn_rad - physics.turn_rad) <= 0.3
    assert abs(kernel.path_m - physics.path_m) <= 0.02
    assert kernel.collided_steps == physics.collided_steps == 0


def _mujoco_run(name: str, **physics: float):  # noqa: ANN202 - the manoeuvre's Outcome
    mp = replace(MujocoParams(), **physics)
    return run_manoeuvre(MANOEUVRES[name](),
                         make_world=lambda a, p, rng: MujocoWorld(a, 1, p, rng, mujoco_params=mp))


def test_a_grippier_chassis_grinds_less_round_a_wall() -> None:
    """Pivoting with the nose on a wall, the body turns only as far as its chassis slides on the
    wall: more chassis friction, less turn (the contact sweep of bench/bench_mujoco.py)."""
    slippery, default, grippy = (_mujoco_run("wall_pivot", body_friction=f).turn_rad
                                 for f in (0.15, 0.3, 1.0))
    assert slippery > default > grippy + 0.2
    assert grippy < 0.3  # Within the comparison's 0.3 rad of the kernel's stop.


def test_driven_into_a_wall_at_45_degrees_the_body_squares_up() -> None:
    """Forward into a wall at 45 degrees, MuJoCo's body turns towards the wall's normal (it
    faces the wall, heading pi) and its centre moves along the wall, even with the chassis'
    friction above tan 45 degrees: the tyres slip sideways as the body pivots about its contact.
    The kernel's rigid rule stops it (docs/mujoco.md, "Why the contact manoeuvres differ")."""
    m = MANOEUVRES["wall_forward_45"]()
    for friction in (0.3, 1.5):
        world = MujocoWorld(m.arena, 1, SimParams.noiseless(), None,
                            mujoco_params=replace(MujocoParams(), body_friction=friction))
        world.reset(np.array([m.start]))
        for _ in range(m.steps):
            world.step(np.array([m.wheels], dtype=np.int16))
        x, y, heading = world.poses[0]
        off_normal = abs(math.remainder(heading - math.pi, 2 * math.pi))
        assert off_normal < 0.25 * math.pi - 0.4  # Was 45 degrees off; turned > 0.4 rad.
        assert m.start[1] - y > 0.015  # Moved along the wall, the heading's way (-y).
        assert abs(x - m.start[0]) < 2e-3  # And stayed at it.
    kernel = run_manoeuvre(m)
    assert kernel.turn_rad == 0.0 and kernel.path_m < 2e-3

def test_engines_by_name_and_the_written_model(tmp_path: Path) -> None:
    arena = _arena("reference")
    assert isinstance(make_world("cfql", arena, 2, SimParams.noiseless()), World)
    assert isinstance(make_world("mujoco", arena, 2, SimParams.noiseless()), MujocoWorld)
    with pytest.raises(ValueError, match="engine must be one of cfql, mujoco"):
        make_world("webots", arena)
    out = tmp_path / "ref.xml"
    text = write_mjcf(arena, out)
    assert out.read_text() == text == arena_mjcf(arena)
    mujoco.MjModel.from_xml_path(str(out))
    with pytest.raises(InputError, match=str(tmp_path)):
        write_mjcf(arena, tmp_path)  # A folder: refused, nothing written.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ref.xml"]


def test_a_missing_mujoco_names_the_extra() -> None:
    prog = textwrap.dedent("""
        import sys
        sys.modules["mujoco"] = None
        from cfql._optional import DependencyNotInstalled
        from cfql.sim import load_arena, make_world
        arena = load_arena("arenas/open.toml")
        try:
            make_world("mujoco", arena)
        except DependencyNotInstalled as exc:
            print(exc)
    """)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    res = subprocess.run([sys.executable, "-c", prog], capture_output=True, text=True, env=env,
                         cwd=str(ROOT), check=False)
    assert res.returncode == 0, res.stderr
    assert "pip install 'cfql[mujoco]'" in res.stdout
