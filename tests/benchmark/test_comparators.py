"""Competent comparators: the reflexes' closed forms, the fuzzy rule base against the C core,
the exhaustive table search (planted optima, a per-robot reference), its cache, and the CLI."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from cfql.benchmark import best_table as bt
from cfql.benchmark.policies import (
    ALL_BASELINES,
    COMPARATORS,
    FuzzyTablePolicy,
    GreedyPolicy,
    TablePolicy,
    baseline,
    ql_thresholds,
    table1_state,
)
from cfql.cli import main
from cfql.fileio import dumps_json
from cfql.rewards import action_pairs, avoid_speed, forward_step_m, progress_level
from cfql.sim import SimParams, World, load_arena, resolve_arena

FAR, NEAR = ql_thresholds()
RNG = np.random.default_rng(0)


def _sensors(ir_pairs) -> np.ndarray:
    ir = np.asarray(ir_pairs, dtype=np.int64).reshape(-1, 2)
    return np.column_stack([ir, np.zeros_like(ir)]).astype(np.uint16)


@pytest.fixture(scope="module")
def open_arena():
    return load_arena(resolve_arena("open"))


# --------------------------------------------------------------------------- reflexes


@pytest.mark.parametrize("actions", ["fig8", "fig9"])
def test_reflex_closed_forms(actions):
    left, fwd, right = (tuple(p) for p in action_pairs(actions).tolist())
    readings = [(0, 0), (NEAR, NEAR), (NEAR + 1, 0), (0, NEAR + 1), (NEAR + 1, NEAR + 1),
                (NEAR + 50, NEAR + 1), (NEAR + 1, NEAR + 50), (1023, FAR)]
    expected = {
        "reflex-left": [fwd, fwd, left, left, left, left, left, left],
        "reflex-right": [fwd, fwd, right, right, right, right, right, right],
        # Nearer on the left turns right, nearer on the right (or equally near) turns left.
        "reflex-away": [fwd, fwd, right, left, left, right, left, right],
    }
    for name, want in expected.items():
        got = baseline(name, actions).act(_sensors(readings), RNG)
        assert [tuple(w) for w in got.tolist()] == want, name


def test_wall_followers_closed_forms():
    v = avoid_speed()
    target = (FAR + NEAR) // 2
    spin_away, veer_away, arc_in, ahead = (v, -v), (v, v // 2), (v - v // 4, v), (v, v)
    # (wall-side reading, other reading) for a wall on the left.
    cases = [((0, 0), ahead), ((0, NEAR), ahead), ((1, 0), arc_in), ((target, 0), arc_in),
             ((target + 1, 0), veer_away),
             ((NEAR, 0), veer_away), ((NEAR + 1, 0), spin_away), ((0, NEAR + 1), spin_away),
             ((target + 1, NEAR + 1), spin_away)]
    wl = baseline("wall-left").act(_sensors([c for c, _ in cases]), RNG)
    assert [tuple(w) for w in wl.tolist()] == [w for _, w in cases]
    # The right follower is the mirror image: swap the readings and the wheels.
    wr = baseline("wall-right").act(_sensors([c[::-1] for c, _ in cases]), RNG)
    assert [tuple(w) for w in wr.tolist()] == [w[::-1] for _, w in cases]


@pytest.mark.parametrize("actions", ["fig8", "fig9"])
def test_fuzzy_onehot_is_the_fql_learners_greedy_output(actions):
    onehot = baseline("fuzzy-onehot", actions)
    reactive = baseline("reactive", actions)
    q = np.eye(3)[onehot.choice]  # Each rule's q row one-hot on its hand-written action.
    grid = np.array([(a, b) for a in range(0, 1024, 7) for b in
                     (0, 1, 63, 127, 128, 129, 200, 255, 256, 383, 384, 385, 700, 1023)])
    rand = np.random.default_rng(3).integers(0, 1024, size=(4000, 2))
    s = _sensors(np.vstack([grid, grid[:, ::-1], rand]))
    np.testing.assert_array_equal(onehot.act(s, RNG), GreedyPolicy("fql", q, actions=actions)
                                  .act(s, RNG))
    # At the crisp corners of the partition (one rule fires fully) it is the reactive table.
    crisp = _sensors([(0, 0), (1023, 0), (0, 1023), (1023, 1023)])
    np.testing.assert_array_equal(onehot.act(crisp, RNG), reactive.act(crisp, RNG))


def test_fuzzy_table_follows_its_choices():
    # Every rule "forward": the output is forward whatever the readings.
    pol = FuzzyTablePolicy("all-forward", np.ones(9, dtype=int))
    s = _sensors(np.random.default_rng(1).integers(0, 1024, size=(200, 2)))
    assert (pol.act(s, RNG) == action_pairs("fig8")[1]).all()
    with pytest.raises(ValueError, match="choice"):
        FuzzyTablePolicy("bad", np.full(9, 3))


def test_baseline_names():
    assert set(COMPARATORS) <= set(ALL_BASELINES)
    for name in COMPARATORS:
        if name not in ("best-table", "best-constant"):  # These two run a search.
            assert baseline(name).name == name
    with pytest.raises(ValueError, match="baseline must be one of"):
        baseline("reflex-up")


# --------------------------------------------------------------------------- tables


def test_table_indexing_round_trips():
    tables = bt.all_tables()
    assert tables.shape == (3**9, 9) and len({t.tobytes() for t in tables}) == 3**9
    for k in (0, 1, 2, 3, 4242, 3**9 - 1):
        assert bt.table_index(tables[k]) == k
    assert tables[1].tolist() == [1] + [0] * 8  # Digit s is the action in state s.
    with pytest.raises(ValueError):
        bt.table_index([3] * 9)


def test_search_over_all_tables_finds_the_planted_free_space_optimum(open_arena):
    # From the centre of an empty 1 m arena, 20 steps never bring a wall into the IR range,
    # so only state 0 (both far) is visited: forward there earns +1 per step, a turn on the
    # spot 0. Every table with forward in state 0 scores exactly 20, every other exactly 0.
    start = [np.array([[0.5, 0.5, 0.3]])]
    params = SimParams.noiseless()
    scores = bt.candidate_scores([open_arena], 3**9, bt._wheels_of(
        "table", bt.all_tables(), "fig8"), 1, 20, 0, params, starts=start)
    np.testing.assert_array_equal(scores, np.where(bt.all_tables()[:, 0] == 1, 20.0, 0.0))
    r = bt.search("table", [open_arena], (bt.Round(0, 1, 20), bt.Round(30, 1, 20)), 0,
                  params=params)
    # Random poses may see a wall, but the best must drive forward in free space.
    assert r["best"][0] == 1 and r["n_candidates"] == 3**9
    assert len(r["scores"]) == 3**9 and len(r["rounds"][0]["candidates"]) == 30


def _reference_score(arena, table, start, steps, params) -> float:
    """One robot, one pose at a time, through TablePolicy: the plain loop of evaluate."""
    pol, total = TablePolicy("t", table), 0.0
    for pose in start:
        w = World(arena, 1, params)
        w.reset(pose.reshape(1, 3))
        sensors, before, levels = w.sense(), w.poses, 0
        for _ in range(steps):
            collided = w.step(pol.act(sensors, RNG))
            after, sensors = w.poses, w.sense()
            levels += int(progress_level(before, after, collided, forward_step_m(params))[0])
            before = after
        total += levels / 2.0 - steps
    return total / len(start)


def test_search_finds_the_planted_reflex_and_matches_a_per_robot_reference(open_arena):
    # Facing walls 0.45 m away: forward everywhere drives into it and is refused at every
    # later step; a turn everywhere scores 0; forward while far and a left turn otherwise
    # drives on after turning away. The planted table must win, by the reference's scores too.
    planted = [1, 0, 0, 0, 0, 0, 0, 0, 0]
    cands = np.array([[1] * 9, [0] * 9, [2] * 9, planted, [1, 1, 1, 1, 1, 1, 0, 0, 0]])
    start = np.array([[0.5, 0.5, 0.0], [0.3, 0.6, 2.0]])
    params = SimParams.noiseless()
    scores = bt.candidate_scores([open_arena], len(cands), bt._wheels_of("table", cands, "fig8"),
                                 2, 600, 0, params, starts=[start])
    ref = [_reference_score(open_arena, c, start, 600, params) for c in cands]
    np.testing.assert_array_equal(scores, ref)
    assert int(np.argmax(ref)) == 3 and ref[0] < 0 and ref[1] == 0
    r = bt.search("table", [open_arena], (bt.Round(0, 2, 600),), 0, params=params,
                  candidates=cands)
    assert r["best"] == planted and r["best_index"] == 3


def test_table1_state_drives_the_table_lookup():
    t = np.arange(9) % 3
    s = _sensors([(0, 0), (FAR + 1, 0), (NEAR + 1, NEAR + 1)])
    got = TablePolicy("t", t).act(s, RNG)
    np.testing.assert_array_equal(got, action_pairs("fig8")[t[table1_state(s)]])


# --------------------------------------------------------------------------- cache


def _tiny(cache_dir, seed=0, steps=30):
    arena = load_arena(resolve_arena("cluttered"))
    cands = np.array([[1] * 9, [0] * 9, [1, 0, 0, 2, 0, 0, 2, 2, 0], [1, 2, 2, 0, 2, 2, 0, 0, 0]])
    return bt.cached_search("table", [arena], (bt.Round(0, 3, steps), bt.Round(2, 3, steps)),
                            seed, candidates=cands, cache_dir=cache_dir)


def _only_file(cache_dir):
    files = list((cache_dir / bt.CACHE_SUBDIR).glob("*.json"))
    assert len(files) == 1
    return files[0]


def test_cache_hit_returns_identical_bytes_and_writes_nothing(tmp_path):
    first = _tiny(tmp_path)
    path = _only_file(tmp_path)
    stat = path.stat()
    again = _tiny(tmp_path)
    assert dumps_json(again) == dumps_json(first)
    # A miss always replaces the file (a new inode by the atomic rename): this was a hit.
    assert path.stat().st_ino == stat.st_ino and path.stat().st_mtime_ns == stat.st_mtime_ns
    other = _tiny(tmp_path, seed=1)
    assert other["key"] != first["key"]
    assert len(list((tmp_path / bt.CACHE_SUBDIR).glob("*.json"))) == 2


def _corrupt_truncate(doc_bytes: bytes) -> bytes:
    return doc_bytes[: len(doc_bytes) // 2]


def _corrupt_score(doc_bytes: bytes) -> bytes:
    doc = json.loads(doc_bytes)
    doc["result"]["scores"][0] += 0.5  # The recorded digest no longer matches.
    return dumps_json(doc)


def _corrupt_consistently(doc_bytes: bytes) -> bytes:
    # Re-sign the payload after raising a loser above the best: the digest matches, but the
    # best no longer follows from the scores.
    doc = json.loads(doc_bytes)
    last = doc["result"]["rounds"][-1]
    loser = next(i for i, c in enumerate(last["candidates"])
                 if c != doc["result"]["best_index"])
    last["scores"][loser] = doc["result"]["best_score"] + 100.0
    doc["payload_sha256"] = bt._payload_digest(doc["result"])
    return dumps_json(doc)


@pytest.mark.parametrize("corrupt", [_corrupt_truncate, _corrupt_score, _corrupt_consistently,
                                     lambda b: b"", lambda b: b"[1, 2]\n"])
def test_a_corrupted_cache_is_recomputed(tmp_path, corrupt):
    first = _tiny(tmp_path)
    path = _only_file(tmp_path)
    good = path.read_bytes()
    path.write_bytes(corrupt(good))
    again = _tiny(tmp_path)
    assert dumps_json(again) == dumps_json(first)
    assert path.read_bytes() == good  # Recomputed and stored again, byte for byte.


def test_an_unwritable_cache_still_returns_the_result(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert dumps_json(_tiny(blocker)) == dumps_json(_tiny(tmp_path / "ok"))


def test_the_kernel_digest_follows_code_and_data_not_build_ids_or_debug_info():
    """A rebuild of the same sources gives another build ID and debug information: the search
    cache stays valid. A change in the code or the constants is a new key."""
    from pathlib import Path

    from cfql.mcu.cache import elf_sections
    from cfql.sim import _kernel

    binary = Path(_kernel.__file__).read_bytes()
    sections = {name: (offset, size) for name, _t, _f, _a, offset, size in elf_sections(binary)}
    base = bt.loaded_sections_digest(binary)
    assert bt._kernel_digest() == base

    def flipped(name: str) -> bytes:
        offset, size = sections[name]
        assert size > 0
        at = offset + size // 2
        return binary[:at] + bytes([binary[at] ^ 0xFF]) + binary[at + 1:]

    assert bt.loaded_sections_digest(flipped(".text")) != base
    assert bt.loaded_sections_digest(flipped(".rodata")) != base
    assert bt.loaded_sections_digest(flipped(".note.gnu.build-id")) == base
    debug = [n for n in sections if n.startswith(".debug_") and sections[n][1] > 0]
    for name in debug + [".comment", ".symtab"]:
        if name in sections and sections[name][1] > 0:
            assert bt.loaded_sections_digest(flipped(name)) == base, name
    other = b"MZ not an ELF file"
    assert bt.loaded_sections_digest(other) == hashlib.sha256(other).hexdigest()


# --------------------------------------------------------------------------- CLI


def _cfql(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cfql", *args], capture_output=True,
                          text=True, timeout=300, env=env)


@pytest.mark.parametrize("name", ["reflex-up", "best-tables", "wall", "fuzzy"])
def test_bad_baseline_names_exit_2_with_one_line_and_write_nothing(tmp_path, name):
    out = tmp_path / "out"
    env = {**os.environ, "CFQL_CACHE_DIR": str(tmp_path / "cache")}
    r = _cfql("evaluate", "--baseline", name, "--arena", "open", "--seed", "0",
              "--out", str(out), env=env)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "--baseline" in r.stderr
    assert not out.exists() and not (tmp_path / "cache").exists()


def test_cli_evaluates_a_reflex(tmp_path):
    out = tmp_path / "ev"
    assert main(["evaluate", "--baseline", "reflex-away", "--arena", "cluttered", "--poses",
                 "3", "--steps", "60", "--seed", "2", "--out", str(out)]) == 0
    e = json.loads((out / "eval.json").read_text())
    assert e["policy"] == "reflex-away" and e["source"]["baseline"] == "reflex-away"


def test_cli_best_constant_runs_the_search_once_into_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("CFQL_CACHE_DIR", str(tmp_path / "cache"))
    outs = []
    for k in range(2):
        out = tmp_path / f"ev{k}"
        assert main(["evaluate", "--baseline", "best-constant", "--arena", "cluttered",
                     "--poses", "3", "--steps", "50", "--seed", "1", "--out", str(out)]) == 0
        outs.append((out / "eval.json").read_bytes())
    assert outs[0] == outs[1]
    src = json.loads(outs[0])["source"]
    cached = json.loads(_only_file(tmp_path / "cache").read_text())["result"]
    assert src["search_key"] == cached["key"] and src["best"] == cached["best"]
    assert cached["best"] in bt.constant_grid().tolist()


def test_reflex_left_and_right_are_tables_over_table1_states():
    # A reading is near exactly when its Table 1 level is 2, so the two one-way reflexes are
    # tables: forward where neither level is near, the turn elsewhere.
    s = _sensors(np.random.default_rng(5).integers(0, 1024, size=(3000, 2)))
    near = np.array([3 * a + b for a in range(3) for b in range(3) if 2 in (a, b)])
    for name, turn in (("reflex-left", 0), ("reflex-right", 2)):
        table = np.ones(9, dtype=int)
        table[near] = turn
        np.testing.assert_array_equal(baseline(name).act(s, RNG),
                                      TablePolicy("t", table).act(s, RNG))
