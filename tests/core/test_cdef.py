"""The cffi declarations are generated from the C headers, and a declaration that disagrees
with a header is caught at build time; a core built with a non-default option reaches Python."""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from cfql import _core, rules

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"


def _load(name: str, path: Path):  # noqa: ANN202 (a module object)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


cdef_mod = _load("_cfql_cdef_test", SRC / "cfql" / "_cdef.py")


@pytest.fixture(scope="module")
def cdef() -> str:
    return cdef_mod.generate({})


def test_generated_declarations_agree_with_the_headers(cdef: str) -> None:
    cdef_mod.check(cdef)  # Raises on any disagreement.


def test_every_public_function_and_macro_constant_is_bound() -> None:
    text = "\n".join(p.read_text() for p in sorted((ROOT / "core/include/cfql").glob("*.h")))
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    functions = set(re.findall(r"\b(cfql_\w+)\s*\(", text))
    assert len(functions) > 60
    missing = sorted(f for f in functions if not hasattr(_core.lib, f))
    assert missing == []
    for name in cdef_mod.macro_constants():
        assert isinstance(getattr(_core.lib, name), int), name
    assert _core.lib.CFQL_IR_FAR_THRESHOLD == 100
    assert "CFQL_ROBOT_H" not in cdef_mod.macro_constants()


@pytest.mark.parametrize("old,new", [
    # The example: a narrower argument compiles silently without the check.
    ("uint8_t cfql_cfql_position(uint16_t ir);", "uint8_t cfql_cfql_position(uint8_t ir);"),
    # A wrong return type.
    ("int8_t cfql_reward_avoid(uint16_t ir_left, uint16_t ir_right);",
     "uint8_t cfql_reward_avoid(uint16_t ir_left, uint16_t ir_right);"),
    # A missing argument.
    ("void cfql_escape_reset(cfql_escape_t *e);", "void cfql_escape_reset(void);"),
])
def test_a_wrong_function_declaration_fails_the_check(cdef: str, old: str, new: str) -> None:
    assert old in cdef
    with pytest.raises(RuntimeError, match="disagree"):
        cdef_mod.check(cdef.replace(old, new))


def test_a_wrong_struct_field_fails_the_check(cdef: str) -> None:
    struct = re.search(r"typedef struct\s*\{[^}]*\} cfql_escape_params_t;", cdef).group(0)
    assert "uint16_t level;" in struct
    with pytest.raises(RuntimeError, match="level"):
        cdef_mod.check(cdef.replace(struct, struct.replace("uint16_t level;", "uint8_t level;")))


def test_preprocessing_uses_the_defines() -> None:
    cdef_mod.preprocess({"CFQL_CFQL_DEGREE_BITS": 2})
    with pytest.raises(RuntimeError, match="preprocessing"):
        cdef_mod.preprocess({"CFQL_CFQL_DEGREE_BITS": 9})  # The header's #error fires.
    with pytest.raises(ValueError, match="CFQL_CORE_DEFINES"):
        cdef_mod.parse_defines("CFQL_X=1 -O2")
    assert cdef_mod.parse_defines("A=1 B") == {"A": "1", "B": None}


_PROBE = textwrap.dedent("""
    import json, sys
    import cfql
    cfql.__path__.insert(0, sys.argv[1])
    import numpy as np
    from cfql import _core, rules
    from cfql.controller import RobotBatch
    assert _core.__file__.startswith(sys.argv[1]), _core.__file__
    ir = np.array([(a, b, 0, 0) for a in range(40, 120, 5) for b in range(40, 120, 5)])
    c_avoid = [_core.lib.cfql_reward_avoid(int(a), int(b)) for a, b, _, _ in ir]
    robots = RobotBatch("cfql", len(ir), list(range(len(ir))), mode="avoid")
    robots.step(ir)
    info = robots.last_info()
    print(json.dumps({
        "threshold": rules.IR_FAR_THRESHOLD,
        "python": rules.reward_avoid(ir).tolist(),
        "compact": rules.reward_avoid_compact(ir).tolist(),
        "c": c_avoid,
        "robot_paper": info["reward_avoid_paper"].tolist(),
        "robot_own": info["reward_avoid"].tolist(),
    }))
""")


def test_a_core_built_with_another_threshold_moves_the_python_side(tmp_path: Path) -> None:
    build = _load("_cfql_build_core_test", SRC / "cfql" / "_build_core.py")
    ffi = build.make_ffibuilder({"CFQL_IR_FAR_THRESHOLD": "60"}, relative=False)
    ffi.compile(tmpdir=str(tmp_path), verbose=False)
    pkg = tmp_path / "cfql"
    assert any(p.name.startswith("_core") for p in pkg.iterdir())
    env = dict(os.environ, PYTHONPATH=str(SRC))
    res = subprocess.run([sys.executable, "-c", _PROBE, str(pkg)], capture_output=True,
                         text=True, env=env, check=False, cwd=str(tmp_path))
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)
    assert got["threshold"] == 60 and rules.IR_FAR_THRESHOLD == 100
    assert got["python"] == got["c"] == got["robot_paper"]
    assert got["compact"] == got["robot_own"]
    # The threshold really moved: 80 is far at 100 and near at 60.
    ir_80_80 = (80 - 40) // 5 * 16 + (80 - 40) // 5
    assert got["python"][ir_80_80] == -1
    assert rules.reward_avoid([80, 80]) == 1


_CPP = """
#include "cfql/core.h"
int main() {
    cfql_robot_cfql_t r;
    cfql_robot_cfql_params_t p = cfql_robot_cfql_default_params();
    cfql_sensors_t s = {{0, 0}, {0, 0}};
    cfql_wheels_t w;
    if (cfql_robot_cfql_init(&r, &p) != CFQL_OK) return 1;
    cfql_robot_cfql_step(&r, &s, &w);
    return cfql_reward_avoid(0, 0) == 1 ? 0 : 2;
}
"""


def test_the_public_headers_link_from_cplusplus(tmp_path: Path) -> None:
    cxx = shutil.which(os.environ.get("CXX", "c++"))
    if cxx is None:
        pytest.skip("no C++ compiler")
    cc = os.environ.get("CC", "cc")
    objs = []
    for src in sorted((ROOT / "core/src").glob("*.c")):
        obj = tmp_path / (src.stem + ".o")
        subprocess.run([cc, "-std=c99", "-c", str(src), "-I", str(ROOT / "core/include"),
                        "-o", str(obj)], check=True)
        objs.append(str(obj))
    (tmp_path / "main.cpp").write_text(_CPP)
    exe = tmp_path / "main"
    res = subprocess.run([cxx, "-Wall", "-Wextra", "-Werror", "-I", str(ROOT / "core/include"),
                          str(tmp_path / "main.cpp"), *objs, "-o", str(exe)],
                         capture_output=True, text=True, check=False)
    assert res.returncode == 0, res.stderr  # Undefined references without extern "C".
    assert subprocess.run([str(exe)], check=False).returncode == 0
