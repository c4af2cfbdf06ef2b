"""Policy files: a learned q-table saved so it can be reloaded, shared, or flashed to a robot.

Format (version 1), a UTF-8 JSON document, never pickle (a policy file may come from anyone)::

    {
      "format": "cfql-policy",
      "version": 1,
      "agent": "cfql",                      # ql | fql | cfql
      "tables": {                           # one entry per learning behaviour
        "avoid": {"dtype": "uint16", "shape": [9, 3], "values": [...27 numbers, row-major...]},
        "seek":  {"dtype": "uint16", "shape": [9, 3], "values": [...]}
      },
      "meta": {...},                        # free-form provenance (arena, seed, steps, ...)
      "sha256": "..."                       # of the canonical JSON of every other key
    }

``dtype`` is ``float32`` for the QL and FQL learners and ``uint16`` for the compact (integer)
learners of the CFQL robot. Float values are written with enough digits to round-trip float32
exactly. Loading checks the format, version, checksum, agent, table names, shapes, dtypes and
value ranges, and fails with one line naming the file and field. Writes are atomic.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cfql import rules
from cfql.errors import InputError
from cfql.fileio import atomic_write_bytes, read_regular_file

FORMAT = "cfql-policy"
VERSION = 1
AGENTS = ("ql", "fql", "cfql")
SHAPE = (9, 3)
#: Largest policy file read, bytes (a policy is about 2 KB; ``meta`` is free-form but small).
MAX_FILE_BYTES = 1 << 20
#: Deepest nesting of JSON arrays and objects (a policy needs 4; ``meta`` may add a little).
MAX_DEPTH = 16
#: Most digits of a JSON integer (docs/policy-files.md): a table value is at most 65535, a
#: seed below 2**64 (20 digits); 40 digits or more are refused.
MAX_INT_DIGITS = 39
# The dtype of each behaviour's table for each agent.
DTYPES: dict[str, dict[str, str]] = {
    "ql": {"avoid": "float32", "seek": "float32"},
    "fql": {"avoid": "float32", "seek": "float32"},
    "cfql": {"avoid": "uint16", "seek": "uint16"},
}


@dataclass
class Policy:
    """The learned tables of one robot.

    Attributes:
        agent: ``"ql"``, ``"fql"`` or ``"cfql"``.
        tables: Behaviour name (``"avoid"``, ``"seek"``) → q-table of shape (9, 3).
        meta: Provenance, JSON-serialisable.
    """

    agent: str
    tables: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)


def _short(value: Any, limit: int = 40) -> str:
    """``repr(value)`` cut to ``limit`` characters, so a bad value stays one short line."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _checksum(doc: dict[str, Any]) -> str:
    body = {k: v for k, v in doc.items() if k != "sha256"}
    # NaN is allowed here only so a damaged file reaches the value checks of load_policy().
    canon = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(canon.encode()).hexdigest()


def _encode_table(name: str, agent: str, table: np.ndarray) -> dict[str, Any]:
    dtype = DTYPES[agent][name]
    arr = np.asarray(table)
    if arr.shape != SHAPE:
        raise ValueError(f"table {name!r} has shape {arr.shape}, expected {SHAPE}")
    arr = arr.astype(dtype)
    values = (
        [float(v) for v in arr.ravel()] if dtype == "float32" else [int(v) for v in arr.ravel()]
    )
    return {"dtype": dtype, "shape": list(SHAPE), "values": values}


def policy_bytes(policy: Policy) -> bytes:
    """The file content of ``policy`` (deterministic: same tables, same bytes)."""
    if policy.agent not in AGENTS:
        raise ValueError(f"unknown agent {policy.agent!r}")
    doc: dict[str, Any] = {
        "format": FORMAT,
        "version": VERSION,
        "agent": policy.agent,
        "tables": {n: _encode_table(n, policy.agent, t) for n, t in sorted(policy.tables.items())},
        "meta": policy.meta,
    }
    doc["sha256"] = _checksum(doc)
    return (json.dumps(doc, sort_keys=True, indent=1, allow_nan=False) + "\n").encode()


