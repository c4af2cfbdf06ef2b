"""docs/api.md, generated from the headers' comments by scripts/api_docs.py, is in sync with
them and covers every public function and struct field the C compiler sees, in every build
whose options change the structs."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "scripts" / "api_docs.py"
PAGE = REPO / "docs" / "api.md"
#: Builds whose options add, remove or retype fields (the options file's check names them).
BUILDS = [{}, {"CFQL_FIXED_BEHAVIOURS": "1"}, {"CFQL_CFQL_Q_BITS": "8", "CFQL_Q_SHIFT": "4"},
          {"CFQL_PROFILE_SIZE": "1"}]


def _cdef_module():  # noqa: ANN202 (a module object)
    spec = importlib.util.spec_from_file_location("_cfql_cdef", REPO / "src/cfql/_cdef.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _declared(defines: dict[str, str]) -> tuple[set[str], dict[str, set[str]]]:
    """Functions and struct fields of the core as the preprocessor leaves them (the cffi cdef,
    which the Python bindings are built from)."""
    cdef = _cdef_module().generate(defines)
    functions = set(re.findall(r"^[\w\s\*]*?\b(cfql_\w+)\(", cdef, re.M))
    structs = {}
    for body, name in re.findall(r"typedef struct\s*\{(.*?)\}\s*(\w+);", cdef, re.S):
        structs[name] = {re.sub(r"\[.*$", "", d.split()[-1]).lstrip("*")
                         for d in body.split(";") if d.strip()}
    return functions, structs


def _page_sections() -> dict[str, str]:
    text = PAGE.read_text(encoding="utf-8")
    parts = re.split(r"^### `(\w+)(?:\(\))?`.*$", text, flags=re.M)
    return dict(zip(parts[1::2], parts[2::2], strict=True))


def test_the_page_is_in_sync_with_the_headers() -> None:
    res = subprocess.run([sys.executable, str(SCRIPT), "--check"], capture_output=True,
                         text=True, check=False)
    assert res.returncode == 0, res.stderr


@pytest.mark.parametrize("defines", BUILDS, ids=lambda d: ",".join(d) or "default")
def test_every_function_and_field_is_documented(defines: dict[str, str]) -> None:
    functions, structs = _declared(defines)
    sections = _page_sections()
    assert len(functions) > 50 and len(structs) > 15  # The whole core, not a fragment.
    assert sorted(functions - set(sections)) == []
    for name, fields in structs.items():
        assert name in sections, name
        documented = set(re.findall(r"^\| `(\w+)` \|", sections[name], re.M))
        assert sorted(fields - documented) == [], name


def test_a_stale_page_is_found(tmp_path: Path) -> None:
    """--check fails on a page that lacks a field the headers have (and leaves it as it is)."""
    stale = tmp_path / "api.md"
    text = PAGE.read_text(encoding="utf-8")
    row = next(line for line in text.splitlines() if line.startswith("| `q_init` |"))
    stale.write_text(text.replace(row + "\n", "", 1), encoding="utf-8")
    before = stale.read_bytes()
    res = subprocess.run([sys.executable, str(SCRIPT), "--check", "--out", str(stale)],
                         capture_output=True, text=True, check=False)
    assert res.returncode == 1 and "not in sync" in res.stderr
    assert stale.read_bytes() == before
