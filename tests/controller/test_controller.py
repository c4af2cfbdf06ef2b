"""Tests of the controller bindings (cfql.controller) over the C robots.

Oracles here are written independently of the C code: the paper's reward tables (Section 4)
and the subsumption priority order of docs/controller.md.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cfql.controller import (
    AGENTS,
    BEHAVIOURS,
    LEARNED_AVOID,
    LEARNED_SEEK,
    Robot,
    RobotBatch,
    component_seeds,
)


def paper_avoid(ir_l: int, ir_r: int) -> int:
    """QL/FQL OA reward: +1 both <= 100, 0 one, -1 none."""
    far = (ir_l <= 100) + (ir_r <= 100)
    return {2: 1, 1: 0, 0: -1}[far]


def paper_seek(l_l: int, l_r: int) -> int:
    """QL search-target reward: +2 both > 300, -1 one, -2 none."""
    near = (l_l > 300) + (l_r > 300)
    return {2: 2, 1: -1, 0: -2}[near]


def expected_behaviour(s: tuple[int, int, int, int], avoid_level: int = 50,
                       seek_level: int = 130) -> str:
    """Priority order: obstacle sensed -> avoid; light very near -> stop; sensed -> seek."""
    if s[0] > avoid_level or s[1] > avoid_level:
        return "avoid"
    if s[2] > 300 and s[3] > 300:
        return "stop"
    if s[2] > seek_level or s[3] > seek_level:
        return "seek"
    return "wander"


def random_sensors(rng: np.random.Generator, n: int) -> np.ndarray:
    """Sensor rows that visit every behaviour: IR mostly low, light anywhere, sometimes dark."""
    ir = np.where(rng.random((n, 2)) < 0.25, rng.integers(0, 1024, (n, 2)),
                  rng.integers(0, 60, (n, 2)))
    light = rng.integers(0, 500, (n, 2))
    light[rng.random(n) < 0.06] = 0
    return np.concatenate([ir, light], axis=1).astype(np.uint16)


@pytest.mark.parametrize("agent", AGENTS)
def test_rewards_every_branch_at_thresholds(agent: str) -> None:
    """Own-scale and paper-scale rewards at IR 99/100/101 and light 299/300/301."""
    robot = Robot(agent, seed=1)
    for ir_l, ir_r, l_l, l_r in itertools.product((99, 100, 101), (99, 100, 101),
                                                  (299, 300, 301), (299, 300, 301)):
        out = robot.step([ir_l, ir_r, l_l, l_r])
        ra, rs = paper_avoid(ir_l, ir_r), paper_seek(l_l, l_r)
        assert out.reward_avoid_paper == ra
        assert out.reward_seek_paper == rs
        if agent == "cfql":
            # The corrected non-negative designs: OA 2/1/0, seek 0/1/4.
            assert out.reward_avoid == ra + 1
            assert out.reward_seek == rs + 2
        else:
            assert out.reward_avoid == ra
            assert out.reward_seek == rs


@pytest.mark.parametrize("agent", AGENTS)
def test_batch_rewards_follow_the_mode(agent: str) -> None:
    """RobotBatch.step's rewards: OA paper scale, or the seek paper scale in seek mode."""
    rng = np.random.default_rng(3)
    s = random_sensors(rng, 64)
    _, _, r_nav = RobotBatch(agent, 64, range(64)).step(s)
    _, _, r_seek = RobotBatch(agent, 64, range(64), mode="seek").step(s)
    assert r_nav.tolist() == [paper_avoid(a, b) for a, b in s[:, :2].tolist()]
    assert r_seek.tolist() == [paper_seek(a, b) for a, b in s[:, 2:].tolist()]


@pytest.mark.parametrize("agent", AGENTS)
def test_arbiter_priority_every_combination(agent: str) -> None:
    """Every combination of IR around the avoid level and light around the stop threshold."""
    robot = Robot(agent, seed=2, seek_level=20)
    irs, lights = (0, 50, 51, 700), (0, 20, 21, 300, 301)
    for s in itertools.product(irs, irs, lights, lights):
        out = robot.step(list(s))
        assert out.behaviour_name == expected_behaviour(s, 50, 20), s
        if out.behaviour_name == "stop":
            assert out.wheels == (0, 0)


