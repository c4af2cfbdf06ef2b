"""Processor in the loop on robots that differ from the nominal one (issue "what learning is
for", item 3): the firmware on the emulated ATmega328P drives a variant's motors and reads its
sensors exactly as the host controller does, bit for bit, and the variant really changes the
run (so equality is not that of two runs ignoring ``--robot``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cfql.mcu.navigate import navigate_mcu
from cfql.runs import navigate_run

ROOT = Path(__file__).resolve().parents[2]
ARENA = str(ROOT / "arenas" / "reference.toml")
#: Compared fields of run.json: everything the simulated robot did.
KEYS = ("trajectory", "sensors", "steps", "reached", "path_length_m", "turning_rad",
        "collisions", "robot")
STEPS = 400
#: From start 1 the robot meets a wall within these steps (from start 0 it reaches the light
#: without an IR reading that swapped cables would change).
START = 1
#: A motor variant and two sensor variants.
VARIANTS = ("left-motor-reversed", "ir-swapped", "dead-left-ir")


@pytest.mark.parametrize("robot", VARIANTS)
def test_variant_run_on_the_mcu_equals_the_host(robot: str) -> None:
    mcu = navigate_mcu(ARENA, 0, START, STEPS, "atmega328p", robot=robot)
    host = navigate_run(ARENA, "cfql", 0, START, STEPS, robot=robot)
    assert mcu["mcu"]["host_equal"] is True and mcu["mcu"]["first_mismatch_step"] is None
    for key in KEYS:
        assert mcu[key] == host[key], key
    assert mcu["robot"] == robot
    nominal = navigate_run(ARENA, "cfql", 0, START, STEPS)
    assert nominal["trajectory"] != host["trajectory"], "the variant changed nothing"
    # The controller's own step stays far inside the 32 ms period at 16 MHz.
    assert mcu["mcu"]["busy_share_max"] < 0.05


def test_cli_navigate_mcu_robot_equals_host(tmp_path: Path) -> None:
    """The real commands: ``cfql navigate --mcu atmega328p --robot R`` and ``cfql navigate
    --robot R`` write the same run."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    runs = {}
    for where in ("host", "atmega328p"):
        out = tmp_path / where
        proc = subprocess.run(
            [sys.executable, "-m", "cfql", "navigate", "--mcu", where, "--robot",
             "left-motor-reversed", "--arena", ARENA, "--start", "1", "--seed", "3",
             "--max-steps", "300", "--out", str(out)],
            capture_output=True, text=True, env=env, timeout=300)
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert proc.stderr == ""
        runs[where] = json.loads((out / "run.json").read_text())
    assert runs["atmega328p"]["mcu"]["host_equal"] is True
    for key in KEYS:
        assert runs["atmega328p"][key] == runs["host"][key], key
