#!/usr/bin/env python3
"""Run every cfql benchmark and write ``bench/results/mcu.json`` and ``host.json``.

    python3 bench/run_bench.py [--mcu-only] [--trace FILE] [--out DIR]
    python3 bench/run_bench.py --mcu-only --names cfql,controller_cfql --build DIR \
        --define CFQL_CFQL_DEGREE_BITS=3 --json FILE      # one option set (cfql tradeoff)

MCU part (seconds, deterministic): builds each benchmark firmware (``bench/mcu/fw_NAME.c`` +
``fw_main.c`` + the core, ``avr-gcc -Os``) for the ATmega328P, the ATtiny85 and the ATtiny45 at
16 MHz, runs it on simavr through ``bench/mcu/harness.c`` over the recorded trace, and reports
per-step cycle counts (the empty step's count, i.e. the markers, the call and the return, is
subtracted), flash (``.text + .data``) and static RAM (``.data + .bss``) from the ELF's
sections, the state size as the AVR compiler lays it out, and the peak stack depth. The
emulated MCU's action sequence is compared byte for byte with the host build of the same
step; CFQL, the integer QL and the CFQL controller must match or the run fails. A full run
also measures the CFQL learner and controller in each build profile of ``PROFILES``
(``mcu.json``'s ``profiles``), whose outputs must equal the default's.

Host part: ns per step of the same step files compiled with the host ``gcc -O2`` (median of
repeats), ns per step through the Python bindings (``cfql.learners``) when they exist, and
whole-loop and simulator throughput from ``bench/bench_loop.py`` when it exists.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
BUILD = BENCH / "build"
DEFAULT_TRACE = BENCH / "traces" / "reference.csv"
RESULTS = BENCH / "results"

#: Benchmarked steps, in the order of the results table.
NAMES = (
    "ql_float",
    "ql_int",
    "fql",
    "cfql",
    "controller_ql",
    "controller_fql",
    "controller_cfql",
)
#: Steps with no float code: their MCU and host outputs must be identical.
INTEGER_NAMES = ("ql_int", "cfql", "controller_cfql")
MCUS = ("atmega328p", "attiny85", "attiny45")
#: Flash and SRAM of each target, bytes (datasheets).
MCU_LIMITS = {"atmega328p": (32768, 2048), "attiny85": (8192, 512), "attiny45": (4096, 256)}
#: The MCU clock the cycle counts are converted to microseconds with, Hz.
F_CPU_HZ = 16_000_000
#: The figures bench/check_mcu.py compares exactly.
CHECKED_KEYS = (
    "cycles_per_step_median",
    "cycles_per_step_max",
    "flash_bytes",
    "ram_bytes",
    "state_bytes",
)


#: ``-D`` flags of the core for every image and host runner (``--define``); empty: defaults.
CORE_DEFINES: tuple[str, ...] = ()
#: ``-flto`` for every image (``--lto``, as the Arduino IDE links); the committed figures
#: are without it, except the ``*-lto`` profiles.
AVR_LTO = False
#: Build profiles of the CFQL learner (cfql/common.h) and controller measured into
#: ``mcu.json``'s ``profiles``: extra ``--define`` options and whether the images are linked
#: with ``-flto``; and the steps measured for each. ``fixed`` is the size profile with the
#: behaviours' parameters fixed at compile time (cfql/behaviours.h).
_FIXED = ("CFQL_PROFILE_SIZE=1", "CFQL_FIXED_BEHAVIOURS=1")
PROFILES: dict[str, tuple[tuple[str, ...], bool]] = {
    "default": ((), False),
    "size": (("CFQL_PROFILE_SIZE=1",), False),
    "fixed": (_FIXED, False),
    "fixed-lto": (_FIXED, True),
}
PROFILE_NAMES = ("cfql", "controller_cfql")
#: The figures of each step and MCU in ``profiles``.
PROFILE_KEYS = ("cycles_per_step_median", "cycles_per_step_max", "flash_bytes",
                "flash_bytes_net", "ram_bytes", "stack_peak_bytes", "fits", "reason",
                "outputs_sha256")


class BenchError(RuntimeError):
    """A benchmark step failed (build, emulation or bit-exactness)."""


def _run(cmd: list[str], **kw: Any) -> subprocess.CompletedProcess[str]:
    """Run ``cmd`` capturing text output; raise :class:`BenchError` on a non-zero exit."""
    proc = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-15:]
        raise BenchError(f"{' '.join(cmd)} failed ({proc.returncode}):\n" + "\n".join(tail))
    return proc


def make(*targets: str | Path, keep_going: bool = False) -> subprocess.CompletedProcess[str]:
    """Build ``targets`` with bench/Makefile (at most 2 parallel jobs: the machine is shared)."""
    cmd = ["make", "-s", "-C", str(BENCH), "-j2", f"BUILD={BUILD}", f"MCUS={' '.join(MCUS)}",
           f"CORE_DEFINES={' '.join('-D' + d for d in CORE_DEFINES)}",
           f"AVR_LTO={'1' if AVR_LTO else ''}",
           *[str(t) for t in targets]]
    if keep_going:
        return subprocess.run(cmd + ["-k"], capture_output=True, text=True)
    return _run(cmd)


def firmware_path(mcu: str, name: str) -> Path:
    """Path of the image of step ``name`` for ``mcu``."""
    return BUILD / "avr" / mcu / f"fw_{name}.elf"


def avr_sections(elf: Path) -> dict[str, int]:
    """Section sizes of an AVR ELF in bytes, from ``avr-size -A``."""
    out = _run(["avr-size", "-A", str(elf)]).stdout
    sizes: dict[str, int] = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def footprint(elf: Path) -> tuple[int, int]:
    """(flash, static RAM) of an image in bytes: ``.text + .data`` and ``.data + .bss``."""
    s = avr_sections(elf)
    return s.get(".text", 0) + s.get(".data", 0), s.get(".data", 0) + s.get(".bss", 0)


def run_harness(mcu: str, elf: Path, trace: Path | str) -> dict[str, Any]:
    """Run ``elf`` on simavr's ``mcu`` over ``trace`` ("-" for none); the harness's JSON."""
    harness = BUILD / "harness"
    proc = _run([str(harness), mcu, str(elf), str(trace), "--freq", str(F_CPU_HZ)])
    return json.loads(proc.stdout)


def host_replay(name: str, trace: Path) -> str:
    """Hex of the output bytes of the host build of step ``name`` over ``trace``."""
    return _run([str(BUILD / "host" / f"replay_{name}"), str(trace)]).stdout.strip()


def trace_steps(trace: Path) -> int:
    """Number of data rows of a trace CSV."""
    with open(trace, encoding="utf-8") as f:
        return sum(1 for line in f if line.strip()) - 1


def sha256(path: Path) -> str:
    """Hex SHA-256 of a file."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def overhead_cycles(mcu: str, trace: Path) -> int:
    """Cycles of the empty step on ``mcu`` (markers + call + return); must be constant."""
    run = run_harness(mcu, firmware_path(mcu, "empty"), trace)
    values = set(run["cycles"])
    if len(values) != 1:
        raise BenchError(f"{mcu}: the empty step's cycle count varies: {sorted(values)}")
    return values.pop()


