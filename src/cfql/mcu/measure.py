"""The MCU benchmark's measurement: build firmware for a profile, run it on simavr, measure it.

Each benchmark firmware (``bench/mcu/fw_NAME.c`` + ``fw_main.c`` + the core) is built by
``bench/Makefile`` with the AVR flags and the MCUs of :mod:`cfql.mcu.targets` for each benchmarked
MCU at 16 MHz, run on simavr through ``bench/mcu/harness.c`` over a recorded trace, and
measured: per-step cycle counts (the empty step's count, i.e. the markers, the call and the
return, is subtracted), flash (``.text + .data``) and static RAM (``.data + .bss``) from the
ELF's sections, the state size as the AVR compiler lays it out, and the peak stack depth. The
emulated MCU's outputs are compared byte for byte with a host build of the same step; CFQL,
the integer QL and the CFQL controller must match or the measurement fails.

``bench/run_bench.py`` (the committed ``bench/results/mcu.json``) and ``cfql tradeoff`` (one
configuration's cost) both call :func:`mcu_bench`; a :class:`Build` names the build folder,
the ``-D`` options, LTO and the MCUs. The firmware sources stay in ``bench/`` of a source
checkout (:func:`bench_dir`).
"""

from __future__ import annotations

import hashlib
import json
import re
import statistics
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cfql.mcu import targets as T

#: The source checkout this package was installed from (editable install).
ROOT = Path(__file__).resolve().parents[3]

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
#: The figures bench/check_mcu.py compares exactly.
CHECKED_KEYS = (
    "cycles_per_step_median",
    "cycles_per_step_max",
    "flash_bytes",
    "ram_bytes",
    "state_bytes",
)
#: Steps measured in each build profile (``mcu.json``'s ``profiles``).
PROFILE_NAMES = ("cfql", "controller_cfql")
#: The figures of each step and MCU in ``profiles``.
PROFILE_KEYS = ("cycles_per_step_median", "cycles_per_step_max", "flash_bytes",
                "flash_bytes_net", "ram_bytes", "stack_peak_bytes", "fits", "reason",
                "outputs_sha256")


class BenchError(RuntimeError):
    """A benchmark step failed (build, emulation or bit-exactness)."""


def bench_dir() -> Path:
    """``bench/`` of the source checkout (its Makefile, firmware sources and trace)."""
    bench = ROOT / "bench"
    if not (bench / "Makefile").is_file() or not (bench / "mcu" / "harness.c").is_file():
        raise BenchError(f"the MCU benchmark builds its firmware from a source checkout; "
                         f"{ROOT} has no bench/Makefile or bench/mcu/harness.c")
    return bench


#: The recorded sensor trace of the committed figures.
DEFAULT_TRACE = ROOT / "bench" / "traces" / "reference.csv"


@dataclass(frozen=True)
class Build:
    """One option set's build: its folder, ``-D`` options (``NAME=VALUE``), LTO, MCUs.

    Give each option set its own folder: make decides from timestamps, not options.
    """

    folder: Path
    defines: tuple[str, ...] = ()
    lto: bool = False
    mcus: tuple[str, ...] = T.BENCH_MCUS

    @classmethod
    def for_profile(cls, folder: Path, name: str, defines: tuple[str, ...] = (),
                    mcus: tuple[str, ...] = T.BENCH_MCUS) -> Build:
        """The build of profile ``name`` (:data:`cfql.mcu.targets.PROFILES`) on top of
        ``defines``: an option both set takes the profile's value."""
        prof = T.profile(name)
        return cls(folder, tuple(T.with_profile(defines, name)), prof.lto, mcus)


def _run(cmd: list[str], **kw: Any) -> subprocess.CompletedProcess[str]:
    """Run ``cmd`` capturing text output; raise :class:`BenchError` on a non-zero exit."""
    proc = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-15:]
        raise BenchError(f"{' '.join(cmd)} failed ({proc.returncode}):\n" + "\n".join(tail))
    return proc