def save_policy(path: str | Path, policy: Policy) -> None:
    """Write ``policy`` to ``path`` atomically (temporary file + rename)."""
    atomic_write_bytes(path, policy_bytes(policy))


def _decode_table(src: str, name: str, agent: str, entry: Any) -> np.ndarray:
    where = f"{src}: tables.{name}"
    if not isinstance(entry, dict) or set(entry) != {"dtype", "shape", "values"}:
        raise InputError(f"{where} must have exactly the keys dtype, shape, values")
    want = DTYPES[agent][name]
    if entry["dtype"] != want:
        raise InputError(
            f"{where}.dtype must be {want!r} for agent {agent!r} (got {_short(entry['dtype'])})"
        )
    if entry["shape"] != list(SHAPE):
        raise InputError(f"{where}.shape must be {list(SHAPE)} (got {_short(entry['shape'])})")
    values = entry["values"]
    if not isinstance(values, list) or len(values) != SHAPE[0] * SHAPE[1]:
        raise InputError(f"{where}.values must be a list of {SHAPE[0] * SHAPE[1]} numbers")
    for i, v in enumerate(values):
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise InputError(f"{where}.values[{i}] must be a number (got {_short(v)})")
        if want == "float32":
            if not math.isfinite(v) or abs(v) > float(np.finfo(np.float32).max):
                raise InputError(f"{where}.values[{i}] must be a finite float32 (got {v!r})")
        elif not isinstance(v, int) or not 0 <= v <= 0xFFFF:
            raise InputError(f"{where}.values[{i}] must be an integer in 0..65535 (got {v!r})")
    return np.array(values, dtype=want).reshape(SHAPE)


class _StrictJSON(ValueError):
    """A JSON document that parses, but that cfql refuses to read."""


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise _StrictJSON(f"key {_short(k)} appears twice in one object")
        out[k] = v
    return out


def _bounded_int(text: str) -> int:
    # Far longer than any valid value; refused before int() spends quadratic time on it.
    # Shorter ones are converted, so the check in _first_problem can name the field.
    if len(text) > 1000:
        raise _StrictJSON(f"an integer of {len(text)} digits is out of range")
    return int(text)


def _first_problem(doc: Any) -> str | None:
    """Where ``doc`` nests too deep or holds a number that is not finite or out of range
    (``"tables.avoid.values[4] is NaN"``), or None; found without recursion."""
    stack: list[tuple[Any, str, int]] = [(doc, "", 0)]
    while stack:
        value, where, d = stack.pop()
        if isinstance(value, dict | list):
            if d >= MAX_DEPTH:
                return f"{where or 'the document'} nests deeper than the limit of {MAX_DEPTH}"
            items = value.items() if isinstance(value, dict) else enumerate(value)
            for k, v in reversed(list(items)):
                sub = f"{where}[{k}]" if isinstance(k, int) else (f"{where}.{k}" if where else k)
                stack.append((v, sub, d + 1))
        elif isinstance(value, float) and not math.isfinite(value):
            return f"{where} is {value!r} (JSON has no NaN or Infinity)"
        elif isinstance(value, int) and not isinstance(value, bool) and (
                len(str(abs(value))) > MAX_INT_DIGITS):
            return f"{where} is an integer of {len(str(abs(value)))} digits, out of range"
    return None


def parse_strict_json(raw: bytes, src: str) -> Any:
    """Parse ``raw`` as JSON, refusing duplicate keys, NaN and Infinity (also as ``1e999``),
    integers of more than :data:`MAX_INT_DIGITS` digits and nesting deeper than
    :data:`MAX_DEPTH`, so every JSON reader sees the same document and the field is named."""
    try:
        doc = json.loads(raw.decode("utf-8"), object_pairs_hook=_no_duplicates,
                         parse_int=_bounded_int)
    except _StrictJSON as exc:
        raise InputError(f"{src}: not a cfql policy file ({exc})") from None
    except RecursionError:
        raise InputError(f"{src}: not a cfql policy file (arrays and objects nest deeper "
                         f"than the limit of {MAX_DEPTH})") from None
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise InputError(f"{src}: not a cfql policy file (not valid JSON; truncated?)") from None
    problem = _first_problem(doc)
    if problem:
        raise InputError(f"{src}: {problem}")
    return doc


