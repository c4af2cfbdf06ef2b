#!/usr/bin/env python3
"""Run every cfql benchmark and write ``bench/results/mcu.json`` and ``host.json``.

    python3 bench/run_bench.py [--mcu-only] [--trace FILE] [--out DIR]
    python3 bench/run_bench.py --mcu-only --names cfql,controller_cfql --build DIR \
        --define CFQL_CFQL_DEGREE_BITS=3 --json FILE      # one option set
    python3 bench/run_bench.py --options                 # results/options.json only

MCU part (seconds, deterministic; :mod:`cfql.mcu.measure`): builds each benchmark firmware
(``bench/mcu/fw_NAME.c`` + ``fw_main.c`` + the core) with the AVR flags of
:mod:`cfql.mcu.targets` for each of its ``BENCH_MCUS`` at 16 MHz, runs it on simavr through
``bench/mcu/harness.c`` over the recorded trace, and reports per-step cycle counts, flash,
static RAM, the state size and the peak stack depth; the emulated MCU's outputs must equal
the host build's for the integer steps. A full run also measures the CFQL learner and
controller in each build profile of ``cfql.mcu.targets.PROFILES`` (``mcu.json``'s
``profiles``), whose outputs must equal the default's.

Host part: ns per step of the same step files compiled with the host ``gcc -O2`` (median of
repeats), ns per step through the Python bindings (``cfql.learners``) when they exist, and
whole-loop and simulator throughput from ``bench/bench_loop.py`` when it exists.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from cfql.fileio import atomic_write_bytes, atomic_write_json
from cfql.mcu import measure as M
from cfql.mcu import targets as T

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
BUILD = BENCH / "build"
DEFAULT_TRACE = M.DEFAULT_TRACE
RESULTS = BENCH / "results"
BenchError = M.BenchError
NAMES = M.NAMES
MCUS = T.BENCH_MCUS


#: Option sets whose cost the docs state (``--options``: ``bench/results/options.json``): each
#: is the defaults with these ``-D`` options, measured for the CFQL learner and controller.
OPTION_SETS: dict[str, tuple[str, ...]] = {
    "default": (),
    "no-spin": ("CFQL_CFQL_SPIN=0",),
    "q-bits-8": ("CFQL_CFQL_Q_BITS=8", "CFQL_Q_SHIFT=4"),
    "q-bits-8-size": ("CFQL_CFQL_Q_BITS=8", "CFQL_Q_SHIFT=4", *T.PROFILES["size"].defines),
    # The decay schedule compiled in and firing every 64 updates of the trace (the benchmark's
    # floors), so its longest step includes a decay.
    "schedule": ("CFQL_CFQL_SCHEDULE=1", "BENCH_CFQL_DECAY_PERIOD=64", "BENCH_CFQL_EPSILON_MIN=3",
                 "BENCH_CFQL_ALPHA_SHIFT_MAX=6"),
}
#: The figures of each option set, MCU and step in ``options.json``.
OPTION_KEYS = ("cycles_per_step_median", "cycles_per_step_max", "flash_bytes", "flash_bytes_net",
               "ram_bytes", "state_bytes", "stack_peak_bytes", "fits", "reason")


def option_costs(trace: Path, build: M.Build) -> dict[str, Any]:
    """The CFQL learner's and controller's figures with each of ``OPTION_SETS`` (each in its
    own folder under ``build.folder``), the content of ``options.json``."""
    out: dict[str, Any] = {"command": "python3 bench/run_bench.py --options",
                           "trace_sha256": M.sha256(trace)}
    for name, defines in OPTION_SETS.items():
        own = M.Build(build.folder / f"option_{name}", (*build.defines, *defines), build.lto,
                      build.mcus)
        res = M.mcu_bench(trace, M.PROFILE_NAMES, own)
        out[name] = {"defines": list(own.defines)}
        for mcu in build.mcus:
            out[name][mcu] = {n: {k: res[mcu][n][k] for k in OPTION_KEYS if k in res[mcu][n]}
                              for n in M.PROFILE_NAMES if n in res[mcu]}
    return out


def _run(cmd: list[str]) -> subprocess.CompletedProcess[str]:
    """Run ``cmd`` capturing text output; raise :class:`BenchError` on a non-zero exit."""
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-15:]
        raise BenchError(f"{' '.join(cmd)} failed ({proc.returncode}):\n" + "\n".join(tail))
    return proc


def mcu_bench(trace: Path, names: tuple[str, ...] = NAMES,
              build: M.Build | None = None) -> dict[str, Any]:
    """:func:`cfql.mcu.measure.mcu_bench` with the benchmark targets (``mcu.json``)."""
    result = M.mcu_bench(trace, names, build or M.Build(BUILD))
    result["targets"] = targets(result)
    return result


def tool_version(cmd: list[str]) -> str:
    """First line of a tool's version output, or "unavailable"."""
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, check=False).stdout
    except OSError:
        return "unavailable"
    return out.splitlines()[0].strip() if out else "unavailable"


