"""Property-based fuzzing (Hypothesis) of the arena and policy loaders against their contract:
every input either loads, or fails with :class:`InputError`, within the time and memory bounds.

Inputs are a valid file with one to three fields replaced by hostile values (huge, tiny,
non-finite and subnormal numbers, integers beyond any float, wrong types, nested containers,
control characters), and raw byte damage of the file's text. The runs are derandomized so CI is
reproducible; ``CFQL_HYPOTHESIS_EXAMPLES`` raises the number of examples for a longer hunt.
Inputs that once broke a loader are pinned below with ``@example``.
"""

from __future__ import annotations

import copy
import json
import math
import os
import resource
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from tests.reliability.conftest import BASE_ARENA

from cfql import policy as P
from cfql.errors import InputError
from cfql.sim import load_arena, validate_arena
from cfql.sim.arena import parse_arena

EXAMPLES = int(os.environ.get("CFQL_HYPOTHESIS_EXAMPLES", "150"))
#: Per input: the hardening targets are 5 s and 500 MB for a whole command.
MAX_SECONDS = 5.0
MAX_PEAK_MB = 1000.0

SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

BASE_DOC = tomllib.loads(BASE_ARENA)

hostile_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 1e-170, 1e-20, 1e-5, 1e6, 1e154, 1e300,
                     1.7976931348623157e308, 45.0, 60.0, 100.0]),
    st.integers(),
    st.sampled_from([10**400, -(10**400), 2**63, 2**64]),
)
hostile_scalars = st.one_of(hostile_numbers, st.booleans(), st.text(max_size=30),
                            st.sampled_from(["a\nb", "x" * 10_000, "\x00", "حلبة"]))
hostile_values = st.recursive(
    hostile_scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=6),
                            st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=20,
)


def _paths(doc: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path (keys and indices) to a value inside ``doc``."""
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, (*prefix, i))
    return out


def _replace(doc: Any, path: tuple, value: Any) -> Any:
    doc = copy.deepcopy(doc)
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


@st.composite
def damaged_docs(draw: st.DrawFn, base: dict) -> dict:
    doc = base
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(doc)
        path = draw(st.sampled_from(paths))
        if draw(st.booleans()):
            doc = _replace(doc, path, draw(hostile_values))
        else:  # A number nudged, so values stay close to valid and reach the deeper checks.
            old = _get(doc, path)
            if isinstance(old, float | int) and not isinstance(old, bool):
                doc = _replace(doc, path, old * draw(st.sampled_from([0, -1, 1e-9, 1e9, 10])))
    return doc


def _get(doc: Any, path: tuple) -> Any:
    for key in path:
        doc = doc[key]
    return doc


def _bounded(fn: Any, *args: Any) -> str:
    """Run fn; it must succeed or raise InputError (one short line) within the time bound,
    and the test process's peak resident memory must stay under :data:`MAX_PEAK_MB` (an
    allocation that grows with a hostile number would blow it)."""
    t0 = time.monotonic()
    try:
        fn(*args)
        outcome = "ok"
    except InputError as exc:
        msg = str(exc)
        assert "\n" not in msg and len(msg) < 2000, msg[:300]
        outcome = "error"
    assert time.monotonic() - t0 <= MAX_SECONDS
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    assert peak <= MAX_PEAK_MB, f"peak {peak:.0f} MB"
    return outcome


def _load_doc(doc: dict) -> None:
    arena = parse_arena(doc, "fuzz.toml", "fuzz")
    validate_arena(arena, "fuzz.toml")


@SETTINGS
@given(damaged_docs(BASE_DOC))
@example(_replace(BASE_DOC, ("obstacles", 0, "size_m"), [1e-300, 0.05]))
@example(_replace(BASE_DOC, ("arena", "width_m"), 10**400))
@example(_replace(BASE_DOC, ("goal", "radius_m"), 1e154))
@example(_replace(BASE_DOC, ("arena", "width_m"), 45.0))
@example(_replace(BASE_DOC, ("name",), "a\nb"))
@example(_replace(BASE_DOC, ("obstacles", 2, "vertices_m"),
                  [[0.0, 0.0], [5e-324, 0.0], [0.05, 0.05], [0.0, 0.05]]))
def test_arena_documents_load_or_fail_cleanly(doc: dict) -> None:
    _bounded(_load_doc, doc)


@st.composite
def damaged_bytes(draw: st.DrawFn, text: bytes) -> bytes:
    data = bytearray(text)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(data)))
        op = draw(st.sampled_from(["flip", "insert", "delete", "nest"]))
        if op == "flip" and i < len(data):
            data[i] = draw(st.integers(0, 255))
        elif op == "insert":
            data[i:i] = draw(st.sampled_from([b"[", b"]", b"{", b"=", b"\n", b"1e999", b"nan",
                                              b"9" * 400, b'"', b"\x00", b"[[obstacles]]\n"]))
        elif op == "delete":
            del data[i : i + draw(st.integers(1, 20))]
        else:
            n = draw(st.integers(1, 3000))
            data[i:i] = b"x = " + b"[" * n + b"]" * n + b"\n"
    return bytes(data)


@SETTINGS
@given(damaged_bytes(BASE_ARENA.encode()))
@example(b"deep = " + b"[" * 5000 + b"]" * 5000 + b"\n" + BASE_ARENA.encode())
def test_arena_files_load_or_fail_cleanly(tmp_path_factory: pytest.TempPathFactory,
                                          data: bytes) -> None:
    f = tmp_path_factory.mktemp("arena") / "fuzz.toml"
    f.write_bytes(data)
    _bounded(load_arena, f)


def _policy_doc() -> dict:
    tables = {n: np.arange(27, dtype=np.float32).reshape(9, 3) for n in ("avoid", "seek")}
    return json.loads(P.policy_bytes(P.Policy("fql", tables, {"seed": 0, "arena": "x"})))


BASE_POLICY = _policy_doc()


def _load_policy_doc(tmp: Path, doc: dict, reseal: bool) -> None:
    if reseal:
        try:
            doc["sha256"] = P._checksum(doc)
        except (TypeError, ValueError, RecursionError):
            pass  # Not JSON-serialisable as a whole; the damaged file is written as is.
    f = tmp / "policy.json"
    try:
        text = json.dumps(doc)
    except (TypeError, ValueError, RecursionError):
        return
    f.write_text(text)
    P.load_policy(f)


@SETTINGS
@given(damaged_docs(BASE_POLICY), st.booleans())
@example(_replace(BASE_POLICY, ("tables", "avoid", "values", 0), 10**400), True)
@example(_replace(BASE_POLICY, ("meta", "seed"), math.nan), True)
@example(_replace(BASE_POLICY, ("version",), True), True)
@example(_replace(BASE_POLICY, ("version",), 1.0), True)
def test_policy_documents_load_or_fail_cleanly(tmp_path_factory: pytest.TempPathFactory,
                                               doc: dict, reseal: bool) -> None:
    tmp = tmp_path_factory.mktemp("policy")
    _bounded(_load_policy_doc, tmp, doc, reseal)


@SETTINGS
@given(damaged_bytes(json.dumps(BASE_POLICY).encode()))
def test_policy_files_load_or_fail_cleanly(tmp_path_factory: pytest.TempPathFactory,
                                           data: bytes) -> None:
    f = tmp_path_factory.mktemp("policy") / "p.json"
    f.write_bytes(data)
    _bounded(P.load_policy, f)
