"""The study's statistics and tasks: paired tests, the non-inferiority ratio, determinism."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from cfql.benchmark import suite
from cfql.benchmark.seek import SeekConfig, SeekTask
from cfql.benchmark.study import (
    BenchConfig,
    BenchTask,
    _stopping_point,
    paired,
    ratio_test,
    run_bench_task,
)
from cfql.experiments.tasks import run_task


def test_paired_difference_interval_and_test():
    a = np.arange(20, dtype=float) + 10.0
    d = paired(a, a - 5.0)
    assert d["mean_diff"] == 5.0 and d["ci95"] == [5.0, 5.0] and d["d_z"] == 0.0
    rng = np.random.default_rng(0)
    x = rng.normal(1.0, 1.0, 40)
    d = paired(x, np.zeros(40))
    assert d["ci95"][0] > 0 and d["p"] < 0.01 and d["d_z"] > 0.5
    same = paired(x, x)
    assert same["p"] == 1.0 and same["mean_diff"] == 0.0


def test_ratio_test_verdicts():
    rng = np.random.default_rng(1)
    fql = 800 + rng.normal(0, 20, 20)
    assert ratio_test(fql * 1.0, fql)["verdict"] == "shown"
    assert ratio_test(fql * 0.5, fql)["verdict"] == "missed"
    noisy = fql * 0.96 + rng.normal(0, 200, 20)
    assert ratio_test(noisy, fql)["verdict"] in ("point estimate only", "missed")
    assert ratio_test(fql, -fql)["verdict"] == "undefined"


def test_bench_and_seek_tasks_are_pure_functions_of_the_task():
    cfg = BenchConfig(seeds=1, train_steps=600, checkpoint_every=300, poses=3, eval_steps=100,
                      curve_poses=2, quick=True)
    t = BenchTask("train", "cfql", "fig8", 0, cfg)
    a, b = run_task(t), run_task(t)
    assert a == b
    assert [p[0] for p in a["result"]["curve"]] == [0, 300, 600]
    other = run_bench_task(BenchTask("train", "cfql", "fig8", 1, cfg))
    assert other["result"]["q"] != a["result"]["q"]
    s = SeekConfig(seeds=1, episodes=2, episode_steps=50, test_poses=3, eval_steps=50,
                   figure_steps=30)
    assert run_task(SeekTask(0, s)) == run_task(SeekTask(0, s))


def test_stopping_point_is_the_best_validation_checkpoint_latest_of_ties():
    assert _stopping_point([]) is None
    assert _stopping_point([[0, 5.0], [300, 9.0], [600, 7.0]]) == 1
    assert _stopping_point([[0, 9.0], [300, 2.0], [600, 9.0]]) == 2


def test_stopping_keeps_the_best_checkpoints_table_and_scores_the_last_one_too():
    cfg = BenchConfig(seeds=1, train_steps=600, checkpoint_every=200, poses=2, eval_steps=100,
                      curve_poses=2, quick=True)
    for seed in range(3):
        on = run_bench_task(BenchTask("train", "fql", "fig8", seed, cfg))["result"]
        off = run_bench_task(BenchTask("train", "fql", "fig8", seed,
                                       replace(cfg, stopping=False)))["result"]
        assert on["curve"] == off["curve"] and on["q_last"] == off["q"]
        k = _stopping_point(on["curve"])
        assert on["selected_step"] == on["curve"][k][0]
        assert "selected_step" not in off and "final_last" not in off
        targets = suite.target_names(True)
        assert {n: off["final"][n] for n in targets} == on["final_last"]
        if k == len(on["curve"]) - 1:
            assert on["q"] == on["q_last"] and on["final"] == off["final"]
