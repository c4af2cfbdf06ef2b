"""The quick start's set-up: `make reproduce` installs only what the reproduction needs."""

from __future__ import annotations

import os
import subprocess
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _plan(*args: str) -> dict[str, list[str]]:
    env = dict(os.environ, CFQL_SETUP_DRY_RUN="1")
    r = subprocess.run(["bash", str(REPO / "scripts" / "setup.sh"), *args], env=env,
                       capture_output=True, text=True, check=True)
    return {k: v.split() for k, v in (ln.split(":", 1) for ln in r.stdout.splitlines())}


def test_reproduce_set_up_installs_no_test_toolchain() -> None:
    full, repro = _plan(), _plan("--reproduce")
    assert repro["extra"] == ["reproduce"] and full["extra"][0].startswith("test")
    heavy = {"chromium", "clang", "gcc-avr", "simavr", "arduino-builder", "arduino-core-avr"}
    assert heavy <= set(full["debian"]) and not heavy & set(repro["debian"])
    extras = tomllib.loads((REPO / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    assert extras["reproduce"] == ["cfql[plot,mujoco]"]
    assert not any(tool in " ".join(extras["plot"]) for tool in ("pytest", "ruff", "pygame",
                                                                 "platformio"))


def test_make_reproduce_uses_the_reproduce_set_up() -> None:
    r = subprocess.run(["make", "-n", "reproduce"], cwd=REPO, capture_output=True, text=True,
                       check=True)
    assert "setup.sh --reproduce" in r.stdout and "--quick" in r.stdout
    assert "setup.sh\n" not in r.stdout


def test_the_reproduce_extra_has_the_engines_the_reproduction_runs() -> None:
    # The quick run scores its navigation in MuJoCo too ("Does it transfer?"): without MuJoCo
    # in the extra, `make reproduce` on a fresh machine stopped at its first MuJoCo task.
    from cfql.experiments.pipeline import ReproConfig, build_tasks

    tasks = build_tasks(ReproConfig(arena=str(REPO / "arenas" / "reference.toml"), seeds=1,
                                    quick=True), 3)
    engines = {getattr(t, "engine", "cfql") for t in tasks}
    extras = tomllib.loads((REPO / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]

    def resolved(name: str) -> set[str]:
        out = set()
        for req in extras[name]:
            if req.startswith("cfql["):
                for sub in req[5:-1].split(","):
                    out |= {sub} | resolved(sub)
        return out

    assert "mujoco" in engines
    assert {e for e in engines if e != "cfql"} <= resolved("reproduce")
    assert "mujoco" in resolved("all")
