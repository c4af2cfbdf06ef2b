"""``--robot`` through every command that runs the robot, robot files, the robot schema, the
Gymnasium envs' ``robot=`` and reproduce's tasks."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tomllib
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from cfql.cli import main
from cfql.schemas import load_schema, validate
from cfql.sim.robot import load_robot, robots_dir, shipped_robots

#: (command line without --robot/--out, the output file, its schema).
RUNS = [
    (["learn", "--steps", "60"], "learn.json", "learn"),
    (["learn", "--reward", "paper", "--steps", "40"], "learn.json", "learn"),
    (["evaluate", "--baseline", "reactive", "--poses", "2", "--steps", "40"], "eval.json",
     "eval"),
    (["navigate", "--start", "0", "--max-steps", "40"], "run.json", "run"),
]
_IDS = ["learn-progress", "learn-paper", "evaluate", "navigate"]


@pytest.mark.parametrize("argv, name, schema", RUNS, ids=_IDS)
def test_each_command_records_the_robot_and_follows_its_schema(tmp_path: Path, argv, name,
                                                               schema, capsys) -> None:
    docs = {}
    for robot in ("nominal", "motors-swapped"):
        out = tmp_path / robot
        assert main([*argv, "--robot", robot, "--out", str(out)]) == 0
        docs[robot] = json.loads((out / name).read_text())
        validate(docs[robot], schema)
    assert "robot" not in docs["nominal"]  # The nominal robot's output is as before.
    assert docs["motors-swapped"]["robot"] == "motors-swapped"
    # Without --robot: the nominal robot, the same bytes.
    out = tmp_path / "default"
    assert main([*argv, "--out", str(out)]) == 0
    assert (out / name).read_bytes() == (tmp_path / "nominal" / name).read_bytes()


def test_a_variant_changes_what_the_run_sees(tmp_path: Path, capsys) -> None:
    """navigate's sensor rows are the readings the controller saw: swapped, they are the
    nominal readings swapped as long as both runs drive the same path (step 0 at least)."""
    rows = {}
    for robot in ("nominal", "ir-swapped", "ir-gain-half"):
        out = tmp_path / robot
        assert main(["navigate", "--start", "1", "--max-steps", "30", "--robot", robot,
                     "--out", str(out)]) == 0
        rows[robot] = json.loads((out / "run.json").read_text())["sensors"]
    first = rows["nominal"][0]
    assert rows["ir-swapped"][0] == [first[1], first[0], first[2], first[3]]
    assert rows["ir-gain-half"][0][2:] == first[2:]


def test_a_robot_file_by_path_and_the_default_folder(tmp_path: Path, capsys,
                                                     monkeypatch) -> None:
    f = tmp_path / "mine.toml"
    f.write_text('name = "my-robot"\nmotor_gain = [0.8, 0.8]\n')
    monkeypatch.chdir(tmp_path)
    assert main(["navigate", "--start", "0", "--max-steps", "20", "--robot", str(f)]) == 0
    runs = list((tmp_path / "runs").iterdir())
    assert [p.name for p in runs] == ["navigate-cfql-reference-seed0-start0-robot-my-robot"]
    assert json.loads((runs[0] / "run.json").read_text())["robot"] == "my-robot"


BAD_FILES = [
    ('name = "x"\nwheel_radius = 1.0\n', "wheel_radius"),
    ('body_scale = -1.5\n', "body_scale"),
    ('motor_channel = [0, 0]\n', "motor_channel"),
    ('ir_channel = [1, 2]\n', "ir_channel"),
    ('ir_gain = [nan, 1.0]\n', "ir_gain"),
    ('motor_sign = [1, 0]\n', "motor_sign"),
    ('ir_dead = [1, 0]\n', "ir_dead"),
    ('ir_gain = [1.0]\n', "ir_gain"),
    ('wheel_scale = 3.0\nbody_scale = 0.2\n', "wheel_scale"),
    ('name = 5\n', "name"),
    ('body_scale = \n', "not valid TOML"),
]
#: Every bad file through learn, evaluate and navigate; a few through reproduce (each case
#: starts a process).
CASES = [(c, t, f) for c in ("learn", "evaluate", "navigate") for t, f in BAD_FILES] + [
    ("reproduce", t, f) for t, f in BAD_FILES if f in ("body_scale", "motor_channel", "ir_gain")]


@pytest.mark.parametrize("command, text, field", CASES)
def test_a_bad_robot_file_exits_2_with_one_line_and_writes_nothing(tmp_path: Path, command: str,
                                                                   text: str,
                                                                   field: str) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(text)
    extra = {"evaluate": ["--baseline", "spin"]}.get(command, [])
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "cfql", command, *extra, "--robot", str(f),
                           "--out", str(out)], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and str(f) in lines[0] and field in lines[0], proc.stderr
    assert not out.exists() and not (tmp_path / "runs").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


#: Commands whose runs start from random poses (no pose fits the body) or from the arena's
#: starts (the first does not fit): (argv, what the line says).
TOO_BIG = [
    (["learn", "--steps", "60"], "no random start pose fits"),
    (["learn", "--behaviour", "seek", "--steps", "60"], "start 0 (0.1, 0.1) does not fit"),
    (["evaluate", "--baseline", "spin", "--poses", "2", "--steps", "20"],
     "no random start pose fits"),
    (["navigate", "--max-steps", "20"], "does not fit at start 0 (0.1, 0.1)"),
    (["adapt", "--quick", "--seeds", "1", "--variants", "{robot}"], "no random start pose fits"),
    (["reproduce", "--quick"], "does not fit"),
]


@pytest.mark.parametrize("argv, says", TOO_BIG, ids=[a[0] + str(i) for i, (a, _) in
                                                     enumerate(TOO_BIG)])
def test_a_body_too_big_for_the_arena_exits_2_with_one_line(tmp_path: Path, argv, says) -> None:
    """A robot file whose body (radius 0.285 m) fits neither the reference arena's starts
    nor anywhere in it: one line, before any output."""
    f = tmp_path / "huge.toml"
    f.write_text("body_scale = 10.0\n")
    out = tmp_path / "out"
    cmd = [a.replace("{robot}", str(f)) for a in argv]
    if "--variants" not in cmd:
        cmd += ["--robot", str(f)]
    proc = subprocess.run([sys.executable, "-m", "cfql", *cmd, "--out", str(out)],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and says in lines[0] and "0.285 m" in lines[0], proc.stderr
    if argv[0] == "navigate":
        assert str(f) in lines[0] and "reference.toml" in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["huge.toml"]


def test_an_unknown_robot_name_exits_2(tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-m", "cfql", "navigate", "--robot", "ir-swaped",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "ir-swapped" in proc.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.skipif(shutil.which("arduino-builder") is None or shutil.which("avr-gcc") is None,
                    reason="the processor in the loop needs arduino-builder and avr-gcc")
def test_the_firmware_in_the_loop_drives_a_variant_as_the_host_does(tmp_path: Path) -> None:
    """``navigate --mcu`` with a variant: the firmware reads the variant's sensors and drives its
    motors, step for step what the host controller does on that robot."""
    from cfql.mcu.navigate import navigate_mcu
    from cfql.runs import navigate_run

    arena = "arenas/reference.toml"
    run = navigate_mcu(arena, 1, 0, 150, "atmega328p", robot="left-motor-reversed")
    host = navigate_run(arena, "cfql", 1, 0, 150, robot="left-motor-reversed")
    nominal = navigate_run(arena, "cfql", 1, 0, 150)
    assert run["mcu"]["host_equal"] is True and run["robot"] == "left-motor-reversed"
    for key in ("trajectory", "sensors", "steps", "collisions"):
        assert run[key] == host[key], key
    assert run["trajectory"] != nominal["trajectory"]
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "cfql", "navigate", "--mcu", "atmega328p",
                           "--start", "1", "--max-steps", "30", "--robot", "motors-swapped",
                           "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "run.json").read_text())["robot"] == "motors-swapped"


def test_cfql_schema_robot_validates_every_shipped_variant(capsys) -> None:
    assert main(["schema", "robot"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == load_schema("robot")
    names = shipped_robots()
    assert len(names) >= 10
    import jsonschema

    validator = jsonschema.Draft202012Validator(printed)
    for name in names:
        doc = tomllib.loads((robots_dir() / f"{name}.toml").read_text())
        assert not list(validator.iter_errors(doc)), name
        assert load_robot(name).name == doc.get("name", name)
    # The schema refuses what the loader refuses (an unknown key, a bad permutation).
    for bad in ({"wheel_radius": 1.0}, {"motor_channel": [0, 0]}, {"motor_sign": [1, 0]}):
        assert list(validator.iter_errors(bad)), bad


def test_the_robot_files_are_packaged() -> None:
    root = Path(__file__).resolve().parents[1]
    assert "recursive-include robots *.toml" in (root / "MANIFEST.in").read_text()
    setup = (root / "setup.py").read_text()
    assert '"robots"' in setup


# --------------------------------------------------------------------------- envs


@pytest.mark.parametrize("engine", ["cfql", "mujoco"])
def test_the_single_envs_take_a_robot(engine: str) -> None:
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    pytest.importorskip("gymnasium")
    from cfql.envs.robot_envs import NavigationEnv, ObstacleAvoidanceEnv

    obs = {}
    for robot in (None, "ir-swapped", "big-body"):
        env = ObstacleAvoidanceEnv("cluttered", engine=engine, robot=robot)
        o, _ = env.reset(seed=3, options={"start": 0})
        obs[robot] = o
        assert env.robot.name == (robot or "nominal")
        env.step(1)
        env.close()
    assert list(obs["ir-swapped"]) == [obs[None][1], obs[None][0], *obs[None][2:]]
    big = ObstacleAvoidanceEnv("cluttered", engine=engine, robot="big-body")
    assert big.params.robot_radius_m == pytest.approx(1.5 * 0.0285)
    nav = NavigationEnv("reference", engine=engine, robot="motors-swapped")
    nav.reset(seed=0)
    nav.step(0)
    from cfql.errors import InputError

    with pytest.raises(InputError, match="shipped"):
        ObstacleAvoidanceEnv("reference", robot="no-such-robot")


@pytest.mark.parametrize("engine", ["cfql", "mujoco"])
def test_an_env_refuses_a_body_too_big_for_its_starts(tmp_path: Path, engine: str) -> None:
    """Episodes start at and around the arena's starts, so a body that does not fit at one
    is refused when the env is made, in one line, not at some later reset."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    pytest.importorskip("gymnasium")
    from cfql.envs.robot_envs import NavigationEnv, ObstacleAvoidanceEnv
    from cfql.envs.vector import ObstacleAvoidanceVectorEnv
    from cfql.errors import InputError

    f = tmp_path / "huge.toml"
    f.write_text("body_scale = 10.0\n")
    makers = [lambda: ObstacleAvoidanceEnv("reference", engine=engine, robot=str(f)),
              lambda: NavigationEnv("reference", engine=engine, robot=str(f))]
    if engine == "cfql":
        makers.append(lambda: ObstacleAvoidanceVectorEnv(2, "reference", robot=str(f)))
    for make in makers:
        with pytest.raises(InputError, match=r"robot 'huge': its body \(radius 0.285 m\) does "
                                             r"not fit at start 0 \(0.1, 0.1\) of .*reference"):
            make()


