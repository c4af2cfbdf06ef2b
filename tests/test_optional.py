"""Optional extras: a missing plotting, GIF or Gymnasium dependency names its pip extra."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from cfql._optional import DependencyNotInstalled, require

ROOT = Path(__file__).resolve().parents[1]


def _without(module: str, code: str) -> subprocess.CompletedProcess:
    # None in sys.modules makes every import of the module fail, as when it is not installed.
    prog = f"import sys\nsys.modules[{module!r}] = None\n" + textwrap.dedent(code)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run([sys.executable, "-c", prog], capture_output=True, text=True,
                          env=env, cwd=str(ROOT), check=False)


def test_require_returns_the_module_when_installed() -> None:
    assert require("matplotlib", "figures").__name__ == "matplotlib"


@pytest.mark.parametrize("module,importer,extra", [
    ("matplotlib", "import cfql.experiments.figures", "plot"),
    ("PIL", "import cfql.experiments.replay", "plot"),
])
def test_a_missing_extra_says_how_to_install_it(module: str, importer: str, extra: str) -> None:
    res = _without(module, f"""
        from cfql._optional import DependencyNotInstalled
        try:
            {importer}
        except DependencyNotInstalled as exc:
            print(exc)
    """)
    assert res.returncode == 0, res.stderr
    assert f"pip install cfql[{extra}]" in res.stdout


def test_the_cli_reports_a_missing_extra_in_one_line(tmp_path: Path) -> None:
    res = _without("matplotlib", f"""
        from cfql.cli import main
        sys.exit(main(["arena", "show", "reference", "--out", {str(tmp_path / "o.png")!r}]))
    """)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install cfql[plot]" in lines[0], res.stderr


def test_reproduce_without_mujoco_stops_before_any_work(tmp_path: Path) -> None:
    # Its transfer runs need MuJoCo; it used to stop at the first of them, after minutes.
    out = tmp_path / "results"
    res = _without("mujoco", f"""
        from cfql.cli import main
        sys.exit(main(["reproduce", "--quick", "--out", {str(out)!r}]))
    """)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install 'cfql[mujoco]'" in lines[0], res.stderr
    assert "reproduce:" not in res.stdout + res.stderr and not out.exists()


def test_another_missing_module_is_not_blamed_on_the_extra() -> None:
    with pytest.raises(ModuleNotFoundError) as info:
        require("matplotlib.no_such_submodule", "figures")
    assert not isinstance(info.value, DependencyNotInstalled)
