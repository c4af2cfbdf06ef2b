"""Python bindings of the learners (cfql.learners over cfql._core): construction, defaults,
validation, q-table round trips, determinism, and the values the C code computes."""

from __future__ import annotations

import numpy as np
import pytest

from cfql.learners import CFQL, DEGREE_ONE, FQL, Q_SHIFT, QL, CompactQL


def test_defaults_are_the_documented_ones() -> None:
    assert QL().params | {"seed": 0} == {
        "alpha": 0.25, "gamma": 0.875, "epsilon": pytest.approx(0.05), "low": 100, "high": 500,
        "seed": 0, "decay_period": 0, "epsilon_min": 0.0, "alpha_min": 0.0,
    }
    f = FQL().params
    assert (f["beta"], f["gamma"], f["mf_medium"], f["mf_near"]) == (0.125, 0.875, 128, 384)
    assert f["actions"] == [[-50, 50], [50, 50], [50, -50]]
    c = CFQL().params
    assert (c["alpha_shift"], c["gamma_shift"], c["epsilon"], c["speed"]) == (3, 3, 13, 50)
    assert c["spin"] == 0
    assert c["q_init"] == (1 << Q_SHIFT) << 3
    # No decay schedule by default: the paper's constant rates.
    assert (c["decay_period"], f["decay_period"]) == (0, 0)
    assert CompactQL().params["q_init"] == (2 << Q_SHIFT) << 3


def test_state_sizes() -> None:
    # 69 bytes on AVR (64 of the learner, 5 of its decay schedule); the host pads the odd size
    # to the 16-bit alignment of the struct.
    assert CFQL().state_size == 70
    assert CFQL().q.dtype == np.uint16 and FQL().q.dtype == np.float32


@pytest.mark.parametrize(
    ("cls", "kwargs"),
    [
        (QL, {"alpha": 0.0}), (QL, {"gamma": 1.0}), (QL, {"low": 600, "high": 500}),
        (FQL, {"beta": 2.0}), (FQL, {"mf_near": 10}),
        (FQL, {"actions": [[0, 0], [0, 0], [0, 999]]}),
        (FQL, {"actions": [[0, 0]]}), (CFQL, {"speed": 0}), (CFQL, {"alpha_shift": 16}),
        (CFQL, {"epsilon": 300}), (CompactQL, {"gamma_shift": 99}), (CFQL, {"nonsense": 1}),
        (CFQL, {"seed": -1}), (QL, {"seed": 2**32}), (CFQL, {"spin": 2}), (CFQL, {"speed": 128}),
    ],
)
def test_bad_parameters_raise(cls: type, kwargs: dict) -> None:
    with pytest.raises(ValueError):
        cls(**kwargs)


@pytest.mark.parametrize("bad", [-1, 65536, 1.5, True, "3"])
def test_bad_inputs_raise(bad: object) -> None:
    with pytest.raises(ValueError):
        CFQL().act(bad, 0)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        CFQL().learn(bad, 0, 0)  # type: ignore[arg-type]


def test_q_table_round_trip_and_validation() -> None:
    agent = CFQL()
    table = np.arange(27, dtype=np.uint16).reshape(9, 3) * 100
    agent.q = table
    np.testing.assert_array_equal(agent.q, table)
    with pytest.raises(ValueError):
        agent.q = np.zeros((3, 9), dtype=np.uint16)
    with pytest.raises(ValueError):
        agent.q = np.full((9, 3), 70000)
    fql = FQL()
    fql.q = np.full((9, 3), 0.5)
    assert fql.q.dtype == np.float32 and np.all(fql.q == 0.5)
    with pytest.raises(ValueError):
        fql.q = np.full((9, 3), np.nan)


def test_cfql_worked_example_through_bindings() -> None:
    # The same numbers as core/tests/test_cfql.c (default compile-time options).
    agent = CFQL(epsilon=0)
    assert agent.act(64, 256) == (0, 50)
    assert agent.last_q == 8192 and agent.has_last
    agent.learn(2, 0, 0)
    assert not agent.has_last
    assert [int(agent.q[r][0]) for r in (1, 2, 4, 5)] == [8224] * 4
    np.testing.assert_array_equal(CFQL.membership(64), [DEGREE_ONE // 2, DEGREE_ONE // 2, 0])


def test_greedy_changes_nothing_and_forget_works() -> None:
    agent = FQL(seed=3, epsilon=0.5)
    before = agent.state_bytes()
    agent.greedy(200, 10)
    agent.value(200, 10)
    assert agent.state_bytes() == before
    agent.act(0, 0)
    agent.forget()
    q = agent.q
    agent.learn(1.0, 0, 0)
    np.testing.assert_array_equal(agent.q, q)


@pytest.mark.parametrize("cls", [QL, CompactQL, FQL, CFQL])
def test_same_seed_same_run_different_seed_differs(cls: type) -> None:
    def run(seed: object) -> bytes:
        agent = cls(seed=seed, epsilon=0.5 if cls in (QL, FQL) else 128)
        rng = np.random.default_rng(0)
        for _ in range(300):
            a, b = (int(v) for v in rng.integers(0, 600, size=2))
            agent.act(a, b)
            agent.learn(1 if cls in (QL, FQL) else 2, b, a)
        return agent.state_bytes()

    assert run(5) == run(5)
    assert run(np.random.default_rng(9)) == run(np.random.default_rng(9))
    assert run(5) != run(6)


def test_compact_ql_matches_integer_eq1() -> None:
    agent = CompactQL(0, 1, epsilon=0)
    q0 = int(agent.q[0][1])
    agent.update(0, 1, 4, 0)
    target = (4 << Q_SHIFT) + q0 - (q0 >> 3)
    assert int(agent.q[0][1]) == q0 + ((target - q0) >> 2)
    with pytest.raises(ValueError):
        agent.update(9, 0, 1, 0)
    with pytest.raises(ValueError):
        agent.learn(-1, 0, 0)