@pytest.mark.parametrize("agent", AGENTS)
@pytest.mark.parametrize("mode", ["avoid", "seek"])
def test_learning_modes_drive_every_step(agent: str, mode: str) -> None:
    rng = np.random.default_rng(4)
    batch = RobotBatch(agent, 8, range(8), mode=mode)
    q_avoid0, q_seek0 = batch.get_q_all("avoid"), batch.get_q_all("seek")
    for _ in range(300):
        _, b, _ = batch.step(random_sensors(rng, 8))
        assert set(b.tolist()) == {BEHAVIOURS.index(mode)}
    # Only the driving learner learned.
    changed_avoid = not np.array_equal(q_avoid0, batch.get_q_all("avoid"))
    changed_seek = not np.array_equal(q_seek0, batch.get_q_all("seek"))
    assert (changed_avoid, changed_seek) == ((True, False) if mode == "avoid" else (False, True))


@pytest.mark.parametrize("agent", AGENTS)
def test_learning_happens_one_step_later_and_never_across_a_gap(agent: str) -> None:
    # Without the wall follower, which would drive the dark steps after the first avoid step
    # (its own gap is tested in tests/controller/test_explore.py).
    robot = Robot(agent, seed=5, explore_follow_steps=0)
    seq = [
        ([200, 0, 0, 0], "avoid", 0),
        ([0, 0, 200, 220], "seek", LEARNED_AVOID),
        ([0, 0, 200, 220], "seek", LEARNED_SEEK),
        ([0, 300, 200, 220], "avoid", LEARNED_SEEK),
        ([0, 0, 310, 320], "stop", LEARNED_AVOID),
        ([0, 0, 310, 320], "stop", 0),
        ([0, 0, 0, 0], "wander", 0),
        ([0, 0, 250, 200], "seek", 0),
        ([60, 0, 250, 200], "avoid", LEARNED_SEEK),
    ]
    for sensors, behaviour, learned in seq:
        out = robot.step(sensors)
        assert (out.behaviour_name, out.learned) == (behaviour, learned), sensors


@pytest.mark.parametrize("agent", AGENTS)
def test_batch_equals_single_robots_exactly(agent: str) -> None:
    rng = np.random.default_rng(6)
    seeds = [11, 12, 13, 14, 15]
    batch = RobotBatch(agent, 5, seeds)
    singles = [Robot(agent, seed=s) for s in seeds]
    for _ in range(1500):
        s = random_sensors(rng, 5)
        wheels, behaviours, rewards = batch.step(s)
        info = batch.last_info()
        for i, robot in enumerate(singles):
            out = robot.step(s[i])
            assert out.wheels == tuple(wheels[i].tolist())
            assert out.behaviour == behaviours[i]
            assert out.reward_avoid_paper == rewards[i]
            assert out.reward_seek == info["reward_seek"][i]
            assert out.learned == info["learned"][i]
    for i, robot in enumerate(singles):
        for which in ("avoid", "seek"):
            assert np.array_equal(robot.get_q(which), batch.get_q(which, i))
    assert batch.steps.tolist() == [1500] * 5


@pytest.mark.parametrize("agent", AGENTS)
def test_determinism_and_seed_sensitivity(agent: str) -> None:
    rng = np.random.default_rng(7)
    stream = [random_sensors(rng, 3) for _ in range(800)]
    runs = []
    for seeds in ([1, 2, 3], [1, 2, 3], [4, 5, 6]):
        batch = RobotBatch(agent, 3, seeds)
        wheels = np.stack([batch.step(s)[0] for s in stream])
        runs.append((wheels, batch.get_q_all("avoid")))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])
    assert not np.array_equal(runs[0][0], runs[2][0])


