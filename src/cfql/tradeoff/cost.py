"""The cost side of one configuration: its firmware on the MCU, and the integer-only proof.

- :func:`cfql.mcu.measure.mcu_bench` builds the learner's benchmark step and the whole robot
  controller with the configuration's compile-time options (and run-time parameters) for every
  benchmarked MCU (:data:`cfql.mcu.targets.BENCH_MCUS`), runs them in simavr over the recorded
  sensor trace (cycles per step, flash, static RAM, state bytes, peak stack), and fails unless
  the MCU's outputs equal the host build's byte for byte;
- ``core/scripts/avr_check.py`` (a subprocess: it is the core's own checker) proves no
  multiply, divide or float routine in the learner and the controller on the part without a
  hardware multiplier, and no ``mul`` instruction on the one with it
  (:data:`cfql.mcu.targets.PROOF_MCUS`).

A CFQL configuration is also built as it fits the smallest part
(:data:`~cfql.mcu.targets.TINY_MCU`): its options in the build profile
:data:`~cfql.mcu.targets.TINY_PROFILE` (the size profile with the behaviours' parameters fixed
at compile time, linked with ``-flto`` as the Arduino IDE links; the same outputs as its own
build), run on that emulated part; the integer-only proof covers that build.

The float references (FQL, QL) are measured by the same benchmark; they have no integer proof.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from cfql.mcu import cache as C
from cfql.mcu import measure as bench
from cfql.mcu import targets as T
from cfql.tradeoff.cores import build_dir, source_root
from cfql.tradeoff.grid import Config

#: Benchmark steps of each learner: its own step, then the whole robot controller.
STEPS = {"cfql": ("cfql", "controller_cfql"), "fql": ("fql", "controller_fql"),
         "ql": ("ql_float", "controller_ql")}
#: The MCU whose cycles and bytes are the sweep's headline figures.
HEADLINE_MCU = T.HEADLINE_MCU
#: The smallest part, and the profile a CFQL configuration is built in for it.
TINY_MCU = T.TINY_MCU
TINY_PROFILE = T.TINY_PROFILE
#: avr_check's groups of the proof: the learner, the controller, and the controller in the
#: tiny build's profile.
PROOF_GROUPS = ("cfql", "controller_cfql", "controller_cfql_" + TINY_PROFILE.replace("-", "_"))


class CostError(RuntimeError):
    """Building, emulating or checking a configuration's firmware failed."""


def _mcu_figures(cfg: Config, tiny: bool = False) -> dict[str, Any]:
    """The benchmark's figures of ``cfg`` (its own build, or its tiny build)."""
    source_root()
    flags = tuple(cfg.bench_defines())
    if tiny:
        build = bench.Build.for_profile(Path(), TINY_PROFILE, flags, (TINY_MCU,))
    else:
        build = bench.Build(Path(), flags)
    ident = " ".join([cfg.agent, *build.defines, *build.mcus, "lto" if build.lto else ""])
    key = hashlib.sha256(ident.encode()).hexdigest()[:16]
    build = bench.Build(build_dir() / "mcu" / key, build.defines, build.lto, build.mcus)
    # make trusts what is in the folder (its timestamps decide); the folder is kept only while
    # it is exactly what the last successful benchmark left (:func:`cfql.mcu.cache.check_tree`).
    C.check_tree(build.folder, _elf_machine, MAX_BUILD_FILE_BYTES)
    try:
        figures = bench.mcu_bench(bench.DEFAULT_TRACE, STEPS[cfg.agent], build)
    except bench.BenchError as exc:
        raise CostError(str(exc)) from None
    C.record_tree(build.folder, _elf_machine, MAX_BUILD_FILE_BYTES)
    return figures


#: Largest file of a benchmark build folder, bytes.
MAX_BUILD_FILE_BYTES = 64 << 20


def _elf_machine(rel: str) -> int | None:
    """What a file of a benchmark build folder must be: firmware images AVR ELF, the rest is
    only hashed."""
    return C.EM_AVR if rel.endswith(".elf") else None