def measure_one(mcu: str, name: str, trace: Path, overhead: int) -> dict[str, Any]:
    """All MCU figures of one image (see the module docstring)."""
    elf = firmware_path(mcu, name)
    run = run_harness(mcu, elf, trace)
    n = trace_steps(trace)
    if run["steps"] != n:
        raise BenchError(f"{mcu}/{name}: harness timed {run['steps']} steps, trace has {n}")
    cycles = [c - overhead for c in run["cycles"]]
    flash, ram = footprint(elf)
    flash_empty, ram_empty = footprint(firmware_path(mcu, "empty"))
    meta = run["meta"]
    # The lower median: an integer cycle count that one step really took.
    median = statistics.median_low(cycles)
    return {
        "cycles_per_step_median": median,
        "cycles_per_step_max": max(cycles),
        "cycles_per_step_min": min(cycles),
        "cycles_per_step_mean": round(statistics.fmean(cycles), 1),
        "us_per_step_median": round(median / (F_CPU_HZ / 1e6), 3),
        "flash_bytes": flash,
        "ram_bytes": ram,
        "flash_bytes_net": flash - flash_empty,
        "ram_bytes_net": ram - ram_empty,
        "state_bytes": meta[0] | (meta[1] << 8),
        "stack_peak_bytes": run["stack_peak_bytes"],
        "fits": flash <= MCU_LIMITS[mcu][0] and ram + run["stack_peak_bytes"] <= MCU_LIMITS[mcu][1],
        "outputs_sha256": hashlib.sha256(bytes.fromhex(run["outputs_hex"])).hexdigest(),
        "_outputs_hex": run["outputs_hex"],
    }


