"""The training example of the README runs and shows what the paper's reward teaches."""

from __future__ import annotations

import importlib.util
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "train_obstacle_avoidance.py"


def test_tabular_q_learning_on_the_vector_env(capsys) -> None:
    spec = importlib.util.spec_from_file_location("train_example", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--num-envs", "128", "--steps", "300"]) == 0
    lines = capsys.readouterr().out.splitlines()
    scores = {ln.split()[0]: (float(ln.split()[5].rstrip(",")), float(ln.split()[8]))
              for ln in lines[-3:]}
    assert set(scores) == {"learned", "random", "forward"}
    # The learner beats both baselines on the paper's reward ...
    assert scores["learned"][0] > scores["random"][0] > scores["forward"][0]
    # ... by turning on the spot, which the paper's reward pays most for.
    assert scores["learned"][1] < 10.0
