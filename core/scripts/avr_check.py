#!/usr/bin/env python3
"""Integer-only proof and footprint of the compact learners on 8-bit AVR MCUs.

For every group below and every MCU of ``cfql.mcu.targets.PROOF_MCUS`` (one
with no hardware multiplier, so any run-time product or quotient becomes a
libgcc call; one with it, the Arduino Uno's, where gcc silently uses the
``mul`` instruction instead), this script compiles the group's sources with
Debian's ``avr-gcc`` and the AVR flags of ``cfql.mcu.targets``, links them
with a ``main()`` that calls every public function (so nothing is discarded),
and FAILS (exit 1) when

* the linked image contains a libgcc multiply/divide routine (``__mulqi3``,
  ``__mulhi3``, ``__mulsi3``, ``__muldi3``, any ``__*mul*``, ``__divmod*``,
  ``__udivmod*``, ``__div*``, ``__udiv*``) or any float routine (``__*sf3``,
  ``__*sf2``, ``__fix*``, ``__float*``, ...);
* the disassembly (on the part with a multiplier) of a function from the group's sources (not the
  harness ``main``) contains ``mul``/``muls``/``mulsu``/``fmul``/``fmuls``/
  ``fmulsu``;
* a learner state is larger than its limit (CFQL: 64 bytes; 69 with its
  decay schedule, CFQL_CFQL_SCHEDULE=1).

It prints flash (.text + .data) and RAM (.data + .bss) of each group's own
code (the functions from its sources, as linked) and of the whole image, and
``sizeof`` of each state struct on each MCU. These are the proof images'
sizes: a controller group's ``main()`` runs init, the single step and the batch
step of two robots, so its image is larger than a firmware's. The
controller's firmware footprint is the MCU benchmark's (``bench/run_bench.py``,
``bench/results/mcu.json``), which builds the same profiles. Before checking the groups it
runs a self-test: deliberately bad images (a run-time ``a * b`` and ``a / b``,
a float product, and a ``q[state][a]`` row-stride-3 index) must be flagged,
so a broken checker cannot pass silently.

Usage::

    python3 core/scripts/avr_check.py                 # self-test + all groups
    python3 core/scripts/avr_check.py --json out.json # also write the figures
    python3 core/scripts/avr_check.py --group NAME:MAIN.c:SRC1.c,SRC2.c[:TYPE]
    python3 core/scripts/avr_check.py --only cfql     # one group (plus self-test)
    python3 core/scripts/avr_check.py --define CFQL_CFQL_DEGREE_BITS=2  # other options

Extra groups (``--group``) take a main file, a comma-separated list of sources
(paths relative to the repository root or absolute) and optionally the state
type whose ``sizeof`` to print. To add a group permanently, append to GROUPS.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field

from cfql.mcu import targets as T

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
CORE = os.path.join(ROOT, "core")
AVR_DIR = os.path.join(CORE, "scripts", "avr")
MCUS = T.PROOF_MCUS
#: The part without a hardware multiplier and the one with it (the self-test's expectations).
NO_MUL = next(m for m in MCUS if not T.MCUS[m].hardware_multiplier)
HAS_MUL = next(m for m in MCUS if T.MCUS[m].hardware_multiplier)
CFLAGS = [*T.AVR_CFLAGS, "-I" + os.path.join(CORE, "include")]


@dataclass
class Group:
    """One image to check: its harness main, the sources under test, state types.

    Attributes:
        name: Label in the report.
        main: C file with ``main()`` calling every public function.
        sources: The code under test (repository-relative paths).
        states: ``(type name, header, limit in bytes or None)`` to measure with sizeof.
        mcus: MCUs to build for.
        flash_target: Flash (bytes) the group's code should fit; reported, not enforced.
        defines: Extra ``-D`` options of the group's build.
        profile: The build profile (``cfql.mcu.targets.PROFILES``): its ``-D`` options come
            before ``defines``; with LTO (as the Arduino IDE links) every function of the
            image is checked, the harness ``main`` included, since the group's code is
            inlined into it.
    """

    name: str
    main: str
    sources: list[str]
    states: list[tuple[str, str, int | None]] = field(default_factory=list)
    mcus: tuple[str, ...] = MCUS
    flash_target: int | None = None
    defines: tuple[str, ...] = ()
    profile: str = "default"

    @property
    def lto(self) -> bool:
        """Whether the group's profile compiles and links with LTO."""
        return T.profile(self.profile).lto

    def flags(self) -> list[str]:
        """The group's ``-D`` options (its profile's, then its own)."""
        return [*(f"-D{d}" for d in T.profile(self.profile).defines), *self.defines]


