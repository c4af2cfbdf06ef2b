"""cfql.rules: every constant, enum, reward and the goal test agree with the compiled core."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cfql import _core, rules
from cfql.sim import load_arena

lib = _core.lib
VALUES = [0, 1, 99, 100, 101, 299, 300, 301, 1023, 65535]


def _grid() -> np.ndarray:
    return np.array([(a, b, c, d) for a in VALUES for b in VALUES
                     for c in VALUES[::3] for d in VALUES[::3]], dtype=np.uint16)


@pytest.mark.parametrize("name,cfun,cols", [
    ("avoid", "cfql_reward_avoid", (0, 1)),
    ("avoid_compact", "cfql_reward_avoid_compact", (0, 1)),
    ("seek", "cfql_reward_seek", (2, 3)),
    ("seek_compact", "cfql_reward_seek_compact", (2, 3)),
])
def test_each_reward_design_equals_the_c_function(name: str, cfun: str, cols: tuple) -> None:
    s = _grid()
    py = rules.REWARDS[name](s)
    c = [getattr(lib, cfun)(int(r[cols[0]]), int(r[cols[1]])) for r in s]
    assert py.dtype == np.int64 and py.shape == (len(s),)
    assert py.tolist() == c


def test_rewards_are_vectorised_over_leading_axes() -> None:
    s = _grid().reshape(10, -1, 4)
    assert rules.reward_avoid(s).shape == s.shape[:2]
    assert int(rules.reward_avoid([100, 101, 0, 0])) == 0
    with pytest.raises(ValueError, match="columns 2 and 3"):
        rules.reward_seek(np.zeros((3, 2)))


def test_light_near_is_the_stop_activation() -> None:
    s = _grid()
    c = [lib.cfql_stop_active(_core.ffi.new("cfql_sensors_t *", {
        "ir": [int(r[0]), int(r[1])], "light": [int(r[2]), int(r[3])]})) for r in s]
    assert rules.light_near(s).astype(int).tolist() == c


def test_enums_and_constants_come_from_the_core() -> None:
    assert rules.BEHAVIOURS == ("wander", "seek", "stop", "avoid")
    assert [rules.BEHAVIOUR_INDEX[b] for b in rules.BEHAVIOURS] == [0, 1, 2, 3]
    assert rules.MODES == {"navigate": lib.CFQL_MODE_NAVIGATE, "avoid": lib.CFQL_MODE_AVOID,
                           "seek": lib.CFQL_MODE_SEEK}
    assert (rules.STATES, rules.RULES, rules.ACTIONS) == (9, 9, 3)
    assert (rules.IR_FAR_THRESHOLD, rules.LIGHT_NEAR_THRESHOLD) == (100, 300)
    assert rules.STATUS[lib.CFQL_ERR_PARAM].startswith("a parameter")


def test_at_goal_and_reached() -> None:
    arena = load_arena(Path(__file__).resolve().parents[1] / "arenas" / "reference.toml")
    lx, ly = arena.light_position_m
    r = arena.goal_radius_m
    poses = np.array([[lx, ly, 0.0], [lx + 0.999 * r, ly, 1.0], [lx, ly + 1.001 * r, 0.0],
                      [0.0, 0.0, 0.0]])
    assert rules.at_goal(arena, poses).tolist() == [True, True, False, False]
    assert bool(rules.at_goal(arena, poses[0])) is True
    stop, seek = rules.BEHAVIOUR_INDEX["stop"], rules.BEHAVIOUR_INDEX["seek"]
    assert rules.reached(arena, poses, [stop, seek, stop, stop]).tolist() == [
        True, False, False, False]
