"""The training example of the README learns to avoid on v1 and shows what v0's reward teaches."""

from __future__ import annotations

import importlib.util
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "train_obstacle_avoidance.py"


def test_tabular_q_learning_on_the_vector_env(capsys) -> None:
    spec = importlib.util.spec_from_file_location("train_example", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    def scores(argv: list[str]) -> dict[str, tuple[float, float]]:
        assert mod.main(["--num-envs", "128", "--steps", "300", *argv]) == 0
        lines = capsys.readouterr().out.splitlines()
        return {ln.split()[0]: (float(ln.split()[5].rstrip(",")), float(ln.split()[8]))
                for ln in lines[-4:]}

    v1 = scores([])
    assert set(v1) == {"learned", "spin", "random", "forward"}
    # On the progress reward the learner beats every constant and the random policy, mostly
    # driving forward.
    assert v1["learned"][0] > max(v1["spin"][0], v1["random"][0], v1["forward"][0])
    assert v1["learned"][1] > 50.0
    # On the paper's reward it turns on the spot, which that reward pays most for.
    v0 = scores(["--env", "cfql/ObstacleAvoidance-v0"])
    assert v0["learned"][0] >= v0["random"][0] and v0["learned"][1] < 10.0