#: Steps whose flat function profile is written to results/mcu_profile.json.
PROFILED = ("fql", "cfql", "ql_int", "controller_cfql")


def mcu_profile(trace: Path, names: tuple[str, ...] = PROFILED) -> dict[str, Any]:
    """Mean cycles per step spent in each function (ATmega328P), the harness's --profile.

    Counts are raw (the markers and the call are in ``main`` / ``bench_step``); static
    functions that the compiler inlined count for their caller.
    """
    out: dict[str, Any] = {}
    n = trace_steps(trace)
    for name in names:
        proc = _run([str(BUILD / "harness"), "atmega328p", str(firmware_path("atmega328p", name)),
                     str(trace), "--profile", "1"])
        prof = json.loads(proc.stdout.strip().splitlines()[-1])
        out[name] = {fn: round(c / n, 1) for fn, c in prof["profile"]}
    return out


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


def mcu_bench(trace: Path, names: tuple[str, ...] = NAMES) -> dict[str, Any]:
    """Build and run the MCU benchmark; the content of ``mcu.json``.

    Raises BenchError when an ATmega328P image does not build or run, or when an integer
    step's MCU output differs from the host build's. An ATtiny85 image that does not fit is
    reported with ``"fits": false`` and no figures.
    """
    make("harness")
    for mcu in MCUS:
        make(firmware_path(mcu, "empty"))
    result: dict[str, Any] = {m: {} for m in MCUS}
    result["bench"] = {
        "trace": str(trace.relative_to(ROOT)) if trace.is_relative_to(ROOT) else str(trace),
        "trace_sha256": sha256(trace),
        "trace_steps": trace_steps(trace),
        "frequency_hz": F_CPU_HZ,
        "overhead_cycles": {},
        "command": "python3 bench/run_bench.py",
        "notes": (
            "cycles = END - START marker stamps of avr->cycle minus the empty step's count "
            "(median = lower median of all steps); "
            "flash = .text + .data, ram = .data + .bss of the whole benchmark image "
            "(*_net: minus the empty image); state_bytes = sizeof the state on the target."
        ),
    }
    for mcu in MCUS:
        overhead = overhead_cycles(mcu, trace)
        result["bench"]["overhead_cycles"][mcu] = overhead
        for name in names:
            proc = make(firmware_path(mcu, name), keep_going=True)
            if proc.returncode != 0:
                if mcu == "atmega328p":
                    raise BenchError(f"{mcu}/{name} does not build:\n{proc.stderr[-2000:]}")
                big = BUILD / "avr" / mcu / "oversize" / f"fw_{name}.elf"
                if make(big, keep_going=True).returncode == 0:
                    need, need_ram = footprint(big)
                    flash_max, ram_max = MCU_LIMITS[mcu]
                    ram_too = (f" and {need_ram} B static RAM of {ram_max}"
                               if need_ram > ram_max else "")
                    result[mcu][name] = {"fits": False, "flash_bytes": need,
                                         "ram_bytes": need_ram,
                                         "reason": f"needs {need} B flash of "
                                                   f"{flash_max}{ram_too} (link fails)"}
                else:
                    result[mcu][name] = {"fits": False, "reason": "does not build: " + (
                        proc.stderr.strip().splitlines() or ["?"])[-1][:200]}
                continue
            flash, ram = footprint(firmware_path(mcu, name))
            flash_max, ram_max = MCU_LIMITS[mcu]
            if flash > flash_max or ram > ram_max:
                # The linker does not always refuse an image whose static RAM exceeds a small
                # part's SRAM; running it would only crash the emulated MCU.
                result[mcu][name] = {"fits": False, "flash_bytes": flash, "ram_bytes": ram,
                                     "reason": f"needs {flash} B flash / {ram} B static RAM of "
                                               f"{flash_max} / {ram_max}"}
                continue
            try:
                result[mcu][name] = measure_one(mcu, name, trace, overhead)
            except BenchError as exc:
                if mcu == "atmega328p":
                    raise
                # Typically the stack running into .bss past the end of a small SRAM.
                crash = re.search(r"state (\d+), (\d+) cycles", str(exc))
                when = f" after {crash.group(2)} cycles" if crash else ""
                result[mcu][name] = {"fits": False, "flash_bytes": flash, "ram_bytes": ram,
                                     "reason": f"crashed in emulation{when}: {ram} B static RAM "
                                               f"leaves {ram_max - ram} B of SRAM for the stack"}
    check_bit_exact(result, trace, names)
    for mcu in MCUS:
        for fig in result[mcu].values():
            fig.pop("_outputs_hex", None)
    result["targets"] = targets(result)
    return result


