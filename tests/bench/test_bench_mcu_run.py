"""The MCU benchmark end to end on a prefix of the committed trace: complete, deterministic,
and loud about an MCU output that differs from the host build's."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from benchtest_util import BENCH, needs_avr

sys.path.insert(0, str(BENCH))
import run_bench  # noqa: E402

pytestmark = needs_avr


@pytest.fixture(scope="module")
def prefix_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The first 120 steps of bench/traces/reference.csv."""
    lines = run_bench.DEFAULT_TRACE.read_text().splitlines()[:121]
    p = tmp_path_factory.mktemp("trace") / "prefix.csv"
    p.write_text("\n".join(lines) + "\n")
    return p


@pytest.fixture(scope="module")
def results(prefix_trace: Path) -> dict:
    return run_bench.mcu_bench(prefix_trace)


def test_every_step_is_measured_on_the_atmega328p(results: dict) -> None:
    rows = results["atmega328p"]
    assert set(rows) == set(run_bench.NAMES)
    for name, fig in rows.items():
        assert fig["fits"], name
        assert 0 < fig["cycles_per_step_min"] <= fig["cycles_per_step_median"]
        assert fig["cycles_per_step_median"] <= fig["cycles_per_step_max"], name
        assert fig["flash_bytes"] > fig["flash_bytes_net"] > 0, name
        assert fig["ram_bytes"] >= fig["state_bytes"] > 0, name


def test_integer_steps_match_the_host_build(results: dict) -> None:
    for mcu in run_bench.MCUS:
        for name in run_bench.INTEGER_NAMES:
            fig = results[mcu][name]
            if fig.get("fits"):
                assert fig["host_bit_exact"] is True, (mcu, name)


def test_figures_are_deterministic(results: dict, prefix_trace: Path) -> None:
    again = run_bench.mcu_bench(prefix_trace)
    assert again == results


def test_float_is_slower_than_integer_on_the_mcu(results: dict) -> None:
    # No FPU: every float operation is a libgcc call, so each float learner must cost more
    # cycles than its integer counterpart on the same readings.
    rows = results["atmega328p"]
    assert rows["fql"]["cycles_per_step_median"] > rows["cfql"]["cycles_per_step_median"]
    assert rows["ql_float"]["cycles_per_step_median"] > rows["ql_int"]["cycles_per_step_median"]


def test_a_changed_mcu_output_fails_the_run(prefix_trace: Path) -> None:
    # Take the real emulated outputs of CFQL and flip one bit of one byte: the comparison with
    # the host build must raise, naming the step and the byte.
    mcu = "atmega328p"
    run_bench.make(run_bench.BUILD / "harness", run_bench.firmware_path(mcu, "cfql"),
                   run_bench.firmware_path(mcu, "empty"))
    fig = run_bench.measure_one(mcu, "cfql", prefix_trace,
                                run_bench.overhead_cycles(mcu, prefix_trace))
    out = bytearray.fromhex(fig["_outputs_hex"])
    out[10] ^= 1
    fig["_outputs_hex"] = out.hex()
    result = {mcu: {"cfql": fig}, "attiny85": {}}
    with pytest.raises(run_bench.BenchError, match=r"atmega328p/cfql: .* byte 10"):
        run_bench.check_bit_exact(result, prefix_trace, ("cfql",))
