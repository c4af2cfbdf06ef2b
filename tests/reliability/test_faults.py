"""``cfql faults`` and its fault injection: the damage is what it says, the controller keeps
running, and the outputs are complete."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from tests.reliability.conftest import REPO, run_cfql

from cfql.experiments import faults as F
from cfql.sim import SimParams

REF = str(REPO / "arenas" / "reference.toml")


def test_fault_transforms_damage_one_column_and_copy() -> None:
    rng = np.random.default_rng(0)
    x = rng.integers(0, 1024, size=(5, 4)).astype(np.uint16)
    keep = x.copy()
    expected_column = {"ir_left_stuck_0": (0, 0), "ir_left_stuck_max": (0, 1023),
                       "light_left_dead": (2, 0)}
    for cond in F.CONDITIONS:
        y = F.fault_transform(cond)(x)
        assert np.array_equal(x, keep), "the transform must not modify its input"
        assert y.dtype == np.uint16 and y.shape == x.shape
        if cond in expected_column:
            col, value = expected_column[cond]
            assert np.all(y[:, col] == value)
            others = [c for c in range(4) if c != col]
            assert np.array_equal(y[:, others], x[:, others])
        else:
            assert np.array_equal(y, x)
    with pytest.raises(ValueError):
        F.fault_transform("gremlins")


def test_noise_scaling_scales_every_noise_field() -> None:
    base = SimParams()
    x5 = F.sim_params("noise_x5", base)
    assert x5.slip_noise == pytest.approx(min(5 * base.slip_noise, 0.95))
    for a, b in zip(base.ir_table + base.light_table, x5.ir_table + x5.light_table, strict=True):
        assert b[:2] == a[:2] and b[2] == pytest.approx(5 * a[2])
    assert F.sim_params("ir_left_stuck_0", base) == base
    assert F.scaled_noise(base, 20.0).slip_noise == 0.95  # SimParams needs slip < 1.


def test_stuck_ir_changes_what_the_controller_does() -> None:
    cfg = F.FaultsConfig(arena=REF, seeds=2, nav_steps=400, avoid_steps=200)
    ref = F.navigation(cfg, "ql", "noise_x1")
    stuck = F.navigation(cfg, "ql", "ir_left_stuck_max")
    for r in (ref, stuck):
        assert r["runs"] == 6 and 0.0 <= r["success_rate"] <= 1.0
        assert r["controller_steps"] >= 6 * 1
    # A left IR reading of 1023 keeps obstacle avoidance active at every step, so the robot
    # turns away from a phantom obstacle and never reaches the light in this budget.
    assert stuck["success_rate"] == 0.0


def test_cli_writes_table_figure_and_verdict(tmp_path: Path) -> None:
    out = tmp_path / "f"
    r = run_cfql("faults", "--seeds", "2", "--nav-steps", "300", "--avoid-steps", "200",
                 "--out", str(out))
    assert r.returncode == 0, r.stderr[-3000:]
    doc = json.loads((out / "faults.json").read_text())
    assert set(doc["results"]) == set(F.LEARNERS)
    for agent in F.LEARNERS:
        assert set(doc["results"][agent]) == set(F.CONDITIONS)
        for cond in F.CONDITIONS:
            nav = doc["results"][agent][cond]["navigation"]
            av = doc["results"][agent][cond]["avoid"]
            assert nav["runs"] == 2 * 3 and av["runs"] == 2
            # Every batch step of the avoid run executed: 1 + avoid_steps steps per robot.
            assert av["controller_steps"] == 2 * (200 + 1)
            assert -200 <= av["accumulated"]["min"] <= av["accumulated"]["max"] <= 200
    least = doc["degradation"]["degrades_least"]
    assert least in F.LEARNERS
    md = (out / "faults.md").read_text()
    assert f"**{least.upper()} degrades least**" in md
    assert md.count("\n| ") >= 1 + 3 * len(F.CONDITIONS)
    assert (out / "faults.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "degrades least" in r.stdout