def profiles(trace: Path, default: dict[str, Any]) -> dict[str, Any]:
    """The CFQL build profiles' figures (``mcu.json``'s ``profiles``), from the default run's
    ``default`` and one more build per other profile (its own folder under BUILD).

    Raises BenchError when a profile's outputs differ from the default's (they must be equal
    bit for bit).
    """
    global BUILD, CORE_DEFINES, AVR_LTO  # noqa: PLW0603 (restored below)
    out: dict[str, Any] = {}
    for prof, (defines, lto) in PROFILES.items():
        res = default
        if defines or lto:
            saved = BUILD, CORE_DEFINES, AVR_LTO
            BUILD, CORE_DEFINES = BUILD / f"profile_{prof}", CORE_DEFINES + defines
            AVR_LTO = lto
            try:
                res = mcu_bench(trace, PROFILE_NAMES)
            finally:
                BUILD, CORE_DEFINES, AVR_LTO = saved
        out[prof] = {"defines": list(CORE_DEFINES + defines), "lto": lto}
        for mcu in MCUS:
            out[prof][mcu] = {n: {k: res[mcu][n][k] for k in PROFILE_KEYS if k in res[mcu][n]}
                              for n in PROFILE_NAMES if n in res[mcu]}
            for n, fig in out[prof][mcu].items():
                ref = out["default"][mcu][n].get("outputs_sha256")
                if "outputs_sha256" in fig and ref is not None and fig["outputs_sha256"] != ref:
                    raise BenchError(f"profile {prof}: {mcu}/{n} outputs differ from the default's")
    return out


def check_bit_exact(result: dict[str, Any], trace: Path, names: tuple[str, ...]) -> None:
    """Compare every measured image's outputs with the host build's; mark ``host_bit_exact``.

    Raises BenchError for an integer step (INTEGER_NAMES) whose outputs differ.
    """
    make(*[BUILD / "host" / f"replay_{n}" for n in names])
    failures = []
    for name in names:
        host = host_replay(name, trace)
        for mcu in MCUS:
            fig = result.get(mcu, {}).get(name)
            if fig is None or "_outputs_hex" not in fig:
                continue
            same = fig["_outputs_hex"] == host
            fig["host_bit_exact"] = same
            if not same and name in INTEGER_NAMES:
                first = next(
                    (i for i, (a, b) in enumerate(zip(fig["_outputs_hex"], host, strict=False))
                     if a != b),
                    min(len(host), len(fig["_outputs_hex"])),
                )
                failures.append(f"{mcu}/{name}: MCU outputs differ from the host build's from "
                                f"output byte {first // 2}")
    if failures:
        raise BenchError("bit-exactness FAILED:\n" + "\n".join(failures))


def host_c_speed(trace: Path, names: tuple[str, ...] = NAMES) -> dict[str, Any]:
    """ns per step of each step file compiled for the host (bench/host/speed.c)."""
    make(*[BUILD / "host" / f"speed_{n}" for n in names])
    out = {}
    for name in names:
        proc = _run([str(BUILD / "host" / f"speed_{name}"), str(trace), "200000", "11"])
        out[name] = json.loads(proc.stdout)
    return out


def host_python_speed(trace: Path) -> dict[str, Any]:
    """ns per step through the Python bindings, or why it was not measured."""
    sys.path.insert(0, str(BENCH / "host"))
    try:
        from py_speed import python_speed  # noqa: PLC0415
    except ImportError as exc:
        return {"skipped": f"bench/host/py_speed.py unavailable: {exc}"}
    return python_speed(trace)


