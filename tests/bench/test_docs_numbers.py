"""The docs' generated blocks are up to date, and every figure of theirs that a committed
results file (bench/results/*.json) holds is the file's figure."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from functools import cache
from typing import Any

import pytest
from benchtest_util import BENCH, ROOT

RESULTS = BENCH / "results"

#: Sentences of the docs with their figures as ``{FILE:dotted.path}`` (FILE.json in
#: bench/results); each must appear in the doc, whitespace aside, with the file's values.
CLAIMS: list[tuple[str, str]] = [
    ("docs/firmware.md",
     "**the whole CFQL controller runs on the emulated ATtiny45 in "
     "{mcu:profiles.tiny.attiny45.controller_cfql.flash_bytes} B of flash and "
     "{mcu:profiles.tiny.attiny45.controller_cfql.ram_bytes} + "
     "{mcu:profiles.tiny.attiny45.controller_cfql.stack_peak_bytes} B of RAM and stack**"),
    ("docs/firmware.md",
     "its learner's longest step is {mcu:profiles.tiny.attiny45.cfql.cycles_per_step_max} "
     "cycles. Without `-flto` the same build misses the ATtiny45 "
     "({mcu:profiles.fixed.attiny45.controller_cfql.flash_bytes} B) and the size profile's "
     "longest step is {mcu:profiles.size.attiny85.cfql.cycles_per_step_max} cycles"),
    ("docs/firmware.md",
     "the default's is {mcu:profiles.default.attiny85.cfql.cycles_per_step_max} on the ATtiny85"),
    ("docs/firmware.md",
     "The learner's static RAM is {mcu:profiles.default.atmega328p.cfql.ram_bytes} B "
     "({mcu:atmega328p.cfql.state_bytes} B of state) on every MCU, its peak stack "
     "{mcu:profiles.default.atmega328p.cfql.stack_peak_bytes} B (default), "
     "{mcu:profiles.size.atmega328p.cfql.stack_peak_bytes} B (size) or "
     "{mcu:profiles.fixed-lto.atmega328p.cfql.stack_peak_bytes} B (linked with `-flto`)"),
    ("docs/firmware.md",
     "On its own it leaves the controller at "
     "{mcu:profiles.size.attiny85.controller_cfql.flash_bytes} B on the ATtiny85"),
    ("docs/firmware.md",
     "learner {options:q-bits-8.atmega328p.cfql.cycles_per_step_median} / "
     "{options:q-bits-8.atmega328p.cfql.cycles_per_step_max} cycles and "
     "{options:q-bits-8.atmega328p.cfql.flash_bytes} B on the ATmega328P, "
     "{options:q-bits-8.attiny85.cfql.cycles_per_step_median} / "
     "{options:q-bits-8.attiny85.cfql.cycles_per_step_max} cycles and "
     "{options:q-bits-8.attiny85.cfql.flash_bytes} B on the ATtiny85 and ATtiny45; with the size "
     "profile {options:q-bits-8-size.atmega328p.cfql.cycles_per_step_median} / "
     "{options:q-bits-8-size.atmega328p.cfql.cycles_per_step_max} cycles and "
     "{options:q-bits-8-size.atmega328p.cfql.flash_bytes} B (ATmega328P), "
     "{options:q-bits-8-size.attiny85.cfql.cycles_per_step_median} / "
     "{options:q-bits-8-size.attiny85.cfql.cycles_per_step_max} cycles and "
     "{options:q-bits-8-size.attiny85.cfql.flash_bytes} B (ATtiny85, ATtiny45). The controller "
     "is then {options:q-bits-8.attiny85.controller_cfql.flash_bytes} B "
     "({options:q-bits-8-size.attiny85.controller_cfql.flash_bytes} B with the size profile) on "
     "the ATtiny85, with {options:q-bits-8.attiny85.controller_cfql.ram_bytes} B of static RAM"),
    ("docs/firmware.md",
     "measures a {options:q-bits-8.atmega328p.cfql.state_bytes}-byte learner state "
     "({options:q-bits-8.atmega328p.cfql.ram_bytes} B static RAM)"),
    ("docs/performance.md",
     "the `tiny` profile, gives {mcu:profiles.tiny.attiny45.controller_cfql.flash_bytes} B, "
     "and it runs there"),
    ("docs/compactness.md",
     "with the explore layer {mcu:profiles.fixed-lto.attiny85.controller_cfql.flash_bytes} B "
     "(`fixed-lto`), without `-flto` {mcu:profiles.fixed.attiny85.controller_cfql.flash_bytes} B "
     "(`fixed`), the size profile alone "
     "{mcu:profiles.size.attiny85.controller_cfql.flash_bytes} B"),
    ("core/README.md",
     "| {mcu:profiles.fixed-lto.atmega328p.controller_cfql.flash_bytes} / "
     "{mcu:profiles.fixed-lto.attiny85.controller_cfql.flash_bytes} B flash, "
     "{mcu:profiles.fixed-lto.attiny85.controller_cfql.ram_bytes} B RAM + "
     "{mcu:profiles.fixed-lto.attiny85.controller_cfql.stack_peak_bytes} B stack |"),
    ("core/README.md",
     "| {mcu:profiles.tiny.atmega328p.controller_cfql.flash_bytes} / "
     "{mcu:profiles.tiny.attiny85.controller_cfql.flash_bytes} B flash, "
     "{mcu:profiles.tiny.attiny85.controller_cfql.ram_bytes} B RAM + "
     "{mcu:profiles.tiny.attiny85.controller_cfql.stack_peak_bytes} B stack |"),
    ("README.md",
     "| whole controller, flash / static RAM (ATmega328P) | "
     "{mcu:atmega328p.controller_ql.flash_bytes} B / "
     "{mcu:atmega328p.controller_ql.ram_bytes} B | "
     "{mcu:atmega328p.controller_fql.flash_bytes} B / "
     "{mcu:atmega328p.controller_fql.ram_bytes} B | "
     "{mcu:atmega328p.controller_cfql.flash_bytes} B / "
     "{mcu:atmega328p.controller_cfql.ram_bytes} B |"),
    ("docs/algorithms.md",
     "CFQL step median {mcu:atmega328p.cfql.cycles_per_step_median}, max "
     "{mcu:atmega328p.cfql.cycles_per_step_max} cycles (ATtiny85: "
     "{mcu:attiny85.cfql.cycles_per_step_median} / {mcu:attiny85.cfql.cycles_per_step_max})"),
    ("docs/algorithms.md",
     "its max cycles ({mcu:atmega328p.cfql.cycles_per_step_max} on the ATmega328P, target 2000), "
     "median ({mcu:atmega328p.cfql.cycles_per_step_median}) and FQL/CFQL ratio "
     "({host:ratios.fql_over_cfql_cycles_median_atmega328p}x)"),
    ("docs/algorithms.md",
     "The whole controller fits an ATtiny45 in one build profile only, `tiny` "
     "({mcu:profiles.tiny.attiny45.controller_cfql.flash_bytes} B of flash, "
     "{mcu:profiles.tiny.attiny45.controller_cfql.ram_bytes} + "
     "{mcu:profiles.tiny.attiny45.controller_cfql.stack_peak_bytes} B of RAM and stack;"),
]
_FIELD = re.compile(r"\{(\w+):([^}]+)\}")


@cache
def _results(name: str) -> dict[str, Any]:
    return json.loads((RESULTS / f"{name}.json").read_text(encoding="utf-8"))


def _value(name: str, path: str) -> Any:
    node: Any = _results(name)
    for key in path.split("."):
        node = node[key]
    return node


def _flat(text: str) -> str:
    return " ".join(text.split())


@pytest.mark.parametrize(("doc", "claim"), CLAIMS, ids=[f"{d}:{i}" for i, (d, _) in
                                                        enumerate(CLAIMS)])
def test_doc_figure_is_the_results_figure(doc: str, claim: str) -> None:
    expected = _FIELD.sub(lambda m: str(_value(m.group(1), m.group(2))), claim)
    assert _flat(expected) in _flat((ROOT / doc).read_text(encoding="utf-8")), expected


def test_the_claims_fail_on_a_changed_figure() -> None:
    # The check itself: a figure one off from the file's is not found in the doc.
    doc, claim = CLAIMS[0]
    path = _FIELD.search(claim)
    assert path is not None
    wrong = _FIELD.sub(lambda m: str(_value(m.group(1), m.group(2)) + 1)
                       if m.group(0) == path.group(0) else str(_value(m.group(1), m.group(2))),
                       claim)
    assert _flat(wrong) not in _flat((ROOT / doc).read_text(encoding="utf-8"))


def test_generated_blocks_are_up_to_date() -> None:
    # The options tables (from the headers' comments, and options.json) and the profiles'
    # table (mcu.json) are what bench/render_docs.py makes of the current sources.
    proc = subprocess.run([sys.executable, str(BENCH / "render_docs.py"), "--check"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_swept_options_defaults_are_the_headers() -> None:
    # docs/compactness.md's table of swept options gives each compile-time option's default:
    # it must be the header's (the generated table's).
    algorithms = (ROOT / "docs" / "algorithms.md").read_text(encoding="utf-8")
    header = {m.group(1): m.group(2).rstrip("u") for m in
              re.finditer(r"^\| `(CFQL_\w+)` \| `([^`]+)` \|", algorithms, re.M)}
    rows = re.findall(r"^\| (`CFQL_[^|]+) \| compile time \| ([^|]+) \|",
                      (ROOT / "docs" / "compactness.md").read_text(encoding="utf-8"), re.M)
    assert len(rows) >= 5
    for names, defaults in rows:
        opts = re.findall(r"`(CFQL_\w+)`", names)
        values = [v.strip() for v in defaults.split(",")]
        assert len(opts) == len(values), names
        for opt, value in zip(opts, values, strict=True):
            assert header[opt] == value, (opt, value, header[opt])


def test_option_costs_are_measured_on_the_committed_trace() -> None:
    assert _value("options", "trace_sha256") == _value("mcu", "bench.trace_sha256")
    assert _value("options", "default.atmega328p.cfql") == {
        k: v for k, v in _value("mcu", "atmega328p.cfql").items()
        if k in _value("options", "default.atmega328p.cfql")}


def test_the_contact_sweep_table_is_the_sweep_file() -> None:
    """docs/mujoco.md's contact sweep rows (tyre friction 1.0) carry the committed sweep's
    figures, and the sweep holds the defaults' manoeuvres as docs/mujoco.md's main table."""
    doc = _flat((ROOT / "docs/mujoco.md").read_text())
    sweep = _results("contact_sweep")
    shown = 0
    for row in sweep["rows"]:
        cells = " | ".join(f"{m['turn_rad']:.2f} / {100 * m['path_m']:.2f}"
                           for m in (row["manoeuvres"][n] for n in
                                     ("wall_pivot", "wall_forward_45", "corner_pivot")))
        line = f"| {cells} | {row['within_target']} of {sweep['manoeuvres']} |"
        if row["wheel_friction"] == 1.0 and line in doc:
            shown += 1
    assert shown == 6
    default = next(r for r in sweep["rows"] if (r["body_friction"], r["motor_torque_limit_nm"],
                                                r["wheel_friction"]) == (0.3, 0.005, 1.0))
    assert default["within_target"] == 6
    assert default["manoeuvres"]["wall_pivot"]["turn_rad"] == 0.6045