def _integer_proof(cfg: Config, work: Path) -> dict[str, Any]:
    root = source_root()
    out = work / "avr_check.json"
    cmd = [sys.executable, str(root / "core" / "scripts" / "avr_check.py"), "--json", str(out)]
    for group in PROOF_GROUPS:
        cmd += ["--only", group]
    for k, v in cfg.defines:
        cmd += ["--define", f"{k}={v}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=root)
    found = json.loads(out.read_text()) if out.exists() else {}
    violations = sorted({v for group in found.values() for r in group.values()
                         for v in r["violations"]})
    if proc.returncode != 0 and not violations:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-8:])
        raise CostError(f"avr_check failed ({proc.returncode}):\n{tail}")
    return {"passed": proc.returncode == 0, "violations": violations,
            "mcus": sorted({m for group in found.values() for m in group})}


def _step_figures(fig: dict[str, Any]) -> dict[str, Any]:
    keys = ("cycles_per_step_median", "cycles_per_step_max", "flash_bytes", "ram_bytes",
            "flash_bytes_net", "ram_bytes_net", "state_bytes", "stack_peak_bytes", "fits",
            "host_bit_exact", "reason")
    return {k: fig[k] for k in keys if k in fig}


def measure(cfg: Config) -> dict[str, Any]:
    """Every cost figure of ``cfg``: per MCU, its learner step and its controller; the proof.

    Raises CostError when a build or an emulation fails, or when an integer build's MCU
    outputs differ from the host's.
    """
    learner, controller = STEPS[cfg.agent]
    tiny = None
    mcu = _mcu_figures(cfg)
    if cfg.agent == "cfql":
        t45 = _mcu_figures(cfg, tiny=True)[TINY_MCU]
        tiny = {"defines": T.with_profile([f"{k}={v}" for k, v in cfg.defines], TINY_PROFILE),
                "learner": _step_figures(t45.get(learner, {})),
                "controller": _step_figures(t45.get(controller, {}))}
    with tempfile.TemporaryDirectory(prefix="cfql-tradeoff-") as tmp:
        proof = _integer_proof(cfg, Path(tmp)) if cfg.agent == "cfql" else None
    mcus = sorted(m for m in mcu if isinstance(mcu[m], dict) and learner in mcu[m])
    per_mcu = {m: {"learner": _step_figures(mcu[m][learner]),
                   "controller": _step_figures(mcu[m].get(controller, {}))} for m in mcus}
    return {"mcu": per_mcu, "tiny": tiny, "integer_proof": proof,
            "trace_sha256": mcu.get("bench", {}).get("trace_sha256")}


def headline(cost: dict[str, Any]) -> dict[str, Any]:
    """The row fields of ``tradeoff.json`` from :func:`measure`'s figures (``HEADLINE_MCU``)."""
    m = cost["mcu"][HEADLINE_MCU]
    lrn, ctl = m["learner"], m["controller"]
    tiny = cost.get("tiny")
    runs = [v for mm in cost["mcu"].values() for v in mm.values()]
    runs += [v for k, v in (tiny or {}).items() if k != "defines"]
    exact = all(v.get("host_bit_exact", False) for v in runs if "cycles_per_step_median" in v)
    row = {
        "cycles": {"median": lrn["cycles_per_step_median"], "max": lrn["cycles_per_step_max"]},
        "flash_bytes": lrn["flash_bytes_net"],
        "ram_bytes": lrn["ram_bytes_net"],
        "state_bytes": lrn["state_bytes"],
        "controller": {
            "cycles": {"median": ctl.get("cycles_per_step_median"),
                       "max": ctl.get("cycles_per_step_max")},
            "flash_bytes": ctl.get("flash_bytes"), "ram_bytes": ctl.get("ram_bytes"),
            "stack_peak_bytes": ctl.get("stack_peak_bytes"),
            "fits": {mcu: bool(v["controller"].get("fits", False))
                     for mcu, v in cost["mcu"].items()},
        },
        "host_bit_exact": exact,
        "integer_only": None if cost["integer_proof"] is None else
        cost["integer_proof"]["passed"],
    }
    if tiny is not None:
        t, c = tiny["learner"], tiny["controller"]
        row[f"{TINY_MCU}_build"] = {
            "defines": tiny["defines"],
            "learner_cycles": {"median": t.get("cycles_per_step_median"),
                               "max": t.get("cycles_per_step_max")},
            "flash_bytes": c.get("flash_bytes"), "ram_bytes": c.get("ram_bytes"),
            "stack_peak_bytes": c.get("stack_peak_bytes"),
            "fits": bool(c.get("fits", False)),
        }
    return row