def sim_throughput(robots: int = 256, steps: int = 200, repeat: int = 3) -> dict[str, Any]:
    """Whole-loop and simulator throughput from ``bench/bench_loop.py``'s ``run()``.

    Robot-steps per second of the whole loop (sense, controller batch step, world step), of
    the controller call alone and of the simulator calls alone; best of ``repeat`` runs.
    """
    if not (BENCH / "bench_loop.py").exists():
        return {"skipped": "bench/bench_loop.py does not exist"}
    sys.path.insert(0, str(BENCH))
    try:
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
    a = mcu.get("atmega328p", {})
    t85 = mcu.get("attiny85", {}).get("controller_cfql", {})
    cf, fq, ctl = a.get("cfql", {}), a.get("fql", {}), a.get("controller_cfql", {})
    rows = []

    def add(what: str, measured: Any, met: bool) -> None:
        rows.append({"target": what, "measured": measured, "met": bool(met)})

    if cf:
        add("CFQL step <= 1000 cycles median (ATmega328P)", cf["cycles_per_step_median"],
            cf["cycles_per_step_median"] <= 1000)
        add("CFQL step <= 2000 cycles max (ATmega328P)", cf["cycles_per_step_max"],
            cf["cycles_per_step_max"] <= 2000)
        add("CFQL learning state <= 64 B", cf["state_bytes"], cf["state_bytes"] <= 64)
    if cf and fq:
        ratio = round(fq["cycles_per_step_median"] / cf["cycles_per_step_median"], 2)
        add("CFQL >= 10x fewer cycles than FQL (median, ATmega328P)", ratio, ratio >= 10)
    if ctl:
        add("CFQL controller <= 4096 B flash (ATmega328P)", ctl["flash_bytes"],
            ctl["flash_bytes"] <= 4096)
        add("CFQL controller <= 256 B static RAM (ATmega328P)", ctl["ram_bytes"],
            ctl["ram_bytes"] <= 256)
    if t85:
        add("CFQL controller fits the ATtiny85 (8 KB flash, 512 B RAM incl. stack)",
            f"{t85.get('flash_bytes')} B flash, {t85.get('ram_bytes')} B + "
            f"{t85.get('stack_peak_bytes', '?')} B stack", t85.get("fits", False))
    return rows


def profile_targets(profs: dict[str, Any]) -> list[dict[str, Any]]:
    """The smaller profiles' targets (ATtiny45) with the measured figures, one row per
    profile: the learner's longest step and whether the whole controller fits."""
    rows = []
    for prof in ("size", "fixed", "fixed-lto"):
        t45 = profs.get(prof, {}).get("attiny45", {})
        cf, ctl = t45.get("cfql", {}), t45.get("controller_cfql", {})
        if "cycles_per_step_max" in cf:
            rows.append({"target": f"CFQL step <= 2000 cycles max, {prof} profile (ATtiny45)",
                         "measured": cf["cycles_per_step_max"],
                         "met": cf["cycles_per_step_max"] <= 2000})
        if ctl:
            rows.append({"target": "CFQL controller fits the ATtiny45 (4096 B flash, 256 B RAM "
                                   f"incl. stack), {prof} profile",
                         "measured": f"{ctl.get('flash_bytes')} B flash, "
                                     f"{ctl.get('ram_bytes')} B + "
                                     f"{ctl.get('stack_peak_bytes', '?')} B stack",
                         "met": bool(ctl.get("fits", False))})
    return rows


def print_table(mcu: dict[str, Any]) -> None:
    """Human-readable summary of the MCU figures on stdout."""
    head = f"{'mcu':<11} {'name':<16} {'cyc med':>8} {'cyc max':>8} {'flash':>6} {'ram':>5} " \
           f"{'state':>5} {'stack':>5} exact"
    print(head)
    for m in MCUS:
        for name, f in mcu[m].items():
            if "cycles_per_step_median" not in f:
                print(f"{m:<11} {name:<16} {f.get('reason', 'not measured')}")
                continue
            print(f"{m:<11} {name:<16} {f['cycles_per_step_median']:>8} "
                  f"{f['cycles_per_step_max']:>8} {f['flash_bytes']:>6} {f['ram_bytes']:>5} "
                  f"{f['state_bytes']:>5} {f['stack_peak_bytes']:>5} "
                  f"{f.get('host_bit_exact', '-')}")