def machine_info() -> dict[str, Any]:
    """The machine and tools the figures were measured with."""
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    simavr = tool_version(["dpkg-query", "-W", "-f=${Version}\n", "libsimavr-dev"])
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "os": platform.platform(),
        "python": platform.python_version(),
        "gcc": tool_version(["gcc", "--version"]),
        "avr_gcc": tool_version(["avr-gcc", "--version"]),
        "libsimavr": simavr,
        # Other work on a shared machine slows the host figures; this says how busy it was.
        "load_average_1min_at_start": round(os.getloadavg()[0], 2),
    }


def host_c_speed(trace: Path, build: M.Build,
                 names: tuple[str, ...] = NAMES) -> dict[str, Any]:
    """ns per step of each step file compiled for the host (bench/host/speed.c)."""
    M.make(build, *[build.folder / "host" / f"speed_{n}" for n in names])
    out = {}
    for name in names:
        proc = _run([str(build.folder / "host" / f"speed_{name}"), str(trace), "200000", "11"])
        out[name] = json.loads(proc.stdout)
    return out


def host_python_speed(trace: Path) -> dict[str, Any]:
    """ns per step through the Python bindings, or why it was not measured."""
    path = BENCH / "host" / "py_speed.py"
    try:
        spec = importlib.util.spec_from_file_location("py_speed", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except (OSError, ImportError, AssertionError) as exc:
        return {"skipped": f"bench/host/py_speed.py unavailable: {exc}"}
    return module.python_speed(trace)


def sim_throughput(robots: int = 256, steps: int = 200, repeat: int = 3) -> dict[str, Any]:
    """Whole-loop and simulator throughput from ``bench/bench_loop.py``'s ``run()``.

    Robot-steps per second of the whole loop (sense, controller batch step, world step), of
    the controller call alone and of the simulator calls alone; best of ``repeat`` runs.
    """
    if not (BENCH / "bench_loop.py").exists():
        return {"skipped": "bench/bench_loop.py does not exist"}
    try:  # bench/ is on sys.path: it is this script's folder.
        from bench_loop import run  # noqa: PLC0415
    except ImportError as exc:
        return {"skipped": f"bench/bench_loop.py cannot be imported: {exc}"}
    out: dict[str, Any] = {"robots": robots, "steps": steps, "best_of": repeat,
                           "arena": "arenas/reference.toml"}
    for agent in ("ql", "fql", "cfql"):
        total, ctrl, sim = min((run(agent, str(ROOT / "arenas" / "reference.toml"), robots,
                                    steps, 1000 * r) for r in range(repeat)),
                               key=lambda t: t[0])
        n = robots * steps
        out[agent] = {"loop_robot_steps_per_s": round(n / total),
                      "controller_robot_steps_per_s": round(n / ctrl),
                      "simulator_robot_steps_per_s": round(n / sim)}
    return out


def sim_only_throughput(repeats: int = 3) -> dict[str, Any]:
    """The simulator's own figures from ``bench/bench_sim.py --json`` (controller excluded)."""
    script = BENCH / "bench_sim.py"
    if not script.exists():
        return {"skipped": "bench/bench_sim.py does not exist"}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "sim.json"
        proc = subprocess.run([sys.executable, str(script), "--repeats", str(repeats),
                               "--json", str(out)], capture_output=True, text=True)
        if proc.returncode != 0 or not out.exists():
            tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            return {"skipped": f"bench/bench_sim.py failed: {tail[:300]}"}
        return json.loads(out.read_text())


def ratios(mcu: dict[str, Any], host: dict[str, Any]) -> dict[str, Any]:
    """CFQL / FQL cost ratios on each MCU and on the host (lower is better for CFQL)."""
    out: dict[str, Any] = {}
    for m in MCUS:
        a, b = mcu.get(m, {}).get("cfql", {}), mcu.get(m, {}).get("fql", {})
        if "cycles_per_step_median" in a and "cycles_per_step_median" in b:
            out[f"fql_over_cfql_cycles_median_{m}"] = round(
                b["cycles_per_step_median"] / a["cycles_per_step_median"], 2)
    c = host.get("c", {})
    if "cfql" in c and "fql" in c:
        out["fql_over_cfql_ns_median_host_c"] = round(
            c["fql"]["ns_per_step_median"] / c["cfql"]["ns_per_step_median"], 2)
    return out


def targets(mcu: dict[str, Any]) -> list[dict[str, Any]]:
    """The benchmark targets with the measured figure and whether each is met."""
    a = mcu.get(T.HEADLINE_MCU, {})
    t85 = mcu.get(T.SMALL_MCU, {}).get("controller_cfql", {})
    head, small = T.MCUS[T.HEADLINE_MCU].title, T.MCUS[T.SMALL_MCU]
    cf, fq, ctl = a.get("cfql", {}), a.get("fql", {}), a.get("controller_cfql", {})
    rows = []

    def add(what: str, measured: Any, met: bool) -> None:
        rows.append({"target": what, "measured": measured, "met": bool(met)})

    if cf:
        add(f"CFQL step <= 1000 cycles median ({head})", cf["cycles_per_step_median"],
            cf["cycles_per_step_median"] <= 1000)
        add(f"CFQL step <= 2000 cycles max ({head})", cf["cycles_per_step_max"],
            cf["cycles_per_step_max"] <= 2000)
        add("CFQL learning state <= 64 B", cf["state_bytes"], cf["state_bytes"] <= 64)
    if cf and fq:
        ratio = round(fq["cycles_per_step_median"] / cf["cycles_per_step_median"], 2)
        add(f"CFQL >= 10x fewer cycles than FQL (median, {head})", ratio, ratio >= 10)
    if ctl:
        add(f"CFQL controller <= 4096 B flash ({head})", ctl["flash_bytes"],
            ctl["flash_bytes"] <= 4096)
        add(f"CFQL controller <= 256 B static RAM ({head})", ctl["ram_bytes"],
            ctl["ram_bytes"] <= 256)
    if t85:
        add(f"CFQL controller fits the {small.title} ({small.flash_bytes // 1024} KB flash, "
            f"{small.ram_bytes} B RAM incl. stack)",
            f"{t85.get('flash_bytes')} B flash, {t85.get('ram_bytes')} B + "
            f"{t85.get('stack_peak_bytes', '?')} B stack", t85.get("fits", False))
    return rows


def profile_targets(profs: dict[str, Any]) -> list[dict[str, Any]]:
    """The smaller profiles' targets (ATtiny45) with the measured figures, one row per
    profile: the learner's longest step and whether the whole controller fits."""
    rows = []
    tiny = T.MCUS[T.TINY_MCU]
    for prof in T.PROFILES:
        if prof == "default":
            continue
        t45 = profs.get(prof, {}).get(T.TINY_MCU, {})
        cf, ctl = t45.get("cfql", {}), t45.get("controller_cfql", {})
        if "cycles_per_step_max" in cf:
            rows.append({"target": f"CFQL step <= 2000 cycles max, {prof} profile "
                                   f"({tiny.title})",
                         "measured": cf["cycles_per_step_max"],
                         "met": cf["cycles_per_step_max"] <= 2000})
        if ctl:
            rows.append({"target": f"CFQL controller fits the {tiny.title} ({tiny.flash_bytes} B "
                                   f"flash, {tiny.ram_bytes} B RAM incl. stack), {prof} profile",
                         "measured": f"{ctl.get('flash_bytes')} B flash, "
                                     f"{ctl.get('ram_bytes')} B + "
                                     f"{ctl.get('stack_peak_bytes', '?')} B stack",
                         "met": bool(ctl.get("fits", False))})
    return rows


def print_table(mcu: dict[str, Any], mcus: tuple[str, ...] = MCUS) -> None:
    """Human-readable summary of the MCU figures on stdout."""
    head = f"{'mcu':<11} {'name':<16} {'cyc med':>8} {'cyc max':>8} {'flash':>6} {'ram':>5} " \
           f"{'state':>5} {'stack':>5} exact"
    print(head)
    for m in mcus:
        for name, f in mcu[m].items():
            if "cycles_per_step_median" not in f:
                print(f"{m:<11} {name:<16} {f.get('reason', 'not measured')}")
                continue
            print(f"{m:<11} {name:<16} {f['cycles_per_step_median']:>8} "
                  f"{f['cycles_per_step_max']:>8} {f['flash_bytes']:>6} {f['ram_bytes']:>5} "
                  f"{f['state_bytes']:>5} {f['stack_peak_bytes']:>5} "
                  f"{f.get('host_bit_exact', '-')}")


def print_profiles(profs: dict[str, Any], mcus: tuple[str, ...] = MCUS) -> None:
    """One line per CFQL build profile, MCU and step on stdout."""
    for prof, rows in profs.items():
        for m in mcus:
            for name, f in rows[m].items():
                if "cycles_per_step_median" not in f:
                    print(f"profile {prof:<9} {m:<11} {name:<16} does not fit: "
                          f"{f.get('flash_bytes', '?')} B flash, {f.get('ram_bytes', '?')} B RAM")
                    continue
                print(f"profile {prof:<9} {m:<11} {name:<16} {f['cycles_per_step_median']:>8} "
                      f"{f['cycles_per_step_max']:>8} {f['flash_bytes']:>6} {f['ram_bytes']:>5} "
                      f"{f['stack_peak_bytes']:>5} fits={f['fits']}")


def write_json(path: Path, obj: Any) -> None:
    """Atomic canonical JSON write."""
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, obj)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trace", type=Path, default=DEFAULT_TRACE, help="trace CSV")
    ap.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    ap.add_argument("--mcu-only", action="store_true", help="skip the host benchmarks")
    ap.add_argument("--docs", type=Path, default=ROOT / "docs" / "performance.md",
                    help="Markdown file whose generated part is rewritten (after a full run)")
    ap.add_argument("--names", help=f"comma-separated steps to measure (default: all of "
                                    f"{','.join(NAMES)}); implies --mcu-only, no profile")
    ap.add_argument("--mcus", help=f"comma-separated MCUs (default {','.join(MCUS)})")
    ap.add_argument("--define", action="append", default=[], metavar="NAME[=VALUE]",
                    help="compile-time option of the core for every image (repeatable)")
    ap.add_argument("--build", type=Path, help="build folder (default bench/build; give each "
                                               "option set its own)")
    ap.add_argument("--json", type=Path, help="with --names: write the MCU figures here only")
    ap.add_argument("--options", action="store_true",
                    help="measure only the option sets the docs state a cost of "
                         "(OPTION_SETS) and write OUT/options.json")
    ap.add_argument("--lto", action="store_true",
                    help="link every image with -flto, as the Arduino IDE does (the committed "
                         "figures are without it; use with --names or another --out)")
    args = ap.parse_args(argv)
    mcus = MCUS
    if args.mcus:
        mcus = tuple(args.mcus.split(","))
        if unknown := sorted(set(mcus) - set(T.MCUS)):
            print(f"run_bench: --mcus: unknown {', '.join(unknown)} (known: "
                  f"{', '.join(T.MCUS)})", file=sys.stderr)
            return 2
    build = M.Build(BUILD if args.build is None else args.build.resolve(), tuple(args.define),
                    args.lto, mcus)
    if args.names:
        names = tuple(args.names.split(","))
        if unknown := sorted(set(names) - set(NAMES)):
            print(f"run_bench: --names: unknown {', '.join(unknown)} (known: "
                  f"{', '.join(NAMES)})", file=sys.stderr)
            return 2
        if not args.trace.is_file():
            print(f"run_bench: {args.trace}: trace file not found", file=sys.stderr)
            return 2
        try:
            mcu = mcu_bench(args.trace.resolve(), names, build)
        except BenchError as exc:
            print(f"run_bench: {exc}", file=sys.stderr)
            return 1
        print_table(mcu, mcus)
        if args.json is not None:
            write_json(args.json, mcu)
        return 0
    if args.options:
        if not args.trace.is_file():
            print(f"run_bench: {args.trace}: trace file not found", file=sys.stderr)
            return 2
        try:
            costs = option_costs(args.trace.resolve(), build)
        except BenchError as exc:
            print(f"run_bench: {exc}", file=sys.stderr)
            return 1
        write_json(args.out / "options.json", costs)
        for name in OPTION_SETS:
            for m in mcus:
                for step, f in costs[name][m].items():
                    print(f"option {name:<9} {m:<11} {step:<16} {f.get('flash_bytes', '?'):>6} B "
                          f"flash {f.get('ram_bytes', '?'):>5} B RAM")
        return 0
    if args.out.resolve() != RESULTS.resolve() and args.docs == ROOT / "docs" / "performance.md":
        args.docs = None  # A scratch run must not rewrite the committed table.
    if not args.trace.is_file():
        print(f"run_bench: {args.trace}: trace file not found", file=sys.stderr)
        return 2
    try:
        mcu = mcu_bench(args.trace.resolve(), NAMES, build)
        print_table(mcu, mcus)
        mcu["profiles"] = M.profiles(args.trace.resolve(), mcu, build)
        mcu["targets"] += profile_targets(mcu["profiles"])
        print_profiles(mcu["profiles"], mcus)
        write_json(args.out / "mcu.json", mcu)
        write_json(args.out / "options.json", option_costs(args.trace.resolve(), build))
        profile = M.mcu_profile(args.trace.resolve(), build)
        write_json(args.out / "mcu_profile.json",
                   {f"{T.HEADLINE_MCU}_cycles_per_step": profile})
        for t in mcu["targets"]:
            print(f"target {'met    ' if t['met'] else 'NOT met'} {t['target']}: {t['measured']}")
        if not args.mcu_only:
            host: dict[str, Any] = {"machine": machine_info(), "command":
                                    "python3 bench/run_bench.py"}
            host["c"] = host_c_speed(args.trace.resolve(), build)
            host["python"] = host_python_speed(args.trace.resolve())
            host["sim"] = sim_throughput()
            host["sim_only"] = sim_only_throughput()
            host["ratios"] = ratios(mcu, host)
            for name, r in host["c"].items():
                print(f"host C  {name:<16} {r['ns_per_step_median']:>9.1f} ns/step")
            print(json.dumps(host["ratios"]))
            write_json(args.out / "host.json", host)
            if args.docs is not None:
                from render_docs import update_docs  # noqa: PLC0415

                text = update_docs(args.docs, mcu, host, profile)
                atomic_write_bytes(args.docs, text.encode())
                if args.out.resolve() == RESULTS.resolve():
                    from render_docs import main as render_blocks  # noqa: PLC0415

                    render_blocks([])  # The blocks of the other docs that read the results.
    except BenchError as exc:
        print(f"run_bench: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
