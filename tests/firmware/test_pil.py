"""Processor in the loop: the Navigation sketch on an emulated ATmega328P / ATtiny85 drives the
simulated robot exactly as the host build of the C core does."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cfql.controller import RobotBatch
from cfql.mcu.navigate import navigate_mcu
from cfql.mcu.pil import PERIOD_S
from cfql.mcu.targets import MCUS as TARGETS
from cfql.runs import navigate_run

REPO = Path(__file__).resolve().parents[2]
ARENA = str(REPO / "arenas" / "reference.toml")
SKETCH = REPO / "core" / "examples" / "Navigation"
MCUS = ("atmega328p", "attiny85")
#: Start 1 meets its first obstacle early: by step 138 the IR pair differs enough to matter.
SHORT = {"start": 1, "seed": 0, "max_steps": 220}


def reverses(mcu: str) -> bool:
    """Whether the Navigation sketch's motor driver on this MCU's board can reverse."""
    return TARGETS[mcu].board.reverses


def expressed(wheels: list[int], mcu: str) -> list[int]:
    """A wheel command as the board's driver expresses it: one that cannot reverse coasts."""
    return wheels if reverses(mcu) else [max(0, w) for w in wheels]


def host_wheels(seed: int, sensors: list[list[int]], mcu: str = "atmega328p"
                ) -> list[list[int]]:
    """The host controller's wheel command for each recorded reading, as the board drives it."""
    robot = RobotBatch("cfql", 1, [seed], mode="navigate")
    out = []
    for row in sensors:
        w, _, _ = robot.step(np.array([row], dtype=np.uint16))
        out.append(expressed([int(w[0, 0]), int(w[0, 1])], mcu))
    return out


def assert_equals_host(run: dict, start: int, seed: int, max_steps: int) -> None:
    mcu = run["mcu"]["name"]
    assert run["mcu"]["host_equal"] is True
    assert run["mcu"]["first_mismatch_step"] is None
    assert run["wheels"] == host_wheels(seed, run["sensors"], mcu)
    if not reverses(mcu):
        return  # Its coasting wheels drive another path than the host's simulated robot.
    host = navigate_run(ARENA, "cfql", start, seed, max_steps)
    for key in ("trajectory", "sensors", "steps", "reached", "path_length_m", "turning_rad",
                "collisions"):
        assert run[key] == host[key], key


@pytest.mark.parametrize("mcu", MCUS)
def test_short_run_equals_host(mcu: str) -> None:
    run = navigate_mcu(ARENA, mcu=mcu, **SHORT)
    assert run["steps"] == SHORT["max_steps"]
    assert_equals_host(run, **SHORT)
    # The run exercises more than one behaviour and both wheels' duty cycles.
    assert len({row[4] for row in run["trajectory"]}) >= 2
    m = run["mcu"]
    assert m["name"] == mcu
    assert m["clock_hz"] == {"atmega328p": 16_000_000, "attiny85": 8_000_000}[mcu]
    assert 0 < m["cycles"]["median"] <= m["cycles"]["max"]
    assert m["busy_share"] == pytest.approx(m["cycles"]["median"] / (PERIOD_S * m["clock_hz"]),
                                            abs=1e-6)
    assert 0 < m["busy_share"] < 1
    limits = {"atmega328p": (32256, 2048), "attiny85": (8192, 512)}[mcu]
    assert 1000 < m["flash_bytes"] <= limits[0]
    assert 100 < m["ram_bytes"] + m["peak_stack_bytes"] <= limits[1]


def test_swapped_adc_channels_are_caught(tmp_path: Path) -> None:
    """A build that reads the right IR sensor as the left one (and vice versa) must fail the
    equality check, so the check cannot pass silently."""
    broken = tmp_path / "Navigation"
    shutil.copytree(SKETCH, broken)
    ino = broken / "Navigation.ino"
    text = ino.read_text()
    good = "static const uint8_t SENSOR_PIN[4] = {A0, A1, A2, A3};"
    assert good in text
    ino.write_text(text.replace(good, "static const uint8_t SENSOR_PIN[4] = {A1, A0, A2, A3};"))
    run = navigate_mcu(ARENA, mcu="atmega328p", sketch=broken, **SHORT)
    assert run["mcu"]["host_equal"] is False
    assert run["mcu"]["first_mismatch_step"] is not None
    with pytest.raises(AssertionError):
        assert_equals_host(run, **SHORT)


def test_clock_changes_cycles_not_commands() -> None:
    fast = navigate_mcu(ARENA, mcu="atmega328p", start=0, seed=3, max_steps=60)
    slow = navigate_mcu(ARENA, mcu="atmega328p", start=0, seed=3, max_steps=60,
                        clock_hz=1_000_000)
    assert fast["wheels"] == slow["wheels"] and fast["trajectory"] == slow["trajectory"]
    assert slow["mcu"]["clock_hz"] == 1_000_000
    # The ADC runs at 125 kHz at both clocks, so a conversion costs 16x fewer CPU cycles at 1 MHz.
    assert slow["mcu"]["cycles"]["median"] < fast["mcu"]["cycles"]["median"]
    assert slow["mcu"]["busy_share"] > fast["mcu"]["busy_share"]


