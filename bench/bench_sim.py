"""Simulator throughput: single-robot steps/s, batched robot-steps/s, and IR-SIM side by side.

One "step" is what a control cycle costs the simulator: ``World.sense()`` (2 IR ray casts,
2 light sensors with occlusion) plus ``World.step()`` (kinematics + collision test), the
controller excluded. Figures are medians of several repeats (9 by default, each running at least
``--min-time`` = 0.5 s, so clock and scheduler noise average out), printed with their spread
(min .. max over the repeats), on the reference arena. The
batch is also timed with the fused ``World.step_sense`` call and with several rays per IR
sensor (``--rays``, Webots ``numberOfRays``), and for each ray count it reports how many
collisions happen with both IR readings 0 (or "far", <= 100) just before: contacts the
sensors did not see coming. The cost of the contact rule is timed with most robots pressed
against something (``bench_contacts``: forward-biased commands without a controller), on
``--contact-arena`` (default the cluttered arena) and on the reference arena.

When the optional ``ir-sim`` package is installed (``pip install ir-sim``, extra
``bench``), the same run also times IR-SIM on the equivalent scene: the same walls and
obstacles, one differential-drive robot of the same radius, a 2-beam 2D lidar
(+-30 degrees, the IR range), headless, 32 ms steps.

Usage::

    python bench/bench_sim.py [--arena arenas/reference.toml] [--repeats 9] [--min-time 0.5]
                              [--rays 1 3 5] [--contact-arena arenas/cluttered.toml]
                              [--compare-kernel OTHER_KERNEL.so | --compare-commit REV]
                              [--json OUT]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from typing import Any

# NumPy's OpenBLAS threads spin on a core after any BLAS call; keep them off the
# cores this benchmark measures.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from cfql.sim._kernel import lib  # noqa: E402

from cfql.sim import Cylinder, SimParams, World, load_arena  # noqa: E402


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _spread(rates: list[float]) -> dict[str, float]:
    """Median, min, max and relative spread ((max - min) / median) of repeated rates."""
    med = statistics.median(rates)
    return {"median": med, "min": min(rates), "max": max(rates),
            "spread": (max(rates) - min(rates)) / med if med else 0.0, "repeats": len(rates)}


#: Rates of every repeat of the last bench_single / bench_batch call (for the spread).
LAST: dict[str, list[float]] = {"rates": [], "cpu_rates": []}


def bench_single(arena: Any, params: SimParams, steps: int, repeats: int,
                 min_time: float = 0.0) -> float:
    """Median steps/s of one robot (sense + step per control cycle, Python call included).

    Each repeat runs blocks of ``steps`` cycles until at least ``min_time`` seconds passed.
    """
    rates = []
    wheels = np.array([[-30, 30], [50, 50], [30, -30]], dtype=np.int16)
    cmd = [wheels[i % 3:i % 3 + 1] for i in range(steps)]
    for r in range(repeats):
        world = World(arena, 1, params, rng=np.random.default_rng(r))
        world.reset_to_start(0)
        done, t0 = 0, time.perf_counter()
        while True:
            for c in cmd:
                world.sense()
                world.step(c)
            done += steps
            elapsed = time.perf_counter() - t0
            if elapsed >= min_time:
                break
        rates.append(done / elapsed)
    LAST["rates"], LAST["cpu_rates"] = rates, []
    return statistics.median(rates)


def bench_batch(arena: Any, params: SimParams, n: int, steps: int, repeats: int,
                threads: int = 1, fused: bool = False, min_time: float = 0.0) -> float:
    """Median robot-steps/s of a batch of n robots (one sense + one step call per cycle, or
    one ``step_sense`` call with ``fused``); each repeat runs blocks of ``steps`` cycles until
    at least ``min_time`` seconds passed."""
    rng = np.random.default_rng(0)
    world = World(arena, n, params, rng=np.random.default_rng(1), threads=threads)
    world.reset_to_start(rng.integers(len(arena.starts), size=n))
    cmds = rng.integers(-100, 101, size=(16, n, 2)).astype(np.int16)
    for i in range(20):  # Warm up (spreads the robots out).
        world.sense()
        world.step(cmds[i % 16])
    rates, cpu_rates = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        done = 0
        while True:
            if fused:
                for i in range(steps):
                    world.step_sense(cmds[i % 16])
            else:
                for i in range(steps):
                    world.sense()
                    world.step(cmds[i % 16])
            done += steps
            elapsed = time.perf_counter() - t0
            if elapsed >= min_time:
                break
        rates.append(n * done / elapsed)
        cpu_rates.append(n * done / (time.process_time() - c0))
    LAST["rates"], LAST["cpu_rates"] = rates, cpu_rates
    if threads == 1:
        # Robot-steps per CPU-second of this process: on a shared machine this is less
        # affected by other processes than wall-clock time (for 1 thread only).
        bench_batch.last_cpu_rate = statistics.median(cpu_rates)  # type: ignore[attr-defined]
    return statistics.median(rates)


def bench_contacts(arena: Any, params: SimParams, n: int, steps: int, repeats: int,
                   min_time: float = 0.0, warmup: int = 100) -> tuple[float, float, float]:
    """The cost of contacts: robots driving into walls and obstacles, 1 thread.

    n robots start from random free poses and drive forward-biased commands (wheels
    60 +- 45 units, 16 draws cycled) with no controller, so after ``warmup`` steps most of
    them are pressed against something and every such step is a contact the kernel resolves.
    Returns (median robot-steps/s of sense + step, the same per CPU-second, share of the
    timed robot-steps that collided).
    """
    rng = np.random.default_rng(3)
    world = World(arena, n, params, rng=np.random.default_rng(4))
    poses = []
    while len(poses) < n:
        x, y = rng.uniform(0.03, arena.width_m - 0.03), rng.uniform(0.03, arena.height_m - 0.03)
        if arena.clearance(x, y) > params.robot_radius_m + 0.002:
            poses.append((x, y, rng.uniform(-np.pi, np.pi)))
    world.reset(np.array(poses))
    cmds = (60 + rng.integers(-45, 46, size=(16, n, 2))).astype(np.int16)
    for i in range(warmup):
        world.sense()
        world.step(cmds[i % 16])
    rates, cpu_rates = [], []
    hits = done_all = 0
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        done = 0
        while True:
            for i in range(steps):
                world.sense()
                hits += int(world.step(cmds[i % 16]).sum())
            done += steps
            elapsed = time.perf_counter() - t0
            if elapsed >= min_time:
                break
        rates.append(n * done / elapsed)
        cpu_rates.append(n * done / max(time.process_time() - c0, 1e-9))
        done_all += n * done
    LAST["rates"], LAST["cpu_rates"] = rates, cpu_rates
    return statistics.median(rates), statistics.median(cpu_rates), hits / max(done_all, 1)


def load_kernel(path: str) -> Any:
    """Another build of the compiled kernel (a ``_kernel*.so`` file, e.g. built from an older
    commit), loaded as a module of its own beside the installed one."""
    import importlib.machinery
    import importlib.util

    loader = importlib.machinery.ExtensionFileLoader("cfql.sim._kernel", path)
    spec = importlib.util.spec_from_file_location("cfql.sim._kernel", path, loader=loader)
    if spec is None:
        raise ValueError(f"{path}: not a loadable kernel")
    saved = sys.modules.pop("cfql.sim._kernel", None)
    try:
        mod = importlib.util.module_from_spec(spec)
        loader.exec_module(mod)
    finally:
        if saved is not None:
            sys.modules["cfql.sim._kernel"] = saved
    return mod


def build_kernel_at(rev: str, out_dir: str) -> str:
    """The kernel of git revision ``rev`` (its kernel.c, kernel.h and _build_kernel.py, so its
    own compiler flags), built in ``out_dir``; returns the path of the built module."""
    import glob
    import subprocess

    root = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    sim = os.path.join(out_dir, "src", "cfql", "sim")
    os.makedirs(sim, exist_ok=True)
    for name in ("kernel.c", "kernel.h", "_build_kernel.py"):
        text = subprocess.run(["git", "-C", root, "show", f"{rev}:src/cfql/sim/{name}"],
                              capture_output=True, check=True).stdout
        with open(os.path.join(sim, name), "wb") as f:
            f.write(text)
    # The build script's source paths are relative to the tree it sits in: build from there.
    code = ("import importlib.util as u; s = u.spec_from_file_location('b', "
            "'src/cfql/sim/_build_kernel.py'); m = u.module_from_spec(s); "
            "s.loader.exec_module(m); m.ffibuilder.compile(tmpdir='.')")
    subprocess.run([sys.executable, "-c", code], cwd=out_dir, check=True, capture_output=True)
    built = glob.glob(os.path.join(out_dir, "cfql", "sim", "_kernel*.so"))
    if not built:
        raise RuntimeError(f"building the kernel of {rev} gave no module")
    return built[0]


def compare_kernels(other: Any, timed: dict[str, Any], repeats: int
                    ) -> dict[str, dict[str, float]]:
    """Each timed figure with the installed kernel and with ``other``, alternating repeat by
    repeat in this one process (so load from other processes hits both alike).

    ``timed`` maps a name to a function of no argument returning robot-steps/s; the kernel a
    World uses is the module ``cfql.sim._kernel`` at the time it is built. Returns per name
    the medians of both and the median of the per-repeat ratios installed / other.
    """
    mine = sys.modules["cfql.sim._kernel"]
    out = {}
    for name, run in timed.items():
        a, b = [], []
        for _ in range(repeats):
            for mod, rates in ((mine, a), (other, b)):
                sys.modules["cfql.sim._kernel"] = mod
                try:
                    rates.append(run())
                finally:
                    sys.modules["cfql.sim._kernel"] = mine
        out[name] = {"installed": statistics.median(a), "other": statistics.median(b),
                     "ratio": statistics.median(x / y for x, y in zip(a, b, strict=True))}
    return out


def blind_contacts(arena: Any, params: SimParams, n: int = 1024, steps: int = 400
                   ) -> tuple[float, float, int]:
    """How often the IR sensors miss what the robot then bumps into.

    n robots drive forward-biased random commands (wheels 60 +- 45 units, a fresh draw each
    step) from random free poses, noise on. For every new contact (a collision event after a
    step without one), the readings sensed just before that step are looked at. Returns
    (share of contacts with both IR readings 0, share with both <= 100, i.e. "far" for the
    paper's controller, number of contacts).
    """
    rng = np.random.default_rng(3)
    world = World(arena, n, params, rng=np.random.default_rng(4))
    poses = []
    while len(poses) < n:
        x, y = rng.uniform(0.03, arena.width_m - 0.03), rng.uniform(0.03, arena.height_m - 0.03)
        if arena.clearance(x, y) > params.robot_radius_m + 0.005:
            poses.append((x, y, rng.uniform(-np.pi, np.pi)))
    world.reset(np.array(poses))
    zero = far = total = 0
    readings = world.sense()
    before = np.zeros(n, dtype=bool)
    for _ in range(steps):
        wheels = (60 + rng.integers(-45, 46, size=(n, 2))).astype(np.int16)
        hit, after = world.step_sense(wheels)
        onset = hit & ~before  # A new contact, not a robot still pressed against a wall.
        ir = readings[onset, :2]
        zero += int((ir.max(axis=1) == 0).sum())
        far += int((ir.max(axis=1) <= 100).sum())
        total += int(onset.sum())
        readings, before = after, hit
    return zero / max(total, 1), far / max(total, 1), total


def irsim_world_yaml(arena: Any, params: SimParams) -> str:
    """An IR-SIM world file equivalent to the arena (walls as line strings)."""
    w, h = arena.width_m, arena.height_m
    x, y, th = arena.starts[0]
    beam = math.radians(abs(params.ir_angles_deg[0] - params.ir_angles_deg[1]))
    lines = [
        "world:",
        f"  height: {h}", f"  width: {w}", f"  step_time: {params.dt_s}",
        f"  sample_time: {params.dt_s}", "  offset: [0, 0]", "  collision_mode: 'stop'",
        "  control_mode: 'auto'",
        "robot:",
        "  - kinematics: {name: 'diff'}",
        f"    shape: {{name: 'circle', radius: {params.robot_radius_m}}}",
        f"    state: [{x}, {y}, {th}, 0]",
        f"    goal: [{arena.light_position_m[0]}, {arena.light_position_m[1]}, 0]",
        "    vel_max: [0.1, 4.0]",
        "    sensors:",
        "      - type: 'lidar2d'",
        "        range_min: 0",
        f"        range_max: {params.robot_radius_m + params.ir_range_m}",
        f"        angle_range: {beam}",
        "        number: 2",
        "        noise: False",
        "obstacle:",
        "  - shape: {name: 'linestring', vertices: "
        f"[[0, 0], [{w}, 0], [{w}, {h}], [0, {h}], [0, 0]]}}",
        "    state: [0, 0, 0]",
    ]
    for o in arena.obstacles:
        if isinstance(o, Cylinder):
            lines += [f"  - shape: {{name: 'circle', radius: {o.radius_m}}}",
                      f"    state: [{o.center_m[0]}, {o.center_m[1]}, 0]"]
        else:
            verts = ", ".join(f"[{vx:.6f}, {vy:.6f}]" for vx, vy in o.vertices())
            lines += [f"  - shape: {{name: 'polygon', vertices: [{verts}]}}",
                      "    state: [0, 0, 0]"]
    return "\n".join(lines) + "\n"


def bench_irsim(arena: Any, params: SimParams, steps: int, repeats: int) -> float | None:
    """Median IR-SIM steps/s on the equivalent scene, or None when ir-sim is missing."""
    try:
        import irsim
    except ImportError:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "world.yaml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(irsim_world_yaml(arena, params))
        rates = []
        for _ in range(repeats):
            env = irsim.make(path, display=False, headless=True, log_level="ERROR", seed=0)
            action = [np.array([[0.04], [0.3]])]
            env.step(action)
            t0 = time.perf_counter()
            for _ in range(steps):
                env.step(action)
            rates.append(steps / (time.perf_counter() - t0))
            scan = env.robot.get_lidar_scan()
            assert len(scan["ranges"]) == 2, "IR-SIM scene must have a 2-beam lidar"
    return statistics.median(rates)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arena", default=os.path.join(os.path.dirname(__file__), "..",
                                                    "arenas", "reference.toml"))
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--min-time", type=float, default=0.5,
                    help="seconds each repeat runs at least (default 0.5): short runs are "
                    "dominated by clock and scheduler noise")
    ap.add_argument("--single-steps", type=int, default=20000)
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--batch-steps", type=int, default=100)
    ap.add_argument("--irsim-steps", type=int, default=400)
    ap.add_argument("--rays", type=int, nargs="*", default=[1, 3, 5],
                    help="IR rays per sensor to time the batch with (default 1 3 5)")
    ap.add_argument("--blind-steps", type=int, default=400,
                    help="steps of the blind-contact count (default 400)")
    ap.add_argument("--contact-arena", default=os.path.join(os.path.dirname(__file__), "..",
                                                            "arenas", "cluttered.toml"),
                    help="arena of the contact figures (default arenas/cluttered.toml)")
    ap.add_argument("--compare-kernel", metavar="SO",
                    help="also time another build of the kernel (cfql/sim/_kernel*.so built "
                    "from another commit) against the installed one, alternating in one "
                    "process: batch of --batch robots, noise on, 1 thread, on the reference "
                    "arena and in contacts on --contact-arena")
    ap.add_argument("--compare-commit", metavar="REV",
                    help="like --compare-kernel, with the kernel of git revision REV built "
                    "into a temporary folder (its own sources and compiler flags)")
    ap.add_argument("--json", help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    arena = load_arena(args.arena)
    contact_arena = load_arena(args.contact_arena)
    noisy, clean = SimParams(), SimParams.noiseless()
    res: dict[str, Any] = {
        "arena": arena.name, "machine": f"{_cpu_name()}, {os.cpu_count()} logical CPUs",
        "python": sys.version.split()[0], "kernel_threads": int(lib.cfql_sim_threads()),
        "repeats": args.repeats,
    }
    spread: dict[str, dict[str, float]] = {}
    res["spread"] = spread
    mt = args.min_time
    res["min_time_s"] = mt
    res["single_steps_per_s"] = bench_single(arena, noisy, args.single_steps, args.repeats, mt)
    spread["single_steps_per_s"] = _spread(LAST["rates"])
    res["single_steps_per_s_noiseless"] = bench_single(arena, clean, args.single_steps,
                                                       args.repeats, mt)
    spread["single_steps_per_s_noiseless"] = _spread(LAST["rates"])
    res["batch_robots"] = args.batch
    res["load_average_start"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    threads = [1, 2] if lib.cfql_sim_threads() > 1 else [1]
    for t in threads:
        res[f"batch_robot_steps_per_s_threads{t}"] = bench_batch(
            arena, noisy, args.batch, args.batch_steps, args.repeats, t, min_time=mt)
        spread[f"batch_robot_steps_per_s_threads{t}"] = _spread(LAST["rates"])
        if t == 1:
            spread["batch_robot_steps_per_cpu_s"] = _spread(LAST["cpu_rates"])
            res["batch_robot_steps_per_cpu_s"] = bench_batch.last_cpu_rate  # type: ignore
        res[f"batch_robot_steps_per_s_noiseless_threads{t}"] = bench_batch(
            arena, clean, args.batch, args.batch_steps, args.repeats, t, min_time=mt)
        spread[f"batch_robot_steps_per_s_noiseless_threads{t}"] = _spread(LAST["rates"])
        if t == 1:
            res["batch_robot_steps_per_cpu_s_noiseless"] = bench_batch.last_cpu_rate  # type: ignore
    res["batch_robot_steps_per_s_step_sense"] = bench_batch(
        arena, noisy, args.batch, args.batch_steps, args.repeats, 1, fused=True, min_time=mt)
    spread["batch_robot_steps_per_s_step_sense"] = _spread(LAST["rates"])
    # Several rays per IR sensor (Webots numberOfRays), default aperture, noise on, 1 thread.
    for rays in args.rays:
        res[f"batch_robot_steps_per_s_ir_rays{rays}"] = bench_batch(
            arena, replace(noisy, ir_rays=rays), args.batch, args.batch_steps, args.repeats, 1,
            min_time=mt)
        spread[f"batch_robot_steps_per_s_ir_rays{rays}"] = _spread(LAST["rates"])
        res[f"batch_robot_steps_per_cpu_s_ir_rays{rays}"] = bench_batch.last_cpu_rate  # type: ignore
    # Contacts: most robots pressed against something (the contact rule's cost), on the
    # contact arena and on the reference arena, noise on, 1 thread.
    for key, a in (("contact_arena", contact_arena), ("reference", arena)):
        rate, cpu, share = bench_contacts(a, noisy, args.batch, args.batch_steps, args.repeats,
                                          mt)
        res[f"contacts_{key}_robot_steps_per_s"] = rate
        res[f"contacts_{key}_robot_steps_per_cpu_s"] = cpu
        res[f"contacts_{key}_collided_share"] = share
        spread[f"contacts_{key}_robot_steps_per_s"] = _spread(LAST["rates"])
    for rays in args.rays:
        res[f"blind_contacts_ir_rays{rays}"] = blind_contacts(
            arena, replace(noisy, ir_rays=rays), args.batch, args.blind_steps)
    build_dir = None
    if args.compare_commit:
        build_dir = tempfile.TemporaryDirectory()
        args.compare_kernel = build_kernel_at(args.compare_commit, build_dir.name)
    if args.compare_kernel:
        other = load_kernel(args.compare_kernel)

        def contact_rate() -> float:
            return bench_contacts(contact_arena, noisy, args.batch, args.batch_steps, 1, mt)[1]

        def batch_rate() -> float:
            bench_batch(arena, noisy, args.batch, args.batch_steps, 1, 1, min_time=mt)
            return bench_batch.last_cpu_rate  # type: ignore[attr-defined]

        timed = {"batch_per_cpu_s": batch_rate, "contacts_per_cpu_s": contact_rate}
        res["compare_kernel"] = {"path": args.compare_commit or args.compare_kernel,
                                 **compare_kernels(other, timed, args.repeats)}
    res["load_average"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    res["irsim_steps_per_s"] = bench_irsim(arena, noisy, args.irsim_steps, args.repeats)

    print(f"machine: {res['machine']}; Python {res['python']}; OpenMP threads available "
          f"{res['kernel_threads']}; load average {res['load_average_start']} at the start, "
          f"{res['load_average']} at the end; median of {args.repeats} repeats of >= {mt} s")
    print(f"single robot (noise on):          {res['single_steps_per_s']:12,.0f} steps/s")
    print(f"single robot (noise off):         {res['single_steps_per_s_noiseless']:12,.0f} "
          "steps/s")
    for t in threads:
        for key, label in (("", "noise on"), ("_noiseless", "noise off")):
            v = res[f"batch_robot_steps_per_s{key}_threads{t}"]
            print(f"batch of {args.batch}, {t} thread(s), {label}: {v:12,.0f} robot-steps/s")
    for key, label in (("", "noise on"), ("_noiseless", "noise off")):
        v = res[f"batch_robot_steps_per_cpu_s{key}"]
        print(f"batch of {args.batch}, 1 thread, {label}: {v:12,.0f} robot-steps per CPU-second")
    v = res["batch_robot_steps_per_s_step_sense"]
    print(f"batch of {args.batch}, 1 thread, noise on, step_sense: {v:12,.0f} robot-steps/s")
    for rays in args.rays:
        v = res[f"batch_robot_steps_per_s_ir_rays{rays}"]
        c = res[f"batch_robot_steps_per_cpu_s_ir_rays{rays}"]
        print(f"batch of {args.batch}, 1 thread, noise on, {rays} IR ray(s): "
              f"{v:12,.0f} robot-steps/s, {c:12,.0f} per CPU-second ({1e9 / c:.1f} CPU-ns "
              "per robot-step)")
    for key, label in (("contact_arena", contact_arena.name), ("reference", arena.name)):
        v = res[f"contacts_{key}_robot_steps_per_s"]
        c = res[f"contacts_{key}_robot_steps_per_cpu_s"]
        share = res[f"contacts_{key}_collided_share"]
        print(f"contacts ({label}, {100 * share:.1f} % of robot-steps collide), batch of "
              f"{args.batch}, 1 thread, noise on: {v:12,.0f} robot-steps/s, {c:12,.0f} per "
              "CPU-second")
    for rays in args.rays:
        zero, far, total = res[f"blind_contacts_ir_rays{rays}"]
        print(f"{rays} IR ray(s): of {total} new contacts, {100 * zero:.1f} % with both IR "
              f"readings 0 and {100 * far:.1f} % with both <= 100 just before")
    if "compare_kernel" in res:
        cmp = res["compare_kernel"]
        print(f"installed kernel against {cmp['path']} (alternating, robot-steps per "
              "CPU-second, medians):")
        for name in ("batch_per_cpu_s", "contacts_per_cpu_s"):
            d = cmp[name]
            print(f"  {name:20s} installed {d['installed']:12,.0f}  other {d['other']:12,.0f}"
                  f"  ratio {d['ratio']:.3f}")
    print("spread over the repeats ((max - min) / median):")
    for key, d in spread.items():
        print(f"  {key:45s} {d['min']:12,.0f} .. {d['max']:12,.0f}  ({100 * d['spread']:.1f} %)")
    if res["irsim_steps_per_s"] is None:
        print("IR-SIM: not installed (pip install ir-sim) - no side-by-side figure")
    else:
        ratio = res["single_steps_per_s"] / res["irsim_steps_per_s"]
        res["single_vs_irsim"] = ratio
        print(f"IR-SIM {_irsim_version()} (2 beams, headless): "
              f"{res['irsim_steps_per_s']:10,.0f} steps/s -> cfql single robot is "
              f"{ratio:.1f}x")
    if args.json:
        from cfql.fileio import atomic_write_json

        atomic_write_json(args.json, res)
    return 0


def _irsim_version() -> str:
    try:
        import irsim

        return str(irsim.__version__)
    except Exception:  # noqa: BLE001 - only used for a label
        return "?"


if __name__ == "__main__":
    sys.exit(main())