def test_the_nominal_env_equals_the_env_without_a_robot() -> None:
    pytest.importorskip("gymnasium")
    from cfql.envs.robot_envs import ObstacleAvoidanceEnv

    rollouts = []
    for robot in (None, "nominal"):
        env = ObstacleAvoidanceEnv("cluttered", robot=robot)
        o, _ = env.reset(seed=5)
        rows = [o]
        for t in range(200):
            o, r, *_ = env.step(t % 3)
            rows.append(np.append(o, r))
        rollouts.append(rows)
    for a, b in zip(*rollouts, strict=True):
        assert np.array_equal(a, b)


# --------------------------------------------------------------------------- reproduce


def test_reproduce_tasks_carry_the_robot_and_nominal_tasks_are_unchanged() -> None:
    from cfql.experiments.pipeline import ReproConfig, build_tasks
    from cfql.experiments.tasks import Task

    plain = build_tasks(ReproConfig(arena="arenas/reference.toml", seeds=1, bench_steps=10), 3)
    varied = build_tasks(ReproConfig(arena="arenas/reference.toml", seeds=1, bench_steps=10,
                                     robot="ir-swapped"), 3)
    paper = [(a, b) for a, b in zip(plain, varied, strict=True) if isinstance(a, Task)]
    assert len(paper) > 10
    robots = {b.robot for a, b in paper if a.kind in ("learn", "navigate")}
    assert robots == {"ir-swapped"}
    for a, b in paper:
        assert a.seed == b.seed  # A variant's run is the nominal run's twin.
        if a.kind != "plan":
            assert a.key != b.key and b.key.endswith("/robot-ir-swapped")
    # A nominal task's key and seed are those of a task built without the field.
    t = Task("navigate", "cfql", "arenas/reference.toml", start=0, seed_index=1, steps=50)
    assert t.robot == "nominal" and "robot" not in t.key


