"""Policy files: round trip, every kind of damage is a clear error, writes are atomic."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cfql.errors import InputError
from cfql.policy import Policy, c_header, load_policy, policy_bytes, save_policy


def _policy(agent: str = "fql", seed: int = 0) -> Policy:
    rng = np.random.default_rng(seed)
    if agent == "cfql":
        tables = {
            k: rng.integers(0, 65536, size=(9, 3)).astype(np.uint16) for k in ("avoid", "seek")
        }
    else:
        tables = {k: rng.normal(size=(9, 3)).astype(np.float32) for k in ("avoid", "seek")}
    return Policy(agent, tables, {"seed": seed})


@pytest.mark.parametrize("agent", ["ql", "fql", "cfql"])
def test_round_trip_is_exact(tmp_path: Path, agent: str) -> None:
    p = _policy(agent)
    save_policy(tmp_path / "p.json", p)
    q = load_policy(tmp_path / "p.json", agent=agent)
    for name in ("avoid", "seek"):
        assert q.tables[name].dtype == p.tables[name].dtype
        assert np.array_equal(q.tables[name], p.tables[name])
    assert q.meta == {"seed": 0}
    # Same tables, same bytes.
    assert policy_bytes(q) == (tmp_path / "p.json").read_bytes()


def _doc(tmp_path: Path) -> dict:
    save_policy(tmp_path / "p.json", _policy("fql"))
    return json.loads((tmp_path / "p.json").read_text())


def _edit(doc: dict, key: str, value: object, seal: bool = True) -> dict:
    """``doc`` with ``tables.avoid.<key>`` replaced, re-checksummed unless ``seal`` is False."""
    avoid = {**doc["tables"]["avoid"], key: value}
    new = {**doc, "tables": {**doc["tables"], "avoid": avoid}}
    return _reseal(new) if seal else new


def _reseal(doc: dict) -> dict:
    from cfql.policy import _checksum

    doc["sha256"] = _checksum(doc)
    return doc


BAD = {
    "truncated": lambda raw, doc: raw[: len(raw) // 2],
    "empty": lambda raw, doc: b"",
    "binary": lambda raw, doc: bytes(range(256)),
    "edited_value": lambda raw, doc: json.dumps(
        _edit(doc, "values", [9.0] * 27, seal=False)
    ).encode(),
    "foreign_json": lambda raw, doc: b'{"weights": [1, 2, 3]}',
    "wrong_version": lambda raw, doc: json.dumps(_reseal({**doc, "version": 99})).encode(),
    "bad_shape": lambda raw, doc: json.dumps(_edit(doc, "shape", [3, 9])).encode(),
    "nan_value": lambda raw, doc: json.dumps(_edit(doc, "values", [float("nan")] * 27)).encode(),
    "short_values": lambda raw, doc: json.dumps(_edit(doc, "values", [1.0] * 26)).encode(),
    "missing_table": lambda raw, doc: json.dumps(
        _reseal({**doc, "tables": {"avoid": doc["tables"]["avoid"]}})
    ).encode(),
    "wrong_dtype": lambda raw, doc: json.dumps(_edit(doc, "dtype", "uint16")).encode(),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_damaged_file_is_one_line_error(tmp_path: Path, kind: str) -> None:
    doc = _doc(tmp_path)
    raw = (tmp_path / "p.json").read_bytes()
    bad = tmp_path / f"{kind}.json"
    bad.write_bytes(BAD[kind](raw, doc))
    with pytest.raises(InputError) as err:
        load_policy(bad)
    msg = str(err.value)
    assert msg.startswith(str(bad)) and "\n" not in msg


def test_agent_mismatch_is_an_error(tmp_path: Path) -> None:
    save_policy(tmp_path / "p.json", _policy("cfql"))
    with pytest.raises(InputError, match="agent is 'cfql'"):
        load_policy(tmp_path / "p.json", agent="fql")


def test_c_header_compiles_and_holds_the_values(tmp_path: Path) -> None:
    p = _policy("cfql")
    (tmp_path / "policy.h").write_text(c_header(p))
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include "policy.h"\n'
        "int main(void) { for (int i = 0; i < 9; i++) for (int k = 0; k < 3; k++)"
        ' printf("%u\\n", (unsigned)cfql_policy_avoid_q[i][k]); return 0; }\n'
    )
    exe = tmp_path / "main"
    cc = ["cc", "-std=c99", "-Wall", "-Werror", str(tmp_path / "main.c"), "-o", str(exe)]
    subprocess.run(cc, check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    assert [int(v) for v in out.split()] == [int(v) for v in p.tables["avoid"].ravel()]


WRITER = """
import os, sys, time
import numpy as np
from cfql.policy import Policy, save_policy
real_fsync = os.fsync
def slow_fsync(fd):
    print("writing", flush=True)
    time.sleep(30)
os.fsync = slow_fsync
t = np.full((9, 3), 7.0, dtype=np.float32)
save_policy(sys.argv[1], Policy("fql", {"avoid": t, "seek": t}, {"big": "x" * 100000}))
"""


def test_killed_writer_leaves_previous_file_intact(tmp_path: Path) -> None:
    target = tmp_path / "policy.json"
    save_policy(target, _policy("fql"))
    before = target.read_bytes()
    proc = subprocess.Popen(
        [sys.executable, "-c", WRITER, str(target)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "writing"  # The temp file is written, not renamed.
    time.sleep(0.1)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert target.read_bytes() == before
    load_policy(target, agent="fql")