def print_profiles(profs: dict[str, Any]) -> None:
    """One line per CFQL build profile, MCU and step on stdout."""
    for prof, rows in profs.items():
        for m in MCUS:
            for name, f in rows[m].items():
                if "cycles_per_step_median" not in f:
                    print(f"profile {prof:<9} {m:<11} {name:<16} does not fit: "
                          f"{f.get('flash_bytes', '?')} B flash, {f.get('ram_bytes', '?')} B RAM")
                    continue
                print(f"profile {prof:<9} {m:<11} {name:<16} {f['cycles_per_step_median']:>8} "
                      f"{f['cycles_per_step_max']:>8} {f['flash_bytes']:>6} {f['ram_bytes']:>5} "
                      f"{f['stack_peak_bytes']:>5} fits={f['fits']}")


def write_json(path: Path, obj: Any) -> None:
    """Atomic canonical JSON write (cfql.fileio when importable, same format otherwise)."""
    try:
        from cfql.fileio import atomic_write_json  # noqa: PLC0415
    except ImportError:
        sys.path.insert(0, str(ROOT / "src"))
        from cfql.fileio import atomic_write_json  # noqa: PLC0415
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, obj)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    global BUILD, CORE_DEFINES, MCUS, AVR_LTO  # noqa: PLW0603 (one process, one option set)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trace", type=Path, default=DEFAULT_TRACE, help="trace CSV")
    ap.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    ap.add_argument("--mcu-only", action="store_true", help="skip the host benchmarks")
    ap.add_argument("--docs", type=Path, default=ROOT / "docs" / "benchmarks.md",
                    help="Markdown file whose generated part is rewritten (after a full run)")
    ap.add_argument("--names", help=f"comma-separated steps to measure (default: all of "
                                    f"{','.join(NAMES)}); implies --mcu-only, no profile")
    ap.add_argument("--mcus", help=f"comma-separated MCUs (default {','.join(MCUS)})")
    ap.add_argument("--define", action="append", default=[], metavar="NAME[=VALUE]",
                    help="compile-time option of the core for every image (repeatable)")
    ap.add_argument("--build", type=Path, help="build folder (default bench/build; give each "
                                               "option set its own)")
    ap.add_argument("--json", type=Path, help="with --names: write the MCU figures here only")
    ap.add_argument("--lto", action="store_true",
                    help="link every image with -flto, as the Arduino IDE does (the committed "
                         "figures are without it; use with --names or another --out)")
    args = ap.parse_args(argv)
    if args.build is not None:
        BUILD = args.build.resolve()
    CORE_DEFINES = tuple(args.define)
    AVR_LTO = args.lto
    if args.mcus:
        MCUS = tuple(args.mcus.split(","))
        if unknown := sorted(set(MCUS) - set(MCU_LIMITS)):
            print(f"run_bench: --mcus: unknown {', '.join(unknown)} (known: "
                  f"{', '.join(MCU_LIMITS)})", file=sys.stderr)
            return 2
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
            mcu = mcu_bench(args.trace.resolve(), names)
        except BenchError as exc:
            print(f"run_bench: {exc}", file=sys.stderr)
            return 1
        print_table(mcu)
        if args.json is not None:
            write_json(args.json, mcu)
        return 0
    if args.out.resolve() != RESULTS.resolve() and args.docs == ROOT / "docs" / "benchmarks.md":
        args.docs = None  # A scratch run must not rewrite the committed table.
    if not args.trace.is_file():
        print(f"run_bench: {args.trace}: trace file not found", file=sys.stderr)
        return 2
    try:
        mcu = mcu_bench(args.trace.resolve())
        print_table(mcu)
        mcu["profiles"] = profiles(args.trace.resolve(), mcu)
        mcu["targets"] += profile_targets(mcu["profiles"])
        print_profiles(mcu["profiles"])
        write_json(args.out / "mcu.json", mcu)
        profile = mcu_profile(args.trace.resolve())
        write_json(args.out / "mcu_profile.json", {"atmega328p_cycles_per_step": profile})
        for t in mcu["targets"]:
            print(f"target {'met    ' if t['met'] else 'NOT met'} {t['target']}: {t['measured']}")
        if not args.mcu_only:
            host: dict[str, Any] = {"machine": machine_info(), "command":
                                    "python3 bench/run_bench.py"}
            host["c"] = host_c_speed(args.trace.resolve())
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
                from cfql.fileio import atomic_write_bytes  # noqa: PLC0415

                atomic_write_bytes(args.docs, text.encode())
    except BenchError as exc:
        print(f"run_bench: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