def test_reproduce_runs_a_variant_task_and_records_it_only_then() -> None:
    from cfql.experiments.tasks import Task, run_task

    base = Task("navigate", "cfql", "arenas/reference.toml", start=0, seed_index=0, steps=40)
    out = run_task(base)
    assert "robot" not in out["task"] and "robot" not in out["result"]
    assert set(out["task"]) == set(asdict(base)) - {"robot"}
    variant = run_task(Task(**{**asdict(base), "robot": "left-motor-reversed"}))
    assert variant["task"]["robot"] == "left-motor-reversed"
    assert variant["result"]["robot"] == "left-motor-reversed"
    assert variant["seed"] == out["seed"]
    assert variant["result"]["trajectory"] != out["result"]["trajectory"]
    baseline = run_task(Task("learn", "braitenberg", "arenas/reference.toml", "avoid",
                             steps=30, robot="motors-swapped"))
    assert baseline["task"]["robot"] == "motors-swapped"


def test_reproduce_robot_option_resolves_before_any_work(tmp_path: Path) -> None:
    from cfql.commands.reproduce import _robot
    from cfql.errors import InputError

    assert _robot("nominal") == "nominal"
    assert _robot("big-body") == "big-body"
    same = tmp_path / "same.toml"
    same.write_text('name = "nominal"\n')
    assert _robot(str(same)) == "nominal"
    other = tmp_path / "other.toml"
    other.write_text("ir_gain = [0.5, 0.5]\n")
    assert _robot(str(other)) == str(other.resolve())
    with pytest.raises(InputError):
        _robot("no-such-robot")
