"""The cost side of one configuration: its firmware on the MCU, and the integer-only proof.

Both run the repository's own tools as subprocesses, with the configuration's compile-time
options (and, for the benchmark firmware, its run-time parameters):

- ``bench/run_bench.py --names ...``: builds the learner's benchmark step and the whole robot
  controller with ``avr-gcc -Os`` for every benchmarked MCU, runs them in simavr over the
  recorded sensor trace (cycles per step, flash, static RAM, state bytes, peak stack), and fails
  unless the MCU's outputs equal the host build's byte for byte;
- ``core/scripts/avr_check.py``: no multiply, divide or float routine in the learner and the
  controller on the ATtiny85 (no hardware multiplier), and no ``mul`` instruction on the
  ATmega328P.

A CFQL configuration is also built as it fits the ATtiny45: its options with the size profile
and the behaviours' parameters fixed at compile time (``CFQL_PROFILE_SIZE=1``,
``CFQL_FIXED_BEHAVIOURS=1``, the same outputs as its own build), linked with ``-flto`` as the
Arduino IDE links, and run on the emulated ATtiny45; the integer-only proof covers that build.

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

from cfql.tradeoff.cores import build_dir, source_root
from cfql.tradeoff.grid import Config

#: Benchmark steps of each learner: its own step, then the whole robot controller.
STEPS = {"cfql": ("cfql", "controller_cfql"), "fql": ("fql", "controller_fql"),
         "ql": ("ql_float", "controller_ql")}
#: The MCU whose cycles and bytes are the sweep's headline figures.
HEADLINE_MCU = "atmega328p"
#: The ATtiny45 build of a CFQL configuration: these options on top of its own, and -flto.
TINY_MCU = "attiny45"
TINY_DEFINES = ("CFQL_PROFILE_SIZE=1", "CFQL_FIXED_BEHAVIOURS=1")


class CostError(RuntimeError):
    """Building, emulating or checking a configuration's firmware failed."""


def _run(cmd: list[str]) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=source_root())
    if proc.returncode != 0:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-8:])
        raise CostError(f"{' '.join(cmd[1:3])} failed ({proc.returncode}):\n{tail}")
    return proc.stdout


def _tiny_flags(flags: list[str]) -> list[str]:
    """The benchmark flags of a configuration's ATtiny45 build."""
    return [f for f in flags if f.split("=")[0] not in {d.split("=")[0] for d in TINY_DEFINES}
            ] + list(TINY_DEFINES)


def _mcu_figures(cfg: Config, work: Path, tiny: bool = False) -> dict[str, Any]:
    root = source_root()
    flags = _tiny_flags(cfg.bench_defines()) if tiny else cfg.bench_defines()
    extra = ["--mcus", TINY_MCU, "--lto"] if tiny else []
    key = hashlib.sha256(" ".join([cfg.agent, *flags, *extra]).encode()).hexdigest()[:16]
    out = work / ("tiny.json" if tiny else "mcu.json")
    cmd = [sys.executable, str(root / "bench" / "run_bench.py"), "--names",
           ",".join(STEPS[cfg.agent]), "--build", str(build_dir() / "mcu" / key),
           "--json", str(out), *extra]
    for flag in flags:
        cmd += ["--define", flag]
    _run(cmd)
    return json.loads(out.read_text())


def _integer_proof(cfg: Config, work: Path) -> dict[str, Any]:
    root = source_root()
    out = work / "avr_check.json"
    cmd = [sys.executable, str(root / "core" / "scripts" / "avr_check.py"), "--only", "cfql",
           "--only", "controller_cfql", "--only", "controller_cfql_fixed_lto", "--json", str(out)]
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
    with tempfile.TemporaryDirectory(prefix="cfql-tradeoff-") as tmp:
        mcu = _mcu_figures(cfg, Path(tmp))
        if cfg.agent == "cfql":
            t45 = _mcu_figures(cfg, Path(tmp), tiny=True)[TINY_MCU]
            tiny = {"defines": _tiny_flags([f"{k}={v}" for k, v in cfg.defines]),
                    "learner": _step_figures(t45.get(learner, {})),
                    "controller": _step_figures(t45.get(controller, {}))}
        proof = _integer_proof(cfg, Path(tmp)) if cfg.agent == "cfql" else None
    mcus = sorted(m for m in mcu if isinstance(mcu[m], dict) and learner in mcu[m])
    per_mcu = {m: {"learner": _step_figures(mcu[m][learner]),
                   "controller": _step_figures(mcu[m].get(controller, {}))} for m in mcus}
    return {"mcu": per_mcu, "tiny": tiny, "integer_proof": proof,
            "trace_sha256": mcu.get("bench", {}).get("trace_sha256")}


def headline(cost: dict[str, Any]) -> dict[str, Any]:
    """The row fields of ``tradeoff.json`` from :func:`measure`'s figures (ATmega328P)."""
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
        row["attiny45_build"] = {
            "defines": tiny["defines"],
            "learner_cycles": {"median": t.get("cycles_per_step_median"),
                               "max": t.get("cycles_per_step_max")},
            "flash_bytes": c.get("flash_bytes"), "ram_bytes": c.get("ram_bytes"),
            "stack_peak_bytes": c.get("stack_peak_bytes"),
            "fits": bool(c.get("fits", False)),
        }
    return row

