"""The benchmark's protocol as the CLI runs it: its defaults, and streams that never repeat."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from cfql.benchmark import TRAIN_STEPS
from cfql.benchmark.evaluate import _streams, random_poses
from cfql.benchmark.schedules import learner_params
from cfql.benchmark.study import BenchConfig
from cfql.cli import main
from cfql.runs import EVAL_SPAWN_KEY, TRAIN_SPAWN_KEY
from cfql.sim import SimParams, World, load_arena, resolve_arena


def test_learn_defaults_are_the_benchmarks(tmp_path: Path, capsys) -> None:
    assert BenchConfig().train_steps == TRAIN_STEPS
    out = tmp_path / "out"
    assert main(["learn", "--out", str(out)]) == 0
    doc = json.loads((out / "learn.json").read_text())
    assert (doc["reward"], doc["steps"], doc["agent"], doc["behaviour"]) == (
        "progress", TRAIN_STEPS, "cfql", "avoid")
    # The benchmark's schedule too, with the very parameters the study trains with.
    assert doc["schedule"] == BenchConfig().schedule == "tuned"
    assert doc["learner_params"] == learner_params("cfql", BenchConfig().schedule)
    assert doc["learner_params"]["decay_period"] > 0
    printed = capsys.readouterr().out
    assert "progress reward" in printed and f"{TRAIN_STEPS} steps" in printed
    assert "tuned schedule" in printed


def test_paper_reward_keeps_the_papers_iterations(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["learn", "--reward", "paper", "--out", str(out)]) == 0
    doc = json.loads((out / "learn.json").read_text())
    assert (doc["reward"], doc["steps"], len(doc["rewards"])) == ("paper", 1000, 1000)
    assert "paper reward" in capsys.readouterr().out


def test_seek_defaults_to_the_papers_reward(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert main(["learn", "--behaviour", "seek", "--agent", "ql", "--steps", "20",
                 "--out", str(out)]) == 0
    assert json.loads((out / "learn.json").read_text())["reward"] == "paper"


def test_training_and_evaluation_streams_are_distinct() -> None:
    assert TRAIN_SPAWN_KEY != EVAL_SPAWN_KEY
    seed = 3
    train_root = np.random.SeedSequence(seed, spawn_key=TRAIN_SPAWN_KEY)
    train_pose, train_sim = (np.random.default_rng(s) for s in train_root.spawn(2))
    eval_pose, eval_sim, eval_policy = _streams(seed)
    world = World(load_arena(resolve_arena("cluttered")), 8, SimParams.noiseless())
    a = random_poses(world, 8, train_pose)
    b = random_poses(world, 8, eval_pose)
    assert not np.isclose(a, b).any()
    draws = [g.integers(0, 2**32, 16) for g in (train_sim, eval_sim, eval_policy)]
    assert len({d.tobytes() for d in draws}) == 3