def make(build: Build, *goals: str | Path,
         keep_going: bool = False) -> subprocess.CompletedProcess[str]:
    """Build ``goals`` with bench/Makefile (at most 2 parallel jobs: the machine is shared)."""
    cmd = ["make", "-s", "-C", str(bench_dir()), "-j2", f"BUILD={build.folder}",
           f"MCUS={' '.join(build.mcus)}",
           f"CORE_DEFINES={' '.join('-D' + d for d in build.defines)}",
           f"AVR_LTO={'1' if build.lto else ''}",
           f"AVR_BASE_CFLAGS={' '.join(T.AVR_CFLAGS)}",
           f"AVR_BASE_LDFLAGS={' '.join(T.AVR_LDFLAGS)}", f"AVR_LTO_FLAG={T.LTO_FLAG}",
           f"F_CPU={T.BENCH_CLOCK_HZ}UL",
           *[str(g) for g in goals]]
    if keep_going:
        return subprocess.run(cmd + ["-k"], capture_output=True, text=True)
    return _run(cmd)


def firmware_path(build: Build, mcu: str, name: str) -> Path:
    """Path of the image of step ``name`` for ``mcu``."""
    return build.folder / "avr" / mcu / f"fw_{name}.elf"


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


def run_harness(build: Build, mcu: str, elf: Path, trace: Path | str,
                *extra: str) -> dict[str, Any]:
    """Run ``elf`` on simavr's ``mcu`` over ``trace`` ("-" for none); the harness's JSON (its
    last line)."""
    proc = _run([str(build.folder / "harness"), mcu, str(elf), str(trace), "--freq",
                 str(T.BENCH_CLOCK_HZ), *extra])
    return json.loads(proc.stdout.strip().splitlines()[-1])


def host_replay(build: Build, name: str, trace: Path) -> str:
    """Hex of the output bytes of the host build of step ``name`` over ``trace``."""
    return _run([str(build.folder / "host" / f"replay_{name}"), str(trace)]).stdout.strip()


def trace_steps(trace: Path) -> int:
    """Number of data rows of a trace CSV."""
    with open(trace, encoding="utf-8") as f:
        return sum(1 for line in f if line.strip()) - 1


