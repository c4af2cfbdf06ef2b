"""Property tests (hypothesis): arbitration and rewards for arbitrary sensor values."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cfql.controller import BEHAVIOURS, Robot, RobotBatch

from .test_controller import expected_behaviour, paper_avoid, paper_seek

# Values clustered around the levels and thresholds, plus the whole uint16 range.
_EDGES = [0, 1, 49, 50, 51, 99, 100, 101, 129, 130, 131, 299, 300, 301, 1023, 65535]
sensor = st.one_of(st.sampled_from(_EDGES), st.integers(0, 65535))
reading = st.tuples(sensor, sensor, sensor, sensor)


@settings(max_examples=300, deadline=None)
@given(readings=st.lists(reading, min_size=1, max_size=40),
       agent=st.sampled_from(["ql", "fql", "cfql"]), seed=st.integers(0, 2**32 - 1),
       explore=st.booleans())
def test_every_step_follows_priority_and_reward_tables(readings: list, agent: str,
                                                       seed: int, explore: bool) -> None:
    robot = Robot(agent, seed=seed, **({} if explore else {"explore_follow_steps": 0}))
    for s in readings:
        out = robot.step(list(s))
        expected = expected_behaviour(s)
        if explore and expected == "seek":
            # The wall follower keeps rounding a wall it lost, below the avoid level, where
            # the light is seen but not near (reported as wander).
            assert out.behaviour_name in ("seek", "wander")
        else:
            assert out.behaviour_name == expected
        assert out.reward_avoid_paper == paper_avoid(s[0], s[1])
        assert out.reward_seek_paper == paper_seek(s[2], s[3])
        assert all(-100 <= w <= 100 for w in out.wheels)
        if out.behaviour_name == "stop":
            assert out.wheels == (0, 0)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**63))
def test_generator_seeds_are_per_robot_and_reproducible(seed: int) -> None:
    a = RobotBatch("cfql", 4, np.random.default_rng(seed), mode="avoid")
    b = RobotBatch("cfql", 4, np.random.default_rng(seed), mode="avoid")
    s = np.tile(np.array([[300, 20, 0, 0]], dtype=np.uint16), (4, 1))
    wa = np.stack([a.step(s)[0] for _ in range(200)])
    wb = np.stack([b.step(s)[0] for _ in range(200)])
    assert np.array_equal(wa, wb)
    # Robots drew different exploration seeds from the one generator.
    assert len({wa[:, i].tobytes() for i in range(4)}) > 1
    assert set(np.unique(a.last_info()["behaviour"])) == {BEHAVIOURS.index("avoid")}
