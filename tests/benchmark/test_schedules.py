"""The learners' decay schedules as the benchmark trains them: the same powers of two in all
three learners (CFQL in shifts), and bad schedules refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from validation_bench import assert_zero_seeds_refused

from cfql.benchmark import TRAIN_STEPS
from cfql.benchmark.policies import make_learner
from cfql.benchmark.schedules import DEFAULT_SCHEDULE, SCHEDULES, TUNED, learner_params
from cfql.benchmark.train import new_learner, train
from cfql.cli import main
from cfql.sim import load_arena, resolve_arena


def _run_updates(learner, n: int) -> None:
    for _ in range(n):
        learner.act(200, 300)
        learner.learn(1 if isinstance(learner.params["epsilon"], int) else 0.0, 150, 350)


def test_constant_is_the_learners_defaults() -> None:
    for agent in ("ql", "fql", "cfql"):
        assert learner_params(agent, "constant") == {}
        assert make_learner(agent).params == make_learner(
            agent, **learner_params(agent, "constant")).params


@pytest.mark.parametrize("k", [0, 1, 2, 3, 4, 5])
def test_cfql_decays_as_fql_in_shifts(k: int) -> None:
    period = SCHEDULES["decay"]["cfql"]["decay_period"]
    assert SCHEDULES["decay"]["fql"]["decay_period"] == period
    fql = new_learner("fql", "progress", 1, **learner_params("fql", "decay"))
    cfql = new_learner("cfql", "progress", 1, **learner_params("cfql", "decay"))
    _run_updates(fql, k * period)
    _run_updates(cfql, k * period)
    f, c = fql._state, cfql._state
    assert f.p.beta == pytest.approx(2.0 ** -(c.shifts & 15))  # Identical rates...
    assert f.p.epsilon == pytest.approx(c.epsilon / 256, abs=0.004)  # ... and exploration.
    assert (c.shifts & 15) == min(3 + k, SCHEDULES["decay"]["cfql"]["alpha_shift_max"])


def test_the_schedule_reaches_its_floors_and_stays() -> None:
    ql = new_learner("ql", "progress", 2, **learner_params("ql"))
    _run_updates(ql, 20 * SCHEDULES["decay"]["ql"]["decay_period"])
    assert ql._state.p.alpha == SCHEDULES["decay"]["ql"]["alpha_min"]
    assert ql._state.p.epsilon == pytest.approx(SCHEDULES["decay"]["ql"]["epsilon_min"])


def test_scaled_variants_and_bad_schedules() -> None:
    assert learner_params("fql", "decay", rate_shift=1)["beta"] == 0.25
    assert learner_params("cfql", "decay", rate_shift=1)["alpha_shift"] == 2
    assert learner_params("cfql", "decay", epsilon_shift=-1)["epsilon"] == 25
    assert learner_params("ql", "constant", epsilon_shift=1)["epsilon"] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="schedule must be one of"):
        learner_params("ql", "linear")
    with pytest.raises(ValueError, match="out of"):
        learner_params("ql", "decay", rate_shift=3)
    with pytest.raises(ValueError, match="parameters rejected"):
        make_learner("cfql", epsilon_min=16, decay_period=1)


def test_training_is_a_function_of_the_seed_with_a_schedule() -> None:
    arena = load_arena(resolve_arena("reference"))
    a = train("cfql", arena, 600, 5, learner_params=learner_params("cfql"))
    b = train("cfql", arena, 600, 5, learner_params=learner_params("cfql"))
    c = train("cfql", arena, 600, 5)
    assert a["q"].tobytes() == b["q"].tobytes()
    assert a["q"].tobytes() != c["q"].tobytes()


def test_learn_schedule_option(tmp_path: Path, capsys) -> None:
    out = tmp_path / "c"
    assert main(["learn", "--agent", "ql", "--steps", "50", "--schedule", "constant",
                 "--out", str(out)]) == 0
    doc = json.loads((out / "learn.json").read_text())
    assert (doc["schedule"], doc["learner_params"]) == ("constant", {})
    bad = tmp_path / "bad"
    assert main(["learn", "--reward", "paper", "--schedule", "decay", "--out", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--schedule" in err[0]
    assert not bad.exists()


def test_tuned_is_the_sensitivity_tables_pick() -> None:
    """TUNED is, per learner, the row of the committed table (validation arenas) with the highest
    mean at the benchmark's budget; the table's rows are the schedules' own parameters."""
    doc = json.loads((Path(__file__).resolve().parents[2] / "bench" / "results"
                      / "schedules.json").read_text())
    rows = [r for r in doc["rows"] if r["steps"] == TRAIN_STEPS]
    for agent, pick in TUNED.items():
        best = max(rows, key=lambda r: r[agent]["mean"])
        assert (best["schedule"], best["rate_shift"], best["epsilon_shift"]) == pick
        assert best[agent]["params"] == SCHEDULES["tuned"][agent]
    assert DEFAULT_SCHEDULE == "tuned"


@pytest.mark.parametrize(("results", "label"), [
    ("schedules.json", lambda r: f"| {r['config']} | {r['steps']} | "),  # bench_schedules.py
    ("levers.json", lambda r: f"| {r['lever']} | "),  # bench_learning_levers.py
])
def test_the_docs_table_is_the_committed_one(results: str, label) -> None:
    root = Path(__file__).resolve().parents[2]
    doc = json.loads((root / "bench" / "results" / results).read_text())
    text = (root / "docs" / "learning-benchmark.md").read_text()
    for r in doc["rows"]:
        cells = [f"{r[a]['mean']:.0f} ({r[a]['share_of_best_table']:.2f}), {r[a]['min']:.0f}, "
                 f"{r[a]['seeds_below_fail_share']}" for a in ("ql", "fql", "cfql")]
        assert label(r) + " | ".join(cells) + " |" in text
    assert f"best table's {doc['best_table']['mean']:.1f}" in text


def test_the_sensitivity_bench_refuses_bad_input(tmp_path: Path) -> None:
    assert_zero_seeds_refused("bench_schedules.py", tmp_path / "schedules.json")