#: The controller's sources (robot, learners, behaviours, arbiter).
CONTROLLER_CFQL_SOURCES = [
    "core/src/robot_cfql.c",
    "core/src/cfql.c",
    "core/src/cql.c",
    "core/src/shared.c",
    "core/src/rewards.c",
    "core/src/wander.c",
    "core/src/avoid.c",
    "core/src/seek.c",
    "core/src/stop.c",
    "core/src/explore.c",
    "core/src/subsumption.c",
]

# The code under test. The controller and firmware developers extend this list.
GROUPS: list[Group] = [
    Group(
        "cfql",
        "core/scripts/avr/main_cfql.c",
        ["core/src/cfql.c", "core/src/shared.c"],
        [("cfql_cfql_t", "cfql/cfql.h", 64)],
    ),
    Group(
        "cfql_robot",
        "core/scripts/avr/main_cfql_robot.c",
        ["core/src/cfql.c", "core/src/shared.c"],
        [("cfql_cfql_t", "cfql/cfql.h", 64)],
        flash_target=2048,
    ),
    Group(
        "cql",
        "core/scripts/avr/main_cql.c",
        ["core/src/cql.c", "core/src/cfql.c", "core/src/shared.c", "core/src/rewards.c"],
        [("cfql_cql_t", "cfql/cql.h", None)],
    ),
    Group(
        "cfql_size",
        "core/scripts/avr/main_cfql.c",
        ["core/src/cfql.c", "core/src/shared.c"],
        [("cfql_cfql_t", "cfql/cfql.h", 64)],
        profile="size",
    ),
    Group(
        "cfql_schedule",
        "core/scripts/avr/main_cfql.c",
        ["core/src/cfql.c", "core/src/shared.c"],
        [("cfql_cfql_t", "cfql/cfql.h", 69)],
        defines=("-DCFQL_CFQL_SCHEDULE=1",),
    ),
    Group(
        "cfql_q8",
        "core/scripts/avr/main_cfql.c",
        ["core/src/cfql.c", "core/src/shared.c"],
        [("cfql_cfql_t", "cfql/cfql.h", 37)],
        defines=("-DCFQL_CFQL_Q_BITS=8", "-DCFQL_Q_SHIFT=4"),
    ),
    # The whole controller in every build profile of the MCU benchmark (no flash target: the
    # proof image holds the single and the batch step of one robot; the firmware's flash and
    # whether it fits each part are the benchmark's figures). The default profile's image
    # (8.6 KB with the explore layer) is over the ATtiny85's 8 KB, so it is proved on the
    # ATmega328P alone, where a product shows as a mul instruction and a quotient or a float
    # as a libgcc call.
    *[
        Group(
            "controller_cfql" + ("" if p == "default" else "_" + p.replace("-", "_")),
            "core/scripts/avr/main_controller_cfql.c",
            CONTROLLER_CFQL_SOURCES,
            [("cfql_robot_cfql_t", "cfql/robot.h", None)],
            mcus=(T.HEADLINE_MCU,) if p == "default" else MCUS,
            profile=p,
        )
        for p in T.PROFILES
    ],
    Group(
        "example_obstacle_avoidance",
        "core/scripts/avr/main_example.c",
        [
            "core/examples/ObstacleAvoidance/obstacle_avoidance.c",
            "core/src/cfql.c",
            "core/src/shared.c",
            "core/src/rewards.c",
            "core/src/options.c",  # The options check's symbol (cfql.h refers to it).
        ],
        [("cfql_cfql_t", "cfql/cfql.h", 64)],
        mcus=(T.HEADLINE_MCU,),
    ),
]

# Deliberate violations: each must be flagged (self-test of the checker).
SELF_TESTS: list[Group] = [
    Group("bad_mul", "core/scripts/avr/bad_mul.c", []),
    Group("bad_float", "core/scripts/avr/bad_float.c", []),
    Group("bad_stride", "core/scripts/avr/bad_stride.c", []),
]

FORBIDDEN_SYMBOL = re.compile(
    r"^__(?:\w*mul\w*|\w*div\w*|\w*mod[a-z]*\d|\w*[sd]f[23]|fix\w*|float\w*|"
    r"(?:add|sub|neg|cmp|eq|ne|lt|le|gt|ge|unord)[sd]f\w*)$"
)
FORBIDDEN_INSN = {"mul", "muls", "mulsu", "fmul", "fmuls", "fmulsu"}


