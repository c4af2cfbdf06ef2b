"""``cfql evaluate`` and ``cfql arena generate``: contracts, determinism, bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from cfql.cli import main


def _cfql(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cfql", *args], capture_output=True,
                          text=True, timeout=300)


def test_evaluate_is_byte_deterministic_per_seed(tmp_path):
    outs = []
    for k in range(2):
        out = tmp_path / f"e{k}"
        assert main(["evaluate", "--baseline", "random", "--arena", "cluttered", "--poses", "5",
                     "--steps", "150", "--seed", "4", "--out", str(out)]) == 0
        outs.append((out / "eval.json").read_bytes())
    assert outs[0] == outs[1]
    other = tmp_path / "other"
    assert main(["evaluate", "--baseline", "random", "--arena", "cluttered", "--poses", "5",
                 "--steps", "150", "--seed", "5", "--out", str(other)]) == 0
    assert (other / "eval.json").read_bytes() != outs[0]
    e = json.loads(outs[0])
    for field in ("paper_reward", "progress_reward", "collisions", "coverage_cells"):
        assert set(e["summary"][field]) >= {"median", "mean", "ci95"}
        assert all(field in p for p in e["per_pose"])
    assert len(e["per_pose"]) == 5


def test_learn_progress_then_evaluate_policy(tmp_path):
    learn = tmp_path / "learn"
    assert main(["learn", "--behaviour", "avoid", "--agent", "cfql", "--arena", "cluttered",
                 "--steps", "3000", "--seed", "1", "--reward", "progress",
                 "--out", str(learn)]) == 0
    lj = json.loads((learn / "learn.json").read_text())
    assert lj["reward"] == "progress" and len(lj["rewards"]) == 3000
    assert set(lj["rewards"]) <= {0, 1, 2, 3, 4}  # CFQL's own scale: the levels.
    assert all(-1 <= r <= 1 for r in lj["rewards_paper_scale"])
    ev = tmp_path / "ev"
    assert main(["evaluate", "--policy", str(learn / "policy.json"), "--arena", "open",
                 "--poses", "4", "--steps", "100", "--seed", "0", "--out", str(ev)]) == 0
    e = json.loads((ev / "eval.json").read_text())
    assert e["source"]["actions"] == "fig8" and e["source"]["agent"] == "cfql"


@pytest.mark.parametrize("args, match", [
    (["--arena", "reference", "--seed", "0"], "give one of"),
    (["--baseline", "spin", "--agent", "ql", "--arena", "reference", "--seed", "0"], "--agent"),
    (["--baseline", "spin", "--arena", "nowhere", "--seed", "0"], "nowhere"),
    (["--baseline", "spin", "--arena", "reference", "--seed", "0", "--poses", "0"], "poses"),
    (["--baseline", "spin", "--arena", "reference", "--seed", "0", "--poses", "5000"], "poses"),
    (["--baseline", "dance", "--arena", "reference", "--seed", "0"], "baseline"),
    (["--baseline", "spin", "--arena", "reference", "--seed", "x"], "seed"),
    (["--policy", "missing.json", "--arena", "reference", "--seed", "0"], "missing.json"),
])
def test_evaluate_bad_input_is_one_line_and_writes_nothing(tmp_path, args, match):
    out = tmp_path / "out"
    r = _cfql("evaluate", *args, "--out", str(out))
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and match in r.stderr
    assert not out.exists()


def test_evaluate_rejects_a_policy_of_another_agent(tmp_path):
    learn = tmp_path / "l"
    assert main(["learn", "--behaviour", "avoid", "--agent", "ql", "--arena", "open", "--steps",
                 "20", "--seed", "0", "--out", str(learn)]) == 0
    r = _cfql("evaluate", "--policy", str(learn / "policy.json"), "--agent", "fql", "--arena",
              "open", "--seed", "0", "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "ql policy" in r.stderr
    assert not (tmp_path / "o").exists()


def test_arena_generate_writes_a_valid_arena(tmp_path):
    out = tmp_path / "g.toml"
    r = _cfql("arena", "generate", "--seed", "3", "--density", "high", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert _cfql("arena", "check", str(out)).returncode == 0
    again = tmp_path / "h.toml"
    assert _cfql("arena", "generate", "--seed", "3", "--density", "high",
                 "--out", str(again)).returncode == 0
    assert out.read_bytes() == again.read_bytes()


@pytest.mark.parametrize("args, match", [
    (["--seed", "-2"], "seed"), (["--seed", "1", "--density", "thick"], "density"),
    (["--seed", "1", "--size-m", "0.2"], "size-m"), (["--seed", "1", "--size-m", "inf"], "size-m"),
    (["--seed", "1", "--size-m", "abc"], "size-m"),
])
def test_arena_generate_bad_input(tmp_path, args, match):
    out = tmp_path / "g.toml"
    r = _cfql("arena", "generate", *args, "--out", str(out))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert match in r.stderr
    assert not out.exists()


def test_arena_generate_out_must_be_toml_in_a_writable_folder(tmp_path):
    r = _cfql("arena", "generate", "--seed", "1", "--out", str(tmp_path / "g.txt"))
    assert r.returncode == 2 and ".toml" in r.stderr
    r = _cfql("arena", "generate", "--seed", "1", "--out", str(tmp_path / "no" / "g.toml"))
    assert r.returncode == 2 and "not writable" in r.stderr