def sha256(path: Path) -> str:
    """Hex SHA-256 of a file."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def overhead_cycles(build: Build, mcu: str, trace: Path) -> int:
    """Cycles of the empty step on ``mcu`` (markers + call + return); must be constant."""
    run = run_harness(build, mcu, firmware_path(build, mcu, "empty"), trace)
    values = set(run["cycles"])
    if len(values) != 1:
        raise BenchError(f"{mcu}: the empty step's cycle count varies: {sorted(values)}")
    return values.pop()


def fits(mcu: str, flash: int, ram: int, stack: int = 0) -> bool:
    """Whether an image of ``flash`` B and ``ram`` + ``stack`` B of SRAM fits ``mcu``."""
    part = T.mcu(mcu)
    return flash <= part.flash_bytes and ram + stack <= part.ram_bytes


def measure_one(build: Build, mcu: str, name: str, trace: Path,
                overhead: int) -> dict[str, Any]:
    """All MCU figures of one image (see the module docstring)."""
    elf = firmware_path(build, mcu, name)
    run = run_harness(build, mcu, elf, trace)
    n = trace_steps(trace)
    if run["steps"] != n:
        raise BenchError(f"{mcu}/{name}: harness timed {run['steps']} steps, trace has {n}")
    cycles = [c - overhead for c in run["cycles"]]
    flash, ram = footprint(elf)
    flash_empty, ram_empty = footprint(firmware_path(build, mcu, "empty"))
    meta = run["meta"]
    # The lower median: an integer cycle count that one step really took.
    median = statistics.median_low(cycles)
    return {
        "cycles_per_step_median": median,
        "cycles_per_step_max": max(cycles),
        "cycles_per_step_min": min(cycles),
        "cycles_per_step_mean": round(statistics.fmean(cycles), 1),
        "us_per_step_median": round(median / (T.BENCH_CLOCK_HZ / 1e6), 3),
        "flash_bytes": flash,
        "ram_bytes": ram,
        "flash_bytes_net": flash - flash_empty,
        "ram_bytes_net": ram - ram_empty,
        "state_bytes": meta[0] | (meta[1] << 8),
        "stack_peak_bytes": run["stack_peak_bytes"],
        "fits": fits(mcu, flash, ram, run["stack_peak_bytes"]),
        "outputs_sha256": hashlib.sha256(bytes.fromhex(run["outputs_hex"])).hexdigest(),
        "_outputs_hex": run["outputs_hex"],
    }


def _too_big(build: Build, mcu: str, name: str, proc: subprocess.CompletedProcess[str]
             ) -> dict[str, Any]:
    """The row of an image that does not link for ``mcu``: its size from a 64 KB link."""
    part = T.mcu(mcu)
    big = build.folder / "avr" / mcu / "oversize" / f"fw_{name}.elf"
    if make(build, big, keep_going=True).returncode != 0:
        return {"fits": False, "reason": "does not build: " + (
            proc.stderr.strip().splitlines() or ["?"])[-1][:200]}
    need, need_ram = footprint(big)
    ram_too = (f" and {need_ram} B static RAM of {part.ram_bytes}"
               if need_ram > part.ram_bytes else "")
    return {"fits": False, "flash_bytes": need, "ram_bytes": need_ram,
            "reason": f"needs {need} B flash of {part.flash_bytes}{ram_too} (link fails)"}


def _measure_step(build: Build, mcu: str, name: str, trace: Path,
                  overhead: int) -> dict[str, Any]:
    """One step's row on ``mcu``: measured, or why it does not fit."""
    part = T.mcu(mcu)
    proc = make(build, firmware_path(build, mcu, name), keep_going=True)
    if proc.returncode != 0:
        if mcu == T.HEADLINE_MCU:
            raise BenchError(f"{mcu}/{name} does not build:\n{proc.stderr[-2000:]}")
        return _too_big(build, mcu, name, proc)
    flash, ram = footprint(firmware_path(build, mcu, name))
    if not fits(mcu, flash, ram):
        # The linker does not always refuse an image whose static RAM exceeds a small
        # part's SRAM; running it would only crash the emulated MCU.
        return {"fits": False, "flash_bytes": flash, "ram_bytes": ram,
                "reason": f"needs {flash} B flash / {ram} B static RAM of "
                          f"{part.flash_bytes} / {part.ram_bytes}"}
    try:
        return measure_one(build, mcu, name, trace, overhead)
    except BenchError as exc:
        if mcu == T.HEADLINE_MCU:
            raise
        # Typically the stack running into .bss past the end of a small SRAM.
        crash = re.search(r"state (\d+), (\d+) cycles", str(exc))
        when = f" after {crash.group(2)} cycles" if crash else ""
        return {"fits": False, "flash_bytes": flash, "ram_bytes": ram,
                "reason": f"crashed in emulation{when}: {ram} B static RAM "
                          f"leaves {part.ram_bytes - ram} B of SRAM for the stack"}


def mcu_bench(trace: Path, names: tuple[str, ...] = NAMES,
              build: Build | None = None) -> dict[str, Any]:
    """Build and run the MCU benchmark; the content of ``mcu.json`` (without ``targets``).

    Raises BenchError when a headline-MCU image does not build or run, or when an integer
    step's MCU output differs from the host build's. An image too big for a smaller part is
    reported with ``"fits": false`` and no cycle figures.
    """
    build = build or Build(bench_dir() / "build")
    if unknown := sorted(set(build.mcus) - set(T.MCUS)):
        raise BenchError(f"unknown MCU {', '.join(unknown)} (known: {', '.join(T.MCUS)})")
    make(build, "harness")
    for mcu in build.mcus:
        make(build, firmware_path(build, mcu, "empty"))
    result: dict[str, Any] = {m: {} for m in build.mcus}
    result["bench"] = {
        "trace": str(trace.relative_to(ROOT)) if trace.is_relative_to(ROOT) else str(trace),
        "trace_sha256": sha256(trace),
        "trace_steps": trace_steps(trace),
        "frequency_hz": T.BENCH_CLOCK_HZ,
        "overhead_cycles": {},
        "command": "python3 bench/run_bench.py",
        "notes": (
            "cycles = END - START marker stamps of avr->cycle minus the empty step's count "
            "(median = lower median of all steps); "
            "flash = .text + .data, ram = .data + .bss of the whole benchmark image "
            "(*_net: minus the empty image); state_bytes = sizeof the state on the target."
        ),
    }
    for mcu in build.mcus:
        overhead = overhead_cycles(build, mcu, trace)
        result["bench"]["overhead_cycles"][mcu] = overhead
        for name in names:
            result[mcu][name] = _measure_step(build, mcu, name, trace, overhead)
    check_bit_exact(build, result, trace, names)
    for mcu in build.mcus:
        for fig in result[mcu].values():
            fig.pop("_outputs_hex", None)
    return result