def _run(cmd: list[str]) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.stderr.write(" ".join(cmd) + "\n" + proc.stdout + proc.stderr)
        raise SystemExit(f"avr_check: command failed: {cmd[0]} (see above)")
    return proc.stdout


def _abs(path: str) -> str:
    return path if os.path.isabs(path) else os.path.join(ROOT, path)


def _defined_functions(obj: str) -> set[str]:
    """Text symbols defined in one object file."""
    out = _run(["avr-nm", "--defined-only", obj])
    rows = [ln.split() for ln in out.splitlines()]
    return {r[2] for r in rows if len(r) == 3 and r[1] in "tT"}


def _symbol_sizes(elf: str) -> dict[str, tuple[str, int]]:
    """Symbol -> (type letter, size in bytes) of a linked image."""
    sizes: dict[str, tuple[str, int]] = {}
    for ln in _run(["avr-nm", "-S", "--defined-only", elf]).splitlines():
        parts = ln.split()
        if len(parts) == 4:
            sizes[parts[3]] = (parts[2], int(parts[1], 16))
    return sizes


def _insns_by_function(elf: str) -> dict[str, list[str]]:
    """Mnemonics of each function in the disassembly of a linked image."""
    funcs: dict[str, list[str]] = {}
    current: list[str] | None = None
    for ln in _run(["avr-objdump", "-d", elf]).splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", ln)
        if m:
            current = funcs.setdefault(m.group(1), [])
            continue
        m = re.match(r"^\s+[0-9a-f]+:\s+(?:[0-9a-f]{2} )+\s*([a-z]+)", ln)
        if m and current is not None:
            current.append(m.group(1))
    return funcs


def _section_sizes(elf: str) -> dict[str, int]:
    sizes: dict[str, int] = {}
    for ln in _run(["avr-size", "-A", elf]).splitlines():
        parts = ln.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def _sizeof(mcu: str, type_name: str, header: str, work: str, defines: tuple[str, ...] = ()) -> int:
    """sizeof(type) for an MCU (and ``-D`` options), read from the size of a probe symbol."""
    src = os.path.join(work, f"probe_{type_name}.c")
    obj = src[:-2] + f".{mcu}.o"
    with open(src, "w", encoding="utf-8") as f:
        f.write(f'#include "{header}"\nunsigned char cfql_probe[sizeof({type_name})] = {{1}};\n')
    _run(["avr-gcc", f"-mmcu={mcu}", *CFLAGS, *defines, "-c", src, "-o", obj])
    return _symbol_sizes(obj)["cfql_probe"][1]


def check_group(group: Group, mcu: str, work: str) -> dict:
    """Builds one group for one MCU and returns its findings and sizes."""
    objs: list[str] = []
    own: set[str] = set()
    lto = [T.LTO_FLAG] if group.lto else []
    for i, src in enumerate([group.main, *group.sources]):
        obj = os.path.join(work, f"{group.name}.{mcu}.{i}.o")
        _run(["avr-gcc", f"-mmcu={mcu}", *CFLAGS, *lto, *group.flags(), "-c", _abs(src), "-o",
              obj])
        objs.append(obj)
        if not group.lto and (i > 0 or not group.sources):
            own |= _defined_functions(obj)
    elf = os.path.join(work, f"{group.name}.{mcu}.elf")
    _run(["avr-gcc", f"-mmcu={mcu}", *T.AVR_LDFLAGS, *lto, *objs, "-o", elf])

    symbols = _symbol_sizes(elf)
    if group.lto:
        own = {fn for fn, (kind, _) in symbols.items() if kind in "tT"}
    violations = sorted(f"libgcc/float routine {s}" for s in symbols if FORBIDDEN_SYMBOL.match(s))
    if mcu == HAS_MUL:
        for fn, insns in sorted(_insns_by_function(elf).items()):
            bad = sorted(set(insns) & FORBIDDEN_INSN)
            if fn in own and bad:
                violations.append(f"{fn} uses {'/'.join(bad)}")
    sections = _section_sizes(elf)
    own_text = sum(size for name, (kind, size) in symbols.items() if name in own and kind in "tT")
    own_data = sum(
        size
        for name, (kind, size) in symbols.items()
        if kind in "dDbB" and not name.startswith("__") and name not in {"avr_in", "avr_out"}
    )
    states = {}
    for type_name, header, limit in group.states:
        size = _sizeof(mcu, type_name, header, work, tuple(group.flags()))
        states[type_name] = size
        if limit is not None and size > limit:
            violations.append(f"sizeof({type_name}) = {size} > {limit} bytes")
    return {
        "violations": violations,
        "code_flash_bytes": own_text,
        "static_ram_bytes": own_data,
        "image_flash_bytes": sections.get(".text", 0) + sections.get(".data", 0),
        "image_ram_bytes": sections.get(".data", 0) + sections.get(".bss", 0),
        "state_bytes": states,
    }