@pytest.mark.parametrize("agent", AGENTS)
@pytest.mark.parametrize("mode", ["avoid", "seek"])
def test_seed_reaches_the_learners_exploration(agent: str, mode: str) -> None:
    """Per-robot seeds drive the learners' epsilon-greedy draws, not only wander."""
    rng = np.random.default_rng(12)
    stream = [random_sensors(rng, 1)[0] for _ in range(600)]
    runs = []
    for seed in (1, 1, 2):
        robot = Robot(agent, mode=mode, seed=seed)
        runs.append([robot.step(s).wheels for s in stream])
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]


def test_wander_is_seeded_and_turns_about_once_per_32_steps() -> None:
    dark = [0, 0, 0, 0]
    # Constant sensors would trip the stuck watch (tested below); it is off here.
    a, b, c = (Robot("cfql", seed=s, wander_stuck_steps=0) for s in (9, 9, 10))
    wa = [a.step(dark).wheels for _ in range(20000)]
    wb = [b.step(dark).wheels for _ in range(20000)]
    wc = [c.step(dark).wheels for _ in range(20000)]
    assert wa == wb
    assert wa != wc
    assert set(wa) == {(80, 80), (60, 100), (100, 60)}
    straight = sum(w == (80, 80) for w in wa)
    starts = sum(1 for prev, cur in zip(wa, wa[1:], strict=False)
                 if prev == (80, 80) and cur != (80, 80))
    # A turn starts with probability 1/32 per straight step.
    assert 0.026 < starts / straight < 0.037


def test_seek_actions_are_overridable() -> None:
    pairs = [[0, 40], [40, 40], [40, 0]]
    for agent in AGENTS:
        r = Robot(agent, mode="seek", seed=1, learning=False, seek_actions=pairs)
        assert r.step([0, 0, 200, 100]).wheels == (0, 40)
        assert r.step([0, 0, 100, 200]).wheels == (40, 0)
        assert r.step([0, 0, 150, 150]).wheels == (40, 40)


#: The stuck watch's turns on the spot, left and right (wander speed 80).
TURNS = ((-80, 80), (80, -80))


