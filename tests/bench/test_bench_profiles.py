"""The build profiles of cfql.mcu.targets (the CFQL learner's size profile, and with it the
behaviours' parameters fixed at compile time) give the default's outputs bit for bit on the
recorded trace bench/traces/reference.csv, on the host and on the emulated MCUs (the committed
outputs of bench/results/mcu.json are the default's); in the tiny profile (-flto, no explore
layer) the fixed controller runs on the smallest part, with outputs of its own."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest
from benchtest_util import BENCH, make, needs_avr

from cfql.mcu import targets as T

TRACE = BENCH / "traces" / "reference.csv"
STEPS = ("cfql", "controller_cfql")
SIZE = " ".join(f"-D{d}" for d in T.PROFILES["size"].defines)
FIXED = " ".join(f"-D{d}" for d in T.PROFILES["fixed"].defines)


def _replay(build: Path, name: str, defines: str) -> str:
    """Hex of the host build's outputs of step ``name`` over the reference trace."""
    make(build, f"{build}/host/replay_{name}", CORE_DEFINES=defines)
    proc = subprocess.run([str(build / "host" / f"replay_{name}"), str(TRACE)],
                          capture_output=True, text=True, check=True)
    return proc.stdout.strip()


@pytest.mark.parametrize("name", STEPS)
def test_size_profile_replays_the_trace_like_the_default(tmp_path: Path, name: str) -> None:
    default = _replay(tmp_path / "default", name, "")
    size = _replay(tmp_path / "size", name, SIZE)
    fixed = _replay(tmp_path / "fixed", name, FIXED)
    assert len(default) == 2 * len(TRACE.read_text().splitlines()[1:]) * (
        4 if name == "cfql" else 5)
    assert size == default
    assert fixed == default


@needs_avr
def test_size_profile_on_the_mcus_matches_the_committed_outputs(tmp_path: Path) -> None:
    out = tmp_path / "size.json"
    proc = subprocess.run([sys.executable, str(BENCH / "run_bench.py"), "--names",
                           ",".join(STEPS), "--define", SIZE[2:], "--build", str(tmp_path / "b"),
                           "--json", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    measured = json.loads(out.read_text())
    committed = json.loads((BENCH / "results" / "mcu.json").read_text())
    for name in STEPS:
        expected = committed[T.HEADLINE_MCU][name]["outputs_sha256"]
        host = hashlib.sha256(bytes.fromhex(_replay(tmp_path / "host", name, ""))).hexdigest()
        assert host == expected, name
        for mcu, rows in measured.items():
            if mcu in ("bench", "targets") or not rows.get(name, {}).get("fits"):
                continue
            assert rows[name]["outputs_sha256"] == expected, (mcu, name)


@needs_avr
def test_fixed_controller_fits_and_runs_the_smallest_part_with_lto(tmp_path: Path) -> None:
    out = tmp_path / "fixed.json"
    prof = T.PROFILES[T.TINY_PROFILE]
    proc = subprocess.run([sys.executable, str(BENCH / "run_bench.py"), "--names",
                           "controller_cfql", "--mcus", T.TINY_MCU,
                           *(["--lto"] if prof.lto else []),
                           *[a for d in prof.defines for a in ("--define", d)],
                           "--build", str(tmp_path / "b"), "--json", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    row = json.loads(out.read_text())[T.TINY_MCU]["controller_cfql"]
    committed = json.loads((BENCH / "results" / "mcu.json").read_text())
    part = T.MCUS[T.TINY_MCU]
    assert row["fits"] is True, row
    assert row["flash_bytes"] <= part.flash_bytes
    assert row["ram_bytes"] + row["stack_peak_bytes"] <= part.ram_bytes
    assert row["host_bit_exact"] is True
    # The committed tiny-profile figures are this build's; its outputs are the default's only
    # if the profile says so (it leaves the explore layer out, so it navigates otherwise).
    tiny = committed["profiles"][T.TINY_PROFILE][T.TINY_MCU]["controller_cfql"]
    assert (tiny["flash_bytes"], tiny["ram_bytes"]) == (row["flash_bytes"], row["ram_bytes"])
    assert row["outputs_sha256"] == tiny["outputs_sha256"]
    head = committed[T.HEADLINE_MCU]["controller_cfql"]["outputs_sha256"]
    assert (row["outputs_sha256"] == head) == prof.same_outputs


@needs_avr
def test_8_bit_q_values_build_and_match_the_host(tmp_path: Path) -> None:
    # CFQL_CFQL_Q_BITS=8 is another fixed point (its outputs are its own), but its images
    # must build, fit the 37-byte state and replay the trace on the MCUs as on the host.
    lines = TRACE.read_text().splitlines()[:401]
    trace = tmp_path / "prefix.csv"
    trace.write_text("\n".join(lines) + "\n")
    out = tmp_path / "q8.json"
    proc = subprocess.run([sys.executable, str(BENCH / "run_bench.py"), "--names", "cfql",
                           "--define", "CFQL_CFQL_Q_BITS=8", "--define", "CFQL_Q_SHIFT=4",
                           "--trace", str(trace), "--build", str(tmp_path / "b"),
                           "--json", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())
    for mcu in T.BENCH_MCUS:
        assert rows[mcu]["cfql"]["state_bytes"] == 37
        assert rows[mcu]["cfql"]["host_bit_exact"] is True