def self_test(work: str) -> bool:
    """The deliberately bad images must be flagged on the MCUs that reveal them."""
    ok = True
    expect = {
        ("bad_mul", NO_MUL): "__mulhi3",
        ("bad_mul", HAS_MUL): "uses mul",
        ("bad_float", NO_MUL): "__mulsf3",
        ("bad_float", HAS_MUL): "__mulsf3",
        ("bad_stride", NO_MUL): "__mulhi3",
    }
    for group in SELF_TESTS:
        for mcu in MCUS:
            key = (group.name, mcu)
            if key not in expect:
                continue
            found = check_group(group, mcu, work)["violations"]
            flagged = any(expect[key] in v for v in found)
            print(f"  self-test {group.name:<12} {mcu:<11} flagged={flagged} ({'; '.join(found)})")
            ok &= flagged
    return ok


def _parse_group(spec: str) -> Group:
    parts = spec.split(":")
    if len(parts) not in (3, 4) or not parts[0] or not parts[1] or not parts[2]:
        raise SystemExit(
            f"avr_check: --group must be NAME:MAIN.c:SRC1.c,SRC2.c[:TYPE] (got {spec})"
        )
    states = [(parts[3], "cfql/core.h", None)] if len(parts) == 4 else []
    return Group(parts[0], parts[1], parts[2].split(","), states)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--group", action="append", default=[], help="NAME:MAIN.c:SRC1.c,SRC2.c[:TYPE]")
    ap.add_argument("--only", action="append", default=[], help="check only these group names")
    ap.add_argument("--json", help="write the figures to this file")
    ap.add_argument("--define", action="append", default=[], metavar="NAME[=VALUE]",
                    help="compile-time option of the core for every group (repeatable)")
    args = ap.parse_args(argv)
    CFLAGS.extend("-D" + d for d in args.define)

    groups = GROUPS + [_parse_group(g) for g in args.group]
    if args.only:
        groups = [g for g in groups if g.name in args.only]
    failed = False
    results: dict[str, dict[str, dict]] = {}
    with tempfile.TemporaryDirectory(prefix="cfql-avr-") as work:
        print("self-test of the checker (each must be flagged):")
        if not self_test(work):
            print("FAIL: the checker missed a deliberate violation")
            failed = True
        header = (
            f"{'group':<27} {'mcu':<11} {'code':>6} {'static':>6} {'image':>6} {'image':>6}  state"
        )
        print("\n" + header)
        print(f"{'':<27} {'':<11} {'flash':>6} {'RAM':>6} {'flash':>6} {'RAM':>6}  sizeof")
        for group in groups:
            for mcu in group.mcus:
                if not all(os.path.exists(_abs(p)) for p in [group.main, *group.sources]):
                    print(f"{group.name:<27} {mcu:<11} skipped: a source does not exist yet")
                    continue
                r = check_group(group, mcu, work)
                results.setdefault(group.name, {})[mcu] = r
                states = ", ".join(f"{k}={v}" for k, v in r["state_bytes"].items())
                print(
                    f"{group.name:<27} {mcu:<11} {r['code_flash_bytes']:>6} "
                    f"{r['static_ram_bytes']:>6} {r['image_flash_bytes']:>6} "
                    f"{r['image_ram_bytes']:>6}  {states}"
                )
                if group.flash_target is not None:
                    within = r["code_flash_bytes"] <= group.flash_target
                    r["flash_target_bytes"] = group.flash_target
                    r["flash_target_met"] = within
                    if not within:
                        print(f"  note: code flash above the {group.flash_target}-byte target")
                for v in r["violations"]:
                    print(f"  VIOLATION: {v}")
                    failed = True
    if args.json:
        with open(args.json + ".tmp", "w", encoding="utf-8") as f:
            json.dump(results, f, indent=2, sort_keys=True)
        os.replace(args.json + ".tmp", args.json)
    ok = "OK: integer-only, no multiply, no divide, states within limits"
    print("\nFAIL" if failed else "\n" + ok)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
