"""The simulator benchmark script runs end to end and reports every figure (no timing asserted)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "bench" / "bench_sim.py"


def test_bench_sim_reports_every_figure(tmp_path: Path, capsys) -> None:
    from cfql.sim import _kernel

    kernel = _kernel.__file__  # Against itself: the comparison runs, its ratio is near 1.
    spec = importlib.util.spec_from_file_location("bench_sim", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "sim.json"
    assert mod.main(["--repeats", "1", "--single-steps", "30", "--batch", "64",
                     "--batch-steps", "3", "--irsim-steps", "3", "--rays", "1", "3",
                     "--blind-steps", "60", "--min-time", "0", "--json", str(out),
                     "--compare-kernel", kernel]) == 0
    res = json.loads(out.read_text())
    keys = ["single_steps_per_s", "single_steps_per_s_noiseless",
            "batch_robot_steps_per_s_threads1", "batch_robot_steps_per_s_noiseless_threads1",
            "batch_robot_steps_per_cpu_s", "batch_robot_steps_per_s_step_sense",
            "batch_robot_steps_per_s_ir_rays1", "batch_robot_steps_per_s_ir_rays3"]
    for k in keys:
        assert res[k] > 0, k
    for key, d in res["spread"].items():
        assert d["min"] <= d["median"] <= d["max"] and d["repeats"] == 1, key
    assert set(res["spread"]) >= set(keys) - {"batch_robot_steps_per_cpu_s_ir_rays1",
                                              "batch_robot_steps_per_cpu_s_ir_rays3"}
    text = capsys.readouterr().out
    assert "3 IR ray(s)" in text and "step_sense" in text and "spread over the repeats" in text
    for arena in ("contact_arena", "reference"):
        assert res[f"contacts_{arena}_robot_steps_per_s"] > 0
        assert res[f"contacts_{arena}_robot_steps_per_cpu_s"] > 0
        # Robots without a controller driving forward press into walls: contacts are timed.
        assert 0.2 < res[f"contacts_{arena}_collided_share"] <= 1, arena
    assert "% of robot-steps collide" in text
    cmp = res["compare_kernel"]
    for name in ("batch_per_cpu_s", "contacts_per_cpu_s"):
        assert cmp[name]["installed"] > 0 and cmp[name]["other"] > 0 and cmp[name]["ratio"] > 0
    assert "installed kernel against" in text
    zero, far, total = res["blind_contacts_ir_rays3"]
    assert 0 <= zero <= far <= 1 and total > 0


def test_kernel_built_from_a_commit_gives_the_installed_kernels_bits(tmp_path: Path) -> None:
    """--compare-commit builds a revision's kernel with its own sources and flags: built at
    HEAD it gives the installed kernel's readings and poses, when the working tree's kernel
    sources are HEAD's (else, while they are being edited, it is only run)."""
    import subprocess

    import numpy as np

    from cfql.sim import SimParams, World, load_arena

    root = BENCH.parents[1]
    if subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                      capture_output=True).returncode != 0:
        import pytest

        pytest.skip("not a git checkout")
    spec = importlib.util.spec_from_file_location("bench_sim", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    other = mod.load_kernel(mod.build_kernel_at("HEAD", str(tmp_path)))
    arena = load_arena(root / "arenas" / "cluttered.toml")

    def run(kernel: object | None) -> bytes:
        import sys

        saved = sys.modules["cfql.sim._kernel"]
        if kernel is not None:
            sys.modules["cfql.sim._kernel"] = kernel
        try:
            world = World(arena, 256, SimParams(), rng=np.random.default_rng(2))
        finally:
            sys.modules["cfql.sim._kernel"] = saved
        world.reset_to_start(np.arange(256) % len(arena.starts))
        rng, out = np.random.default_rng(3), []
        for _ in range(40):
            out.append(world.sense().tobytes())
            out.append(world.step(rng.integers(-100, 101, size=(256, 2))).tobytes())
        return b"".join(out) + world.poses.tobytes()

    same_sources = subprocess.run(
        ["git", "-C", str(root), "diff", "--quiet", "HEAD", "--", "src/cfql/sim/kernel.c",
         "src/cfql/sim/kernel.h", "src/cfql/sim/_build_kernel.py"]).returncode == 0
    theirs = run(other)
    assert len(theirs) == len(run(None))
    if same_sources:
        assert theirs == run(None)
