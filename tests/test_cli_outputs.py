"""An output folder that cannot be created is a one-line error (exit 2) for every command."""

from __future__ import annotations

import subprocess
import sys

import pytest

# /proc accepts no new folders even for root, while os.access() says it is writable.
UNCREATABLE = "/proc/cfql-no-such-folder/out"


@pytest.mark.parametrize(
    "args",
    [
        ["reproduce", "--quick", "--out", UNCREATABLE],
        ["faults", "--quick", "--out", UNCREATABLE],
        ["learn", "--behaviour", "avoid", "--agent", "cfql", "--arena", "reference",
         "--steps", "5", "--seed", "0", "--out", UNCREATABLE],
        ["navigate", "--agent", "fql", "--arena", "reference", "--start", "0", "--seed", "0",
         "--max-steps", "5", "--out", UNCREATABLE],
    ],
    ids=["reproduce", "faults", "learn", "navigate"],
)
def test_uncreatable_out_is_one_line_exit_2(args: list[str]) -> None:
    r = subprocess.run([sys.executable, "-m", "cfql", *args], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr and "cfql-no-such-folder" in r.stderr
