"""``cfql adapt``: a tiny run end to end, its schema, its determinism, its refusals, its ceiling."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cfql.benchmark import best_table, suite
from cfql.benchmark.policies import _REACTIVE
from cfql.benchmark.train import train
from cfql.cli import main
from cfql.experiments import adapt as A
from cfql.schemas import validate

VARIANTS = "nominal,left-motor-reversed"
#: A tiny run: seconds, not minutes (one search round, short runs, few poses).
TINY = ["adapt", "--quick", "--variants", VARIANTS, "--seeds", "2", "--learners", "ql,cfql",
        "--online", "cfql", "--nominal-steps", "300", "--online-steps", "300",
        "--checkpoint-every", "150", "--poses", "2", "--curve-poses", "2", "--eval-steps", "40",
        "--search", "tiny"]
FILES = ("adapt.json", "adapt.md", "adapt.png")


def _run(out: Path, cache: Path, monkeypatch: pytest.MonkeyPatch, jobs: str = "1") -> None:
    monkeypatch.setenv("CFQL_CACHE_DIR", str(cache))  # A cold search cache of its own.
    assert main([*TINY, "--jobs", jobs, "--out", str(out)]) == 0


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> Path:
    mp = pytest.MonkeyPatch()
    try:
        out = tmp_path_factory.mktemp("adapt") / "out"
        _run(out, tmp_path_factory.mktemp("cache"), mp)
    finally:
        mp.undo()
    return out


def test_tiny_run_writes_its_files_and_follows_its_schema(tiny: Path) -> None:
    for name in FILES:
        assert (tiny / name).is_file(), name
    doc = json.loads((tiny / "adapt.json").read_text())
    validate(doc, "adapt")
    assert sorted(doc["variants"]) == sorted(VARIANTS.split(","))
    assert doc["config"]["variants"] == VARIANTS.split(",")
    assert (tiny / "adapt.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (tiny / "adapt.md").read_text()
    assert md.startswith("## What learning is for")
    for v in VARIANTS.split(","):
        assert f"| {v} |" in md
    nominal = doc["variants"]["nominal"]
    # On the nominal robot the best table found on it is its ceiling, driven from the same
    # poses: exactly the ceiling's score, a share of exactly 1.
    assert nominal["fixed"]["best-table"]["mean"] == nominal["ceiling"]["test_mean"]
    assert nominal["fixed"]["best-table"]["ceiling_share"]["share"] == 1.0
    curve = nominal["online"]["cfql"]["scratch"]["curve"]
    assert curve["steps"] == [0, 150, 300]
    assert len(curve["per_seed"]) == 2


def test_steps_to_90_is_read_from_the_curve_and_the_ceiling(tiny: Path) -> None:
    doc = json.loads((tiny / "adapt.json").read_text())
    for block in doc["variants"].values():
        level = A.REACH_SHARE * block["ceiling"]["validation_mean"]
        for start in A.STARTS:
            o = block["online"]["cfql"][start]
            expect = next((s for s, v in zip(o["curve"]["steps"], o["curve"]["mean"],
                                             strict=True) if v >= level), None)
            assert o["steps_to_90"] == expect


def test_same_arguments_same_bytes_whatever_the_jobs(tiny: Path, tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    again = tmp_path / "again"
    _run(again, tmp_path / "cache", monkeypatch, jobs="2")
    for name in FILES:
        assert (again / name).read_bytes() == (tiny / name).read_bytes(), name


def test_the_ceiling_is_the_variants_own_exhaustive_best(tiny: Path) -> None:
    """Searched again without the cache, on the variant: the same table, and no fixed crisp
    table (the nominal best table, the hand-written one, the nominal QL greedy tables) scores
    above it on the variant's training arenas."""
    doc = json.loads((tiny / "adapt.json").read_text())
    n, rounds = A.SEARCHES["tiny"]
    arenas = [suite.arena(a) for a in best_table.training_arenas(n)]
    for v in VARIANTS.split(","):
        result = best_table.search("table", arenas, rounds, best_table.SEARCH_SEED,
                                   robot=None if v == "nominal" else v)
        ceiling = doc["variants"][v]["ceiling"]
        assert ceiling["table"] == result["best"]
        scores = np.asarray(result["scores"])
        crisp = ceiling["crisp_training_scores"]
        assert set(crisp) >= {"ceiling", "best-table", "reactive", "ql-seed0", "ql-seed1"}
        nominal_best = doc["variants"]["nominal"]["ceiling"]["table"]
        assert crisp["best-table"] == scores[best_table.table_index(nominal_best)]
        assert crisp["reactive"] == scores[best_table.table_index(_REACTIVE)]
        for name, s in crisp.items():
            assert s <= result["best_score"], name
    # A reversed motor is another robot: its ceiling is not the nominal table.
    assert (doc["variants"]["left-motor-reversed"]["ceiling"]["table"]
            != doc["variants"]["nominal"]["ceiling"]["table"])


def test_search_keys_name_the_robot() -> None:
    arenas = [suite.arena(best_table.training_arenas(1)[0])]
    rounds = A.SEARCHES["tiny"][1]
    cands = best_table.all_tables()
    keys = {best_table.search_key("table", cands, arenas, rounds, 0, "fig8", None, r)
            for r in (None, "ir-swapped", "motors-swapped")}
    assert len(keys) == 3
    # The nominal robot, by name or not at all, is the same search.
    assert (best_table.search_key("table", cands, arenas, rounds, 0, "fig8", None, "nominal")
            == best_table.search_key("table", cands, arenas, rounds, 0, "fig8", None))


@pytest.mark.parametrize("agent", ["ql", "fql", "cfql"])
def test_train_from_without_a_table_is_the_benchmarks_training(agent: str) -> None:
    arena = suite.arena(suite.train_name(0))
    ref = train(agent, arena, 700, 5, robot="ir-swapped")
    got = A.train_from(agent, arena, 700, 5, None, robot="ir-swapped")
    assert np.array_equal(got["q"], ref["q"])


def test_train_from_starts_from_the_given_table() -> None:
    arena = suite.arena(suite.train_name(1))
    q0 = train("fql", arena, 400, 3)["q"]
    seen = A.train_from("fql", arena, 200, 9, q0, checkpoints=[0, 200],
                        on_checkpoint=lambda step, q: q)["checkpoints"]
    assert np.array_equal(seen[0], q0)
    scratch = A.train_from("fql", arena, 200, 9, None)["q"]
    assert not np.array_equal(seen[1], scratch)


def _bad_robot(tmp_path: Path) -> str:
    p = tmp_path / "broken.toml"
    p.write_text("motor_sign = [2, 1]\n")
    return str(p)


@pytest.mark.parametrize("extra,needle", [
    (["--variants", "no-such-robot"], "no-such-robot"),
    (["--variants", "BROKEN"], "motor_sign"),
    (["--checkpoint-every", "500", "--online-steps", "100"], "--checkpoint-every"),
    (["--seeds", "0"], "--seeds"),
    (["--learners", "cfql", "--online", "ql"], "--online"),
    (["--learners", "sarsa"], "--learners"),
    (["--poses", "5000"], "--poses"),
    (["--engine", "webots"], "--engine"),
])
def test_bad_options_exit_2_with_one_line_and_write_nothing(extra: list[str], needle: str,
                                                            tmp_path: Path, capsys) -> None:
    extra = [_bad_robot(tmp_path) if e == "BROKEN" else e for e in extra]
    out = tmp_path / "out"
    assert main(["adapt", "--quick", *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err
    assert not out.exists()