def load_policy(path: str | Path, agent: str | None = None) -> Policy:
    """Read and fully validate a policy file.

    Args:
        path: The policy file.
        agent: If given, the file must be for this agent.

    Raises:
        InputError: unreadable, truncated, corrupted (checksum), foreign or mismatched file.
    """
    src = str(path)
    raw = read_regular_file(src, MAX_FILE_BYTES, "policy file")
    doc = parse_strict_json(raw, src)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f"{src}: format must be {FORMAT!r} (not a cfql policy file)")
    version = doc.get("version")
    if type(version) is not int or version != VERSION:
        raise InputError(f"{src}: version must be the integer {VERSION} "
                         f"(got {json.dumps(version)[:40]})")
    expected = {"format", "version", "agent", "tables", "meta", "sha256"}
    if set(doc) != expected:
        extra = sorted(set(doc) ^ expected)
        raise InputError(f"{src}: keys must be {sorted(expected)} (wrong: {extra})")
    if doc["sha256"] != _checksum(doc):
        raise InputError(f"{src}: sha256 does not match the content (corrupted or edited file)")
    file_agent = doc["agent"]
    if file_agent not in AGENTS:
        raise InputError(
            f"{src}: agent must be one of {', '.join(AGENTS)} (got {_short(file_agent)})"
        )
    if agent is not None and file_agent != agent:
        raise InputError(f"{src}: agent is {file_agent!r} but this run needs a {agent!r} policy")
    tables = doc["tables"]
    if not isinstance(tables, dict) or set(tables) != set(DTYPES[file_agent]):
        raise InputError(f"{src}: tables must have exactly {sorted(DTYPES[file_agent])}")
    if not isinstance(doc["meta"], dict):
        raise InputError(f"{src}: meta must be a table of key/value pairs")
    return Policy(
        agent=file_agent,
        tables={n: _decode_table(src, n, file_agent, tables[n]) for n in sorted(tables)},
        meta=doc["meta"],
    )


def c_header(policy: Policy, guard: str = "CFQL_POLICY_H") -> str:
    """The policy as a C header of constant arrays for the firmware (``cfql export``).

    The arrays are ``cfql_policy_<behaviour>_q[9][3]``; ``CFQL_POLICY_STORAGE`` (default empty) can
    be defined as ``PROGMEM`` before inclusion to keep them in flash on AVR.
    """
    ctype = {"float32": "float", "uint16": "uint16_t"}
    lines = [
        f"/* Learned cfql policy for the {policy.agent.upper()} robot, exported by `cfql export`.",
        " * Rows are the 9 rules/states of Table 1, columns the actions left/forward/right. */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "",
        "#include <stdint.h>",
        "",
        "#ifndef CFQL_POLICY_STORAGE",
        "#define CFQL_POLICY_STORAGE",
        "#endif",
        "",
        f'#define CFQL_POLICY_AGENT "{policy.agent}"',
    ]
    if policy.agent == "cfql":  # The fixed point the integer tables were learned at.
        lines.append(f"#define CFQL_POLICY_Q_SHIFT {rules.Q_SHIFT} /* reward 1 = 2^this */")
    actions = policy.meta.get("actions")
    if actions in ("fig8", "fig9"):  # fig8 turns on the spot: the CFQL learner's spin = 1.
        lines.append(f"#define CFQL_POLICY_SPIN {int(actions == 'fig8')} /* {actions} actions */")
    for name in sorted(policy.tables):
        dtype = DTYPES[policy.agent][name]
        table = np.asarray(policy.tables[name]).astype(dtype)
        lines.append("")
        lines.append(
            f"static const {ctype[dtype]} cfql_policy_{name}_q[9][3] CFQL_POLICY_STORAGE = {{"
        )
        for row in table:
            if dtype == "float32":
                cells = ", ".join(f"{float(v)!r}f" for v in row)
            else:
                cells = ", ".join(f"{int(v)}u" for v in row)
            lines.append(f"    {{{cells}}},")
        lines.append("};")
    lines += ["", f"#endif /* {guard} */", ""]
    return "\n".join(lines)