def check_bit_exact(build: Build, result: dict[str, Any], trace: Path,
                    names: tuple[str, ...]) -> None:
    """Compare every measured image's outputs with the host build's; mark ``host_bit_exact``.

    Raises BenchError for an integer step (INTEGER_NAMES) whose outputs differ.
    """
    make(build, *[build.folder / "host" / f"replay_{n}" for n in names])
    failures = []
    for name in names:
        host = host_replay(build, name, trace)
        for mcu in T.MCUS:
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


def profiles(trace: Path, default: dict[str, Any], build: Build) -> dict[str, Any]:
    """The CFQL build profiles' figures (``mcu.json``'s ``profiles``), from the default run's
    ``default`` (built into ``build``) and one more build per other profile (its own folder
    under ``build.folder``).

    Raises BenchError when the outputs of a profile with ``same_outputs`` differ from the
    default's (they must be equal bit for bit).
    """
    out: dict[str, Any] = {}
    for prof in T.PROFILES.values():
        res = default
        if prof.defines or prof.lto:
            own = Build.for_profile(build.folder / f"profile_{prof.name}", prof.name,
                                    build.defines, build.mcus)
            res = mcu_bench(trace, PROFILE_NAMES, own)
        out[prof.name] = {"defines": T.with_profile(build.defines, prof.name), "lto": prof.lto}
        for mcu in build.mcus:
            out[prof.name][mcu] = {
                n: {k: res[mcu][n][k] for k in PROFILE_KEYS if k in res[mcu][n]}
                for n in PROFILE_NAMES if n in res[mcu]}
            for n, fig in out[prof.name][mcu].items():
                ref = out["default"][mcu][n].get("outputs_sha256")
                if (prof.same_outputs and "outputs_sha256" in fig and ref is not None
                        and fig["outputs_sha256"] != ref):
                    raise BenchError(f"profile {prof.name}: {mcu}/{n} outputs differ from the "
                                     "default's")
    return out


def compare(expected: dict[str, Any], measured: dict[str, Any]) -> list[str]:
    """Every difference between two ``mcu.json`` contents in the figures that must not change
    (the trace, and ``fits`` and :data:`CHECKED_KEYS` of every MCU and step), one line each;
    empty when they agree."""
    diffs = []
    old_sha = expected.get("bench", {}).get("trace_sha256")
    new_sha = measured.get("bench", {}).get("trace_sha256")
    if old_sha != new_sha:
        diffs.append(f"bench.trace_sha256: {old_sha} -> {new_sha} (the trace changed)")
    for mcu in T.BENCH_MCUS:
        old_rows, new_rows = expected.get(mcu, {}), measured.get(mcu, {})
        for name in sorted(set(old_rows) | set(new_rows)):
            if name not in new_rows:
                diffs.append(f"{mcu}.{name}: in the committed results, not measured now")
                continue
            if name not in old_rows:
                diffs.append(f"{mcu}.{name}: measured now, not in the committed results")
                continue
            old, new = old_rows[name], new_rows[name]
            for key in ("fits", *CHECKED_KEYS):
                if old.get(key) != new.get(key):
                    diffs.append(f"{mcu}.{name}.{key}: {old.get(key)} -> {new.get(key)}")
    return diffs


#: Steps whose flat function profile is written to results/mcu_profile.json.
PROFILED = ("fql", "cfql", "ql_int", "controller_cfql")


def mcu_profile(trace: Path, build: Build, names: tuple[str, ...] = PROFILED) -> dict[str, Any]:
    """Mean cycles per step spent in each function (headline MCU), the harness's --profile.

    Counts are raw (the markers and the call are in ``main`` / ``bench_step``); static
    functions that the compiler inlined count for their caller.
    """
    out: dict[str, Any] = {}
    n = trace_steps(trace)
    mcu = T.HEADLINE_MCU
    for name in names:
        prof = run_harness(build, mcu, firmware_path(build, mcu, name), trace, "--profile", "1")
        out[name] = {fn: round(c / n, 1) for fn, c in prof["profile"]}
    return out