@pytest.mark.parametrize("agent", AGENTS)
def test_stuck_watch_turns_a_robot_that_does_not_move_on_the_spot(agent: str) -> None:
    """The sum of the light readings unchanged (within 16) at the ends of two 64-step windows
    of driving in a row: the next 48 steps are a wander turn on the spot, which also
    suppresses the search target; readings that drift, or avoid mode, never trigger it."""
    # The first window end only records the reference; the ends of windows 2 and 3 find the
    # light unchanged, so the turn starts at the last step of window 3.
    start = 3 * 64 - 1
    r = Robot(agent, seed=3)
    outs = [r.step([0, 0, 120 + (t % 5), 118]) for t in range(start + 48 + 10)]
    assert not any(o.wheels in TURNS for o in outs[:start])
    pivot = [o.wheels for o in outs[start:start + 48]]
    assert set(pivot) in ({TURNS[0]}, {TURNS[1]}), set(pivot)
    assert all(o.behaviour_name == "wander" for o in outs[start:start + 48])
    assert outs[start + 48].wheels not in TURNS
    # The search target (light > 160 on one side) is suppressed while the turn runs.
    r = Robot(agent, seed=3, learning=False)
    outs = [r.step([0, 0, 200, 150]) for _ in range(start + 10)]
    assert outs[start - 1].behaviour_name == "seek"
    assert outs[start + 5].behaviour_name == "wander"
    assert outs[start + 5].wheels in TURNS
    # Drifting light (a robot that moves) never trips it.
    r = Robot(agent, seed=3)
    outs = [r.step([0, 0, 40 + t // 4, 40 + t // 4]) for t in range(400)]
    assert not any(o.wheels in TURNS for o in outs)
    # Avoid mode is driven by the OA layer alone; seek mode (no obstacle avoidance) gets the
    # same turn as navigation.
    r = Robot(agent, mode="avoid", seed=3)
    outs = [r.step([0, 0, 120, 118]) for _ in range(300)]
    assert all(o.behaviour_name == "avoid" for o in outs)
    r = Robot(agent, mode="seek", seed=3)
    outs = [r.step([0, 0, 120, 118]) for _ in range(start + 48 + 1)]
    assert all(o.behaviour_name == "seek" for o in outs[:start] + outs[start + 48:])
    assert all(o.behaviour_name == "wander" for o in outs[start:start + 48])
    # stuck_steps = 0 disables it.
    r = Robot(agent, seed=3, wander_stuck_steps=0)
    outs = [r.step([0, 0, 120, 118]) for _ in range(400)]
    assert not any(o.wheels in TURNS for o in outs)


def test_wander_parameters_are_overridable() -> None:
    r = Robot("ql", seed=1, wander_speed=30, wander_turn_speed=10, wander_turn_shift=0,
              wander_stuck_steps=0)
    outs = {r.step([0, 0, 0, 0]).wheels for _ in range(200)}
    assert outs == {(20, 40), (40, 20)}


@pytest.mark.parametrize("agent", AGENTS)
def test_frozen_robot_is_greedy_and_never_learns(agent: str) -> None:
    rng = np.random.default_rng(8)
    batch = RobotBatch(agent, 4, range(4), learning=False)
    assert batch.learning is False
    q0 = (batch.get_q_all("avoid"), batch.get_q_all("seek"))
    for _ in range(500):
        s = random_sensors(rng, 4)
        batch.step(s)
        assert not batch.last_info()["learned"].any()
    assert np.array_equal(q0[0], batch.get_q_all("avoid"))
    assert np.array_equal(q0[1], batch.get_q_all("seek"))
    # Greedy: the same sensors give the same wheels for every robot (seeds only drive
    # exploration and wander).
    s = np.tile(np.array([[0, 0, 200, 100]], dtype=np.uint16), (4, 1))
    first, _, _ = batch.step(s)
    assert (first == first[0]).all()
    # The phototactic prior: light brighter on the left -> turn left, arc (32, 80).
    assert first[0].tolist() == [32, 80]
    batch.learning = True
    assert batch.learning is True


@pytest.mark.parametrize("agent", AGENTS)
@pytest.mark.parametrize("explore", [True, False])
def test_wheels_within_limits(agent: str, explore: bool) -> None:
    rng = np.random.default_rng(9)
    batch = RobotBatch(agent, 16, range(16), **({} if explore else {"explore_follow_steps": 0}))
    for _ in range(400):
        w, b, _ = batch.step(random_sensors(rng, 16))
        assert np.abs(w).max() <= 100
        assert set(b.tolist()) <= {0, 1, 2, 3}
        if agent == "cfql":
            # Non-negative actions (Fig. 9); the wall follower's hand-written turns on the
            # spot are the one exception.
            ok = w.min(axis=1) >= 0
            if explore:
                ok |= w[:, 0] == -w[:, 1]
            assert ok.all()


@pytest.mark.parametrize("agent", AGENTS)
def test_q_table_roundtrip(agent: str) -> None:
    batch = RobotBatch(agent, 3, [1, 2, 3])
    table = np.arange(27, dtype=np.float64).reshape(9, 3) * 7
    batch.set_q("avoid", table, 1)
    assert np.array_equal(batch.get_q("avoid", 1), table.astype(batch.q_dtype))
    assert not np.array_equal(batch.get_q("avoid", 0), batch.get_q("avoid", 1))
    batch.set_q("seek", table)
    assert all(np.array_equal(batch.get_q("seek", i), table.astype(batch.q_dtype))
               for i in range(3))
    assert batch.get_q_all("seek").shape == (3, 9, 3)
    got = batch.get_q("seek", 0)
    got[0, 0] = 1  # A copy: the robot is unchanged.
    assert batch.get_q("seek", 0)[0, 0] == 0
    with pytest.raises(ValueError):
        batch.set_q("avoid", np.zeros((3, 9)))
    with pytest.raises(ValueError):
        batch.set_q("policy", table)
    with pytest.raises(IndexError):
        batch.get_q("avoid", 3)
    if agent == "cfql":
        with pytest.raises(ValueError):
            batch.set_q("avoid", table + 0.5)
        with pytest.raises(ValueError):
            batch.set_q("avoid", table - 1)
    else:
        with pytest.raises(ValueError):
            batch.set_q("avoid", np.full((9, 3), np.nan))


@pytest.mark.parametrize("agent", AGENTS)
def test_loaded_table_drives_the_frozen_robot(agent: str) -> None:
    """A q table set from Python is the one the C learner acts on."""
    robot = Robot(agent, mode="seek", seed=1, learning=False)
    table = np.zeros((9, 3))
    table[:, 1] = 5000  # Forward everywhere, by more than the phototactic bias.
    robot.set_q("seek", table)
    assert robot.step([0, 0, 200, 100]).wheels == (80, 80)
    table = np.zeros((9, 3))
    table[:, 2] = 5000  # Turn right everywhere.
    robot.set_q("seek", table)
    assert robot.step([0, 0, 200, 100]).wheels == (80, 32)


def test_bad_arguments_are_rejected() -> None:
    with pytest.raises(ValueError, match="agent"):
        Robot("dqn")
    with pytest.raises(ValueError, match="mode"):
        Robot("ql", mode="fly")
    with pytest.raises(ValueError, match="seed"):
        Robot("ql", seed=-1)
    with pytest.raises(ValueError, match="n must"):
        RobotBatch("ql", 0, [])
    with pytest.raises(ValueError, match="seeds"):
        RobotBatch("ql", 2, [1])
    with pytest.raises(TypeError, match="unknown"):
        Robot("ql", bogus=1)
    with pytest.raises(TypeError, match="unknown"):
        Robot("ql", wander_colour=1)
    with pytest.raises(ValueError):
        Robot("ql", avoid_level=-1)
    with pytest.raises(ValueError):
        Robot("cfql", avoid_actions=[[0, 50], [50, 50], [50, 0]])  # Fixed by Fig. 9.
    # Rejected by the C init (negative status codes).
    with pytest.raises(ValueError, match="rejected"):
        Robot("cfql", seek_bright_low=400)
    with pytest.raises(ValueError, match="rejected"):
        Robot("fql", wander_turn_shift=20)
    with pytest.raises(ValueError, match="rejected"):
        Robot("cfql", seek_actions=[[0, 50], [50, 50], [101, 0]])
    with pytest.raises(ValueError, match="rejected"):
        Robot("ql", seek_prior=float("nan"))
    robot = Robot("ql")
    with pytest.raises(ValueError):
        robot.step([1, 2, 3])
    with pytest.raises(ValueError):
        robot.step([1, 2, 3, -4])
    with pytest.raises(ValueError):
        robot.step([1.5, 2, 3, 4])
    with pytest.raises(ValueError):
        RobotBatch("ql", 2, [1, 2]).step(np.zeros((3, 4), dtype=np.uint16))


def _learner_bindings() -> bool:
    from cfql._core import ffi

    try:
        ffi.typeof("cfql_ql_params_t *")
    except Exception:
        return False
    return True


@pytest.mark.skipif(not _learner_bindings(), reason="learner bindings not built")
def test_learner_parameter_overrides() -> None:
    # Epsilon 0 everywhere: greedy robots with equal tables act identically whatever the seed.
    a = Robot("cfql", mode="avoid", seed=1, avoid_epsilon=0)
    b = Robot("cfql", mode="avoid", seed=2, avoid_epsilon=0)
    s = [300, 20, 0, 0]
    assert [a.step(s).wheels for _ in range(50)] == [b.step(s).wheels for _ in range(50)]
    with pytest.raises(ValueError, match="rejected"):
        Robot("ql", avoid_alpha=0.0)
    with pytest.raises(ValueError, match="rejected"):
        Robot("fql", avoid_beta=2.0)
    with pytest.raises(ValueError, match="rejected"):
        Robot("cfql", seek_alpha_shift=16)
    with pytest.raises(TypeError, match="unknown"):
        Robot("ql", avoid_temperature=1.0)


def test_component_seeds() -> None:
    assert component_seeds(5) == component_seeds(5)
    assert component_seeds(5) != component_seeds(6)
    g1, g2 = np.random.default_rng(1), np.random.default_rng(1)
    assert component_seeds(g1) == component_seeds(g2)
    with pytest.raises(ValueError):
        component_seeds(True)  # type: ignore[arg-type]
