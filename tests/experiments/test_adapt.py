"""``cfql adapt``: a tiny run end to end, its schema, its determinism, its refusals, its ceiling."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cfql.benchmark import best_table, suite
from cfql.benchmark.policies import _REACTIVE
from cfql.benchmark.schedules import DEFAULT_SCHEDULE, learner_params
from cfql.benchmark.study import train_seed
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


def test_training_tasks_use_the_configured_schedule() -> None:
    """Nominal training and online runs train with the config's schedule (the benchmark's
    by default), not with the learners' constant defaults."""
    assert A.AdaptConfig().schedule == DEFAULT_SCHEDULE
    assert learner_params("fql", DEFAULT_SCHEDULE)  # The default is not the constant one.
    cfg = replace(A.AdaptConfig.quick_config(), nominal_steps=600)
    got = A.run_adapt_task(A.AdaptTask("nominal", "nominal", "fql", "", 0, cfg))["result"]["q"]
    arena = suite.arena(suite.train_name(0))
    seed = train_seed("fql", "fig8", 0)
    tuned = train("fql", arena, 600, seed, learner_params=learner_params("fql", "tuned"))
    assert np.array_equal(np.asarray(got), tuned["q"])
    assert not np.array_equal(np.asarray(got), train("fql", arena, 600, seed)["q"])
    constant = replace(cfg, schedule="constant")
    got = A.run_adapt_task(A.AdaptTask("nominal", "nominal", "fql", "", 0, constant))
    assert np.array_equal(np.asarray(got["result"]["q"]), train("fql", arena, 600, seed)["q"])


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


def _tiny_config() -> A.AdaptConfig:
    return replace(A.AdaptConfig.quick_config(), variants=("nominal", "ir-swapped"), seeds=2,
                   learners=("fql",), online=("fql",), nominal_steps=200, online_steps=200,
                   checkpoint_every=100, poses=2, curve_poses=2, eval_steps=30, search="tiny")


def test_waves_on_a_shared_executor_give_run_adapts_document(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``cfql reproduce`` runs the experiment as two waves among its other tasks, results in
    any order: the same document as ``cfql adapt``'s, and as many tasks as counted."""
    from cfql.experiments.report import section_adapt, to_markdown
    from cfql.experiments.tasks import run_task

    monkeypatch.setenv("CFQL_CACHE_DIR", str(tmp_path / "cache"))
    cfg = _tiny_config()
    ran: list[A.AdaptTask] = []

    def runner(tasks: list[A.AdaptTask]) -> list[dict]:
        ran.extend(tasks)
        return [A.run_adapt_task(t) for t in tasks]

    want = A.run_adapt(cfg, runner)
    assert len(ran) == A.task_count(cfg)
    waves = A.AdaptWaves(cfg)
    pending = waves.start()
    done = 0
    while pending:
        task = pending.pop()  # Last first: another order than run_adapt's.
        pending += waves.done(run_task(task))  # Through reproduce's runner (JSON round trip).
        done += 1
    assert done == len(ran)
    assert waves.doc == json.loads(json.dumps(want))
    md = to_markdown(section_adapt({"adapt": waves.doc}))
    assert md.startswith("## What learning is for")
    assert "| ir-swapped |" in md and "figures/adapt.png" in md
    assert section_adapt({}) == []  # Metrics without the study: no section.
    with pytest.raises(ValueError, match="unexpected"):
        waves.done({"key": "adapt/none", "result": {}})


def test_reproduce_quick_runs_a_few_variants_and_the_full_run_all() -> None:
    from cfql.experiments.pipeline import ReproConfig

    quick = ReproConfig("arena.toml", seeds=3, quick=True).adapt_config()
    assert quick.variants == A.REPRODUCE_QUICK_VARIANTS and quick.quick
    assert set(quick.variants) < set(A.VARIANTS)
    full = ReproConfig("arena.toml", seeds=20).adapt_config()
    assert full == A.AdaptConfig()
    # Fewer seeds than the 20-seed run (e.g. --seeds 1): the quick share, at most that many.
    few = ReproConfig("arena.toml", seeds=1).adapt_config()
    assert few.variants == A.REPRODUCE_QUICK_VARIANTS and few.seeds == 1


def test_faults_prints_its_deprecation_on_stderr(capsys: pytest.CaptureFixture[str],
                                                monkeypatch: pytest.MonkeyPatch,
                                                tmp_path: Path) -> None:
    """Once its outputs are written (a refusal, early or late, stays one line on stderr)."""
    from cfql.commands.faults import DEPRECATION
    from cfql.experiments import faults as F

    monkeypatch.setattr(F, "run_faults", lambda cfg, progress: {
        "degradation": {"degrades_least": "cfql"}})
    monkeypatch.setattr(F, "faults_markdown", lambda doc: "faults\n")
    monkeypatch.setattr(F, "faults_figure", lambda doc, path: path.write_bytes(b"png"))
    assert main(["faults", "--arena", "/no/such/arena.toml", "--out", str(tmp_path / "a")]) == 2
    assert DEPRECATION not in capsys.readouterr().err
    assert main(["faults", "--out", str(tmp_path / "b")]) == 0
    assert capsys.readouterr().err.splitlines() == [DEPRECATION]
    assert (tmp_path / "b" / "faults.md").read_text() == "faults\n"
    assert "cfql adapt" in DEPRECATION


def test_a_best_reflex_that_is_the_hand_written_table_is_one_task() -> None:
    """The reflexes include ``reactive``: when it wins, its fixed task as the best reflex has
    a key of its own (task keys must be unique on an executor), and the count is exact."""
    from cfql.benchmark.study import REFLEXES

    cfg = _tiny_config()
    first = {}
    for t in A.first_tasks(cfg):
        first[t.key] = {"search": {"best": [0] * 9}, "nominal": {"q": [[0, 0, 0]] * 9},
                        "reflex": {"validation": [1.0 if t.policy == "reactive" else 0.0]}
                        }[t.kind]
    assert "reactive" in REFLEXES and A.best_reflex(first, cfg) == "reactive"
    tasks = A.second_tasks(cfg, first)
    assert len({t.key for t in tasks}) == len(tasks)
    assert len(tasks) == A.task_count(cfg) - len(first)


def test_heat_map_numbers_are_white_on_dark_cells_and_black_on_light_ones() -> None:
    from cfql.experiments.figures import plt

    fig, ax = plt.subplots()
    im = ax.imshow(np.zeros((1, 1)), cmap="RdYlGn", vmin=-0.5, vmax=1.2)
    # The darkest red (at or below -0.5, clipped) and green (1.2) cells, the yellow middle.
    assert [A._ink(im, v) for v in (-3.0, -0.5, 1.2, 0.35, 0.8)] == \
        ["white", "white", "white", "black", "black"]
    plt.close(fig)
