"""The explore layer (the wall follower, core/src/explore.c): its steering rules, that it can be
turned off, that it finds a light behind a wall with a gap where the controller without it does
not, that no robot wedges nose-first in a corner, and that it stays inside the integer-only proof
of the CFQL robot."""

from __future__ import annotations

import importlib.util
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cfql.controller import AGENTS, Robot, RobotBatch
from cfql.runs import drive_to_goal, run_world

ROOT = Path(__file__).resolve().parents[2]
#: Fig. 9's OA actions at v = 80 (the learner's wheels).
FIG9 = {(0, 80), (80, 80), (80, 0)}
#: The follower's arcs (speed 80, turn 48) and its turns on the spot at half the speed.
ARC_LEFT, ARC_RIGHT, SPIN_LEFT, SPIN_RIGHT = (32, 80), (80, 32), (-40, 40), (40, -40)
OFF = {"explore_follow_steps": 0}


@pytest.mark.parametrize("agent", AGENTS)
def test_the_follower_keeps_the_wall_on_one_side_and_rounds_its_end(agent: str) -> None:
    r = Robot(agent, seed=1)
    # Wall on the left above the level 150: arc away (right), reported as avoid.
    out = r.step([200, 0, 0, 0])
    assert (out.behaviour_name, out.wheels) == ("avoid", ARC_RIGHT)
    # Below the level: arc towards it (left).
    assert r.step([100, 0, 0, 0]).wheels == ARC_LEFT
    # The nose on the wall (own side above 2 x level), or a wall ahead (the other IR above the
    # level): a turn on the spot away from the wall side.
    assert r.step([400, 0, 0, 0]).wheels == SPIN_RIGHT
    assert r.step([100, 200, 0, 0]).wheels == SPIN_RIGHT
    # The wall out of both rays: 16 steps of arc away, then 48 of turn on the spot towards the
    # wall side, in periods of 64, reported as wander; after 160 steps the follower lets go.
    # (Light that drifts, as for a robot that moves, keeps the stuck watch idle.)
    lost = [r.step([0, 0, 40 + t // 4, 40 + t // 4]) for t in range(170)]
    assert all(o.behaviour_name == "wander" for o in lost)
    wheels = [o.wheels for o in lost]
    assert wheels[:16] == [ARC_RIGHT] * 16 and wheels[16:64] == [SPIN_LEFT] * 48
    assert wheels[64:80] == [ARC_RIGHT] * 16 and wheels[80:128] == [SPIN_LEFT] * 48
    assert set(wheels[160:]) <= {(80, 80), (60, 100), (100, 60)}  # Wander's own wheels.
    # Mirrored: a wall on the right.
    r = Robot(agent, seed=1)
    assert r.step([0, 200, 0, 0]).wheels == ARC_LEFT
    assert r.step([0, 100, 0, 0]).wheels == ARC_RIGHT


@pytest.mark.parametrize("agent", AGENTS)
def test_a_near_light_or_follow_steps_zero_leaves_the_obstacle_to_the_learner(agent: str) -> None:
    # With the light near (a value above 300), the avoid learner acts: its Fig. 9 wheels.
    r = Robot(agent, seed=2, learning=False)
    assert all(r.step([200, 0, 310, 0]).wheels in FIG9 for _ in range(3))
    r = Robot(agent, seed=2, learning=False, **OFF)
    outs = [r.step([200, 0, 0, 0]) for _ in range(3)]
    assert all(o.behaviour_name == "avoid" and o.wheels in FIG9 for o in outs)
    # Only navigation has the layer: avoid mode is the learner's alone.
    r = Robot(agent, mode="avoid", seed=2, learning=False)
    assert all(r.step([200, 0, 0, 0]).wheels in FIG9 for _ in range(3))


@pytest.mark.parametrize("agent", AGENTS)
def test_the_follower_lets_go_at_a_wall_end_where_the_light_is_in_view(agent: str) -> None:
    r = Robot(agent, seed=3)
    assert r.step([200, 0, 0, 0]).wheels == ARC_RIGHT
    # The wall lost with the light at 180 (above the seek level, below 200): still following.
    assert r.step([0, 0, 180, 180]).behaviour_name == "wander"
    # Above 200 (CFQL_EXPLORE_SEEN_LEVEL): the search target takes over, and stays on.
    outs = [r.step([0, 0, 210, 180]) for _ in range(3)]
    assert all(o.behaviour_name == "seek" for o in outs)


def test_the_follower_takes_no_wall_for_cool_steps_after_following_steps() -> None:
    r = Robot("cfql", seed=4, explore_follow_steps=50, explore_cool_steps=30, learning=False)
    outs = [r.step([100, 0, 0, 0]) for _ in range(49 + 30 + 2)]
    assert all(o.wheels == ARC_LEFT for o in outs[:49])
    assert all(o.wheels in FIG9 for o in outs[49:79])  # The learner, while cooling down.
    assert outs[80].wheels == ARC_LEFT  # The wall taken again.


@pytest.mark.parametrize("field", ["speed", "turn"])
def test_bad_follower_wheels_are_rejected(field: str) -> None:
    with pytest.raises(ValueError, match="rejected"):
        Robot("ql", **{f"explore_{field}": 101})
    with pytest.raises(ValueError):
        Robot("cfql", **{f"explore_{field}": -1})


#: A hand-built arena: a wall across at y = 0.5 with one gap of 0.1 m (1.75 body diameters) at
#: x = 0.75..0.85, the light behind it at the far left, the start below at the far left, facing
#: the wall: the light is seen only through the gap, far from the straight line to it.
WALL_GAP = """name = "hand-wall-gap"

[arena]
width_m = 1
height_m = 1

[light]
position_m = [0.15, 0.85]

[goal]
radius_m = 0.15

[[obstacles]]
shape = "box"
center_m = [0.375, 0.5]
size_m = [0.75, 0.04]
angle_deg = 0

[[obstacles]]
shape = "box"
center_m = [0.925, 0.5]
size_m = [0.15, 0.04]
angle_deg = 0

[[starts]]
position_m = [0.15, 0.2]
heading_deg = 90
"""


def _reached(arena: Path, agent: str, seed: int, steps: int, engine: str = "cfql",
             **overrides: int) -> bool:
    _, world = run_world(str(arena), seed, engine=engine)
    world.reset_to_start(0)
    robot = RobotBatch(agent, 1, [seed], mode="navigate", **overrides)
    return bool(drive_to_goal(world, robot, steps)[0][0] >= 0)


def test_a_light_behind_a_wall_with_a_gap_is_found_with_the_follower(tmp_path: Path) -> None:
    arena = tmp_path / "wall_gap.toml"
    arena.write_text(WALL_GAP)
    runs = [(a, s) for a in AGENTS for s in range(8)]
    with_layer = sum(_reached(arena, a, s, 6000) for a, s in runs)
    without = sum(_reached(arena, a, s, 6000, **OFF) for a, s in runs)
    # Not every run: at the defaults the follower finds the gap (1.75 body diameters) in 13 of
    # these 24 runs, and no run finds it without the follower; in the others it keeps turning
    # at the wall end next to the gap and takes the wall beyond it.
    assert with_layer >= len(runs) // 2, (with_layer, without)
    assert without <= len(runs) // 3 and without < with_layer, (with_layer, without)


#: An empty arena with one start nose-first in each corner, 1.2 cm from both walls.
CORNERS = """name = "corners"

[arena]
width_m = 1
height_m = 1

[light]
position_m = [0.5, 0.5]

[goal]
radius_m = 0.05
""" + "".join(f"""
[[starts]]
position_m = [{x}, {y}]
heading_deg = {h}
""" for x, y, h in ((0.04, 0.04, 225), (0.96, 0.04, 315), (0.96, 0.96, 45), (0.04, 0.96, 135)))

#: A robot nose-first in a corner is out of it (its centre 10 cm away) within this many steps.
ESCAPE_STEPS = 600


def _escapes(arena: Path, engine: str, agent: str, start: int) -> bool:
    _, world = run_world(str(arena), start, engine=engine)
    world.reset_to_start(start)
    robot = RobotBatch(agent, 1, [start], mode="navigate")
    x0, y0 = world.poses[0][:2]
    far = [0.0]

    def record(t: int, poses: np.ndarray, *_: object) -> None:
        far[0] = max(far[0], math.hypot(poses[0][0] - x0, poses[0][1] - y0))

    drive_to_goal(world, robot, ESCAPE_STEPS, on_step=record)
    return far[0] > 0.10


ENGINES = ["cfql"] + (["mujoco"] if importlib.util.find_spec("mujoco") else [])


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("agent", AGENTS)
def test_no_robot_wedges_nose_first_in_a_corner(tmp_path: Path, engine: str, agent: str) -> None:
    arena = tmp_path / "corners.toml"
    arena.write_text(CORNERS)
    assert all(_escapes(arena, engine, agent, k) for k in range(4))


def test_the_integer_only_proof_covers_the_explore_layer() -> None:
    spec = importlib.util.spec_from_file_location("avr_check", ROOT / "core/scripts/avr_check.py")
    assert spec is not None and spec.loader is not None
    avr_check = importlib.util.module_from_spec(spec)
    sys.modules["avr_check"] = avr_check  # Its dataclasses look their module up there.
    spec.loader.exec_module(avr_check)
    # The behaviour layers of the CFQL controller are all in its proof.
    layers = {"wander.c", "avoid.c", "seek.c", "stop.c", "explore.c", "subsumption.c"}
    assert {f"core/src/{f}" for f in layers} <= set(avr_check.CONTROLLER_CFQL_SOURCES)
    if shutil.which("avr-gcc") is None:
        pytest.skip("avr-gcc not installed")
    proc = subprocess.run([sys.executable, str(ROOT / "core/scripts/avr_check.py"),
                           "--only", "controller_cfql"], capture_output=True, text=True)
    assert "VIOLATION" not in proc.stdout, proc.stdout