def _cli(args: list[str], env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cfql", *args], capture_output=True, text=True,
                          env=env or os.environ.copy(), cwd=REPO)


def test_cli_writes_the_mcu_block(tmp_path: Path) -> None:
    out = tmp_path / "run"
    p = _cli(["navigate", "--agent", "cfql", "--arena", "reference", "--start", "1", "--seed",
              "0", "--max-steps", "50", "--mcu", "attiny85", "--out", str(out)])
    assert p.returncode == 0, p.stderr
    run = json.loads((out / "run.json").read_text())
    assert set(run["mcu"]) >= {"name", "clock_hz", "cycles", "busy_share", "flash_bytes",
                               "ram_bytes", "peak_stack_bytes"}
    assert set(run["mcu"]["cycles"]) == {"median", "max"}
    assert run["mcu"]["host_equal"] is True
    assert (out / "trajectory.png").is_file()
    assert re.search(r"attiny85 at 8000000 Hz", p.stdout)


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--agent", "fql", "--mcu", "atmega328p"], "--mcu atmega328p"),
        (["--agent", "cfql", "--mcu", "esp32"], "--mcu"),
        (["--agent", "cfql", "--mcu", "attiny85", "--mcu-clock-hz", "0"], "--mcu-clock-hz"),
        (["--agent", "cfql", "--mcu", "attiny85", "--mcu-clock-hz", "100"], "100 Hz"),
        (["--agent", "cfql", "--mcu-clock-hz", "8000000"], "--mcu-clock-hz"),
        (["--agent", "cfql", "--mcu", "atmega328p", "--policy", "nope.json"], "--policy"),
    ],
)
def test_cli_rejects_bad_mcu_options(extra: list[str], needle: str, tmp_path: Path) -> None:
    out = tmp_path / "run"
    p = _cli(["navigate", "--arena", "reference", "--start", "0", "--seed", "0", "--max-steps",
              "5", "--out", str(out), *extra])
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and needle in p.stderr
    assert not out.exists()


def test_cli_without_arduino_builder_is_one_line(tmp_path: Path) -> None:
    """On a machine without the Arduino build engine, --mcu names what to install."""
    env = os.environ.copy()
    env["PATH"] = str(tmp_path)  # Nothing on PATH: no arduino-builder, no gcc.
    env["PYTHONPATH"] = str(REPO / "src")
    out = tmp_path / "run"
    p = _cli(["navigate", "--agent", "cfql", "--arena", "reference", "--start", "0", "--seed",
              "0", "--max-steps", "5", "--mcu", "atmega328p", "--out", str(out)], env)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "arduino-builder" in p.stderr
    assert "Traceback" not in p.stderr and not out.exists()


@pytest.mark.slow
@pytest.mark.parametrize("mcu", MCUS)
@pytest.mark.parametrize("start", [0, 1, 2])
def test_reference_starts_reach_the_light_as_on_the_host(mcu: str, start: int) -> None:
    # The navigation budget of `cfql navigate` (start 0 takes 5704 steps at seed 0).
    run = navigate_mcu(ARENA, start=start, seed=0, max_steps=10_000, mcu=mcu)
    # A robot whose driver cannot reverse cannot turn on the spot out of a contact.
    assert run["reached"] is True or not reverses(mcu)
    assert_equals_host(run, start, 0, 10_000)
    assert {row[4] for row in run["trajectory"]} >= ({"avoid", "seek", "stop"} if
                                                     run["reached"] else {"avoid"})


@pytest.mark.parametrize("mcu", MCUS)
def test_random_readings_match_the_host_controller(mcu: str) -> None:
    """Readings over the whole 10-bit range (0 and 1023 included) reach the firmware exactly:
    fed the same random readings, the MCU and the host controller command the same wheels and
    choose the same behaviour at every step."""
    from cfql.controller import component_seeds
    from cfql.mcu.pil import McuRobot, build_firmware

    rng = np.random.default_rng(7)
    readings = rng.integers(0, 1024, size=(1500, 4), dtype=np.uint16)
    readings[::50] = 1023
    readings[1::50] = 0
    readings[200:700, :2] = rng.integers(0, 90, size=(500, 2))  # No obstacle: seek and stop run.
    readings[400:700, 2:] = rng.integers(280, 400, size=(300, 2))
    host = RobotBatch("cfql", 1, [11], mode="navigate")
    seen = set()
    with McuRobot(build_firmware(mcu), component_seeds(11)) as robot:
        for t, row in enumerate(readings):
            wheels, behaviour, _ = robot.step(row)
            hw, hb, _ = host.step(row[None, :])
            assert (list(wheels), behaviour) == (
                expressed([int(hw[0, 0]), int(hw[0, 1])], mcu), int(hb[0])), t
            seen.add(behaviour)
    assert seen == {0, 1, 2, 3}
