"""The bad-input catalogue: every user-facing input, damaged, through the real CLI.

Each case runs ``python -m cfql ...`` in a subprocess and requires: exit status 2; exactly one
line on stderr, starting ``cfql: error:`` and naming the file and/or field (the case's needles);
no ``Traceback``; and no file created, changed or removed anywhere under the test's folder (the
``--out`` folder holds old outputs that must survive byte for byte; a missing ``--out`` folder
must not be created). docs/reliability.md lists the same inputs.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from tests.reliability.conftest import BASE_ARENA, REPO, run_cfql, snapshot

REF = str(REPO / "arenas" / "reference.toml")


@dataclass(frozen=True)
class Case:
    """One bad input: ``build(tmp)`` writes what it needs and returns (argv, needles)."""

    id: str
    build: Callable[[Path], tuple[list[str], list[str]]]


def _learn(arena: Path | str, out: Path, **over: str) -> list[str]:
    opts = {"behaviour": "avoid", "agent": "ql", "arena": str(arena), "steps": "20", "seed": "0",
            "out": str(out)}
    opts.update(over)
    argv = ["learn"]
    for k, v in opts.items():
        argv += [f"--{k.replace('_', '-')}", v]
    return argv


def _arena_case(id_: str, text: str | bytes, needles: list[str]) -> Case:
    """A damaged arena file given to ``cfql learn --arena``."""

    def build(tmp: Path) -> tuple[list[str], list[str]]:
        f = tmp / "bad.toml"
        if isinstance(text, bytes):
            f.write_bytes(text)
        else:
            f.write_text(text)
        return _learn(f, tmp / "out"), ["bad.toml", *needles]

    return Case(id_, build)


def _sub(old: str, new: str) -> str:
    assert old in BASE_ARENA, old
    return BASE_ARENA.replace(old, new, 1)


BOX = 'center_m = [0.5, 0.5]\nsize_m = [0.2, 0.05]'
CYL = 'center_m = [0.3, 0.7]\nradius_m = 0.04'
POLY = 'vertices_m = [[0.6, 0.1], [0.7, 0.1], [0.65, 0.2]]'
START = 'position_m = [0.1, 0.1]\nheading_deg = 0'
LIGHT = 'position_m = [0.85, 0.85]'

ARENA_CASES = [
    _arena_case("arena-empty-file", "", ["arena"]),
    _arena_case("arena-malformed-toml", "[[arena\nwidth_m = 1", ["TOML"]),
    _arena_case("arena-binary-garbage", bytes(range(256)) * 4, ["TOML"]),
    _arena_case("arena-width-wrong-type", _sub("width_m = 1.0", 'width_m = "wide"'),
                ["arena.width_m"]),
    _arena_case("arena-width-nan", _sub("width_m = 1.0", "width_m = nan"), ["arena.width_m"]),
    _arena_case("arena-height-inf", _sub("height_m = 1.0", "height_m = inf"), ["arena.height_m"]),
    _arena_case("arena-width-negative", _sub("width_m = 1.0", "width_m = -1.0"),
                ["arena.width_m"]),
    _arena_case("arena-height-zero", _sub("height_m = 1.0", "height_m = 0"), ["arena.height_m"]),
    _arena_case("arena-missing-arena-table", _sub("[arena]\nwidth_m = 1.0\nheight_m = 1.0\n", ""),
                ["arena"]),
    _arena_case("arena-unknown-top-key", "colour = 'red'\n" + BASE_ARENA, ["colour"]),
    _arena_case("arena-unknown-obstacle-key", _sub(CYL, CYL + "\nheight_m = 0.1"),
                ["obstacles[1]"]),
    _arena_case("arena-unknown-shape", _sub('shape = "box"', 'shape = "star"'),
                ["obstacles[0].shape"]),
    _arena_case("arena-cylinder-negative-radius", _sub("radius_m = 0.04", "radius_m = -0.1"),
                ["obstacles[1].radius_m"]),
    _arena_case("arena-box-zero-size", _sub("size_m = [0.2, 0.05]", "size_m = [0.0, 0.05]"),
                ["obstacles[0].size_m"]),
    _arena_case("arena-box-center-wrong-length", _sub("center_m = [0.5, 0.5]",
                                                      "center_m = [0.5, 0.5, 0.5]"),
                ["obstacles[0].center_m"]),
    _arena_case("arena-polygon-two-vertices",
                _sub(POLY, "vertices_m = [[0.6, 0.1], [0.7, 0.1]]"), ["obstacles[2].vertices_m"]),
    _arena_case("arena-polygon-self-intersecting",
                _sub(POLY, "vertices_m = [[0.6, 0.1], [0.7, 0.2], [0.7, 0.1], [0.6, 0.2]]"),
                ["obstacles[2]"]),
    _arena_case("arena-obstacle-outside", _sub("center_m = [0.3, 0.7]", "center_m = [1.5, 0.7]"),
                ["obstacles[1]"]),
    _arena_case("arena-light-outside", _sub(LIGHT, "position_m = [1.2, 0.85]"),
                ["light.position_m"]),
    _arena_case("arena-light-inside-obstacle", _sub(LIGHT, "position_m = [0.3, 0.7]"),
                ["light.position_m"]),
    _arena_case("arena-start-inside-obstacle", _sub(START, "position_m = [0.5, 0.5]"),
                ["starts[0].position_m"]),
    _arena_case("arena-start-outside", _sub(START, "position_m = [-0.1, 0.1]"),
                ["starts[0].position_m"]),
    _arena_case("arena-no-starts", BASE_ARENA.split("[[starts]]")[0], ["starts"]),
    _arena_case("arena-goal-radius-zero", _sub("radius_m = 0.15", "radius_m = 0.0"),
                ["goal.radius_m"]),
    _arena_case("arena-heading-wrong-type", _sub("heading_deg = 0", 'heading_deg = "north"'),
                ["starts[0].heading_deg"]),
]


def _missing_arena(tmp: Path) -> tuple[list[str], list[str]]:
    return _learn(tmp / "nope.toml", tmp / "out"), ["--arena", "nope.toml"]


def _learn_opt(id_: str, needles: list[str], **over: str) -> Case:
    return Case(id_, lambda tmp: (_learn(REF, tmp / "out", **over), needles))


def _navigate(tmp: Path, **over: str) -> list[str]:
    opts = {"agent": "cfql", "arena": REF, "start": "0", "seed": "0", "max_steps": "20",
            "out": str(tmp / "out")}
    opts.update(over)
    argv = ["navigate"]
    for k, v in opts.items():
        argv += [f"--{k.replace('_', '-')}", v]
    return argv


def _out_is_file(tmp: Path) -> tuple[list[str], list[str]]:
    f = tmp / "out.txt"
    f.write_text("not a folder\n")
    return _learn(REF, f), ["--out", "out.txt"]


OPTION_CASES = [
    Case("arena-file-missing", _missing_arena),
    _learn_opt("learn-steps-zero", ["--steps"], steps="0"),
    _learn_opt("learn-steps-not-integer", ["--steps"], steps="ten"),
    _learn_opt("learn-seed-negative", ["--seed"], seed="-1"),
    _learn_opt("learn-seed-too-large", ["--seed"], seed=str(2**32)),
    _learn_opt("learn-unknown-agent", ["--agent"], agent="dqn"),
    _learn_opt("learn-unknown-behaviour", ["--behaviour"], behaviour="fly"),
    Case("learn-out-is-a-file", _out_is_file),
    Case("learn-unknown-option",
         lambda tmp: (_learn(REF, tmp / "out") + ["--frobnicate"], ["--frobnicate"])),
    Case("navigate-start-out-of-range",
         lambda tmp: (_navigate(tmp, start="7"), ["--start", "reference.toml"])),
    Case("navigate-max-steps-zero", lambda tmp: (_navigate(tmp, max_steps="0"), ["--max-steps"])),
    Case("navigate-policy-missing",
         lambda tmp: (_navigate(tmp, policy=str(tmp / "none.json")), ["--policy", "none.json"])),
]


# ---- policy files -------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def policies(tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    """Real policy files of a short ``cfql learn`` run, per agent."""
    out: dict[str, bytes] = {}
    for agent in ("ql", "cfql"):
        d = tmp_path_factory.mktemp(f"policy_{agent}")
        r = run_cfql(*_learn(REF, d, agent=agent, steps="50"))
        assert r.returncode == 0, r.stderr
        out[agent] = (d / "policy.json").read_bytes()
    return out


def _policy_case(id_: str, damage: Callable[[dict[str, bytes]], bytes], needles: list[str],
                 command: str = "navigate") -> Case:
    def build(tmp: Path) -> tuple[list[str], list[str]]:
        f = tmp / "policy.json"
        f.write_bytes(damage(_POLICIES))
        if command == "export":
            return (["export", "--policy", str(f), "--format", "c-header", "--out",
                     str(tmp / "out" / "policy.h")], ["policy.json", *needles])
        return _navigate(tmp, policy=str(f)), ["policy.json", *needles]

    return Case(id_, build)


_POLICIES: dict[str, bytes] = {}


def _resealed(raw: bytes, edit: Callable[[dict], None]) -> bytes:
    """The policy with ``edit`` applied and a valid checksum, so later checks are reached."""
    from cfql.policy import _checksum

    doc = json.loads(raw)
    edit(doc)
    doc["sha256"] = _checksum(doc)
    return json.dumps(doc, allow_nan=True).encode()


def _edited(raw: bytes) -> bytes:
    """The policy with one q-value changed and the old checksum kept (a corrupted file)."""
    doc = json.loads(raw)
    doc["tables"]["avoid"]["values"][0] += 1
    return json.dumps(doc).encode()


def _set_value(doc: dict, value: object) -> None:
    doc["tables"]["avoid"]["values"][4] = value


POLICY_CASES = [
    _policy_case("policy-truncated", lambda p: p["cfql"][: len(p["cfql"]) // 2], ["JSON"]),
    _policy_case("policy-empty", lambda p: b"", ["JSON"]),
    _policy_case("policy-binary-garbage", lambda p: bytes(range(255, -1, -1)) * 8, ["JSON"]),
    _policy_case("policy-corrupted-value", lambda p: _edited(p["cfql"]), ["sha256"]),
    _policy_case("policy-foreign-json", lambda p: b'{"hello": "world"}\n', ["format"]),
    _policy_case("policy-wrong-agent", lambda p: p["ql"], ["agent"]),
    _policy_case("policy-wrong-version",
                 lambda p: _resealed(p["cfql"], lambda d: d.update(version=99)), ["version"]),
    _policy_case("policy-value-out-of-range",
                 lambda p: _resealed(p["cfql"], lambda d: _set_value(d, 70000)),
                 ["tables.avoid.values[4]"]),
    _policy_case("policy-value-nan",
                 lambda p: _resealed(p["ql"], lambda d: _set_value(d, float("nan"))),
                 ["tables.avoid.values[4]"], command="export"),
    _policy_case("policy-wrong-shape",
                 lambda p: _resealed(p["cfql"], lambda d: d["tables"]["avoid"].update(
                     shape=[3, 9])), ["tables.avoid.shape"]),
    _policy_case("export-policy-truncated", lambda p: p["ql"][:100], ["JSON"], command="export"),
]


# ---- experiment options -------------------------------------------------------------------------


def _exp(id_: str, argv: list[str], needles: list[str]) -> Case:
    return Case(id_, lambda tmp: ([*argv, "--out", str(tmp / "out")], needles))


def _faults_bad_arena(tmp: Path) -> tuple[list[str], list[str]]:
    f = tmp / "bad.toml"
    f.write_text(_sub("radius_m = 0.04", "radius_m = -0.1"))
    return (["faults", "--quick", "--arena", str(f), "--out", str(tmp / "out")],
            ["bad.toml", "obstacles[1].radius_m"])


def _faults_out_is_file(tmp: Path) -> tuple[list[str], list[str]]:
    f = tmp / "results.txt"
    f.write_text("x\n")
    return ["faults", "--quick", "--out", str(f)], ["--out", "results.txt"]


EXPERIMENT_CASES = [
    _exp("reproduce-seeds-zero", ["reproduce", "--seeds", "0"], ["--seeds"]),
    _exp("reproduce-jobs-zero", ["reproduce", "--jobs", "0"], ["--jobs"]),
    _exp("reproduce-unknown-executor", ["reproduce", "--executor", "spark"], ["--executor"]),
    _exp("reproduce-ray-address-without-ray", ["reproduce", "--ray-address", "10.0.0.1:6379"],
         ["--ray-address"]),
    _exp("reproduce-unknown-arena", ["reproduce", "--arena", "atlantis"], ["atlantis"]),
    _exp("faults-seeds-zero", ["faults", "--seeds", "0"], ["--seeds"]),
    _exp("faults-seeds-not-integer", ["faults", "--seeds", "many"], ["--seeds"]),
    _exp("faults-base-seed-negative", ["faults", "--base-seed", "-3"], ["--base-seed"]),
    _exp("faults-unknown-arena", ["faults", "--arena", "atlantis"], ["atlantis"]),
    Case("faults-arena-invalid", _faults_bad_arena),
    Case("faults-out-is-a-file", _faults_out_is_file),
]

CASES = ARENA_CASES + OPTION_CASES + POLICY_CASES + EXPERIMENT_CASES


# The light walled in on all four sides: valid geometry, but no start can reach the goal.
WALLED_LIGHT = BASE_ARENA + "".join(
    f'[[obstacles]]\nshape = "box"\ncenter_m = [{x}, {y}]\nsize_m = [{w}, {h}]\n'
    for x, y, w, h in ((0.85, 0.72, 0.3, 0.02), (0.85, 0.98, 0.3, 0.02),
                       (0.72, 0.85, 0.02, 0.3), (0.98, 0.85, 0.02, 0.3))
)


def test_unreachable_goal_is_rejected(tmp_path: Path) -> None:
    f = tmp_path / "walled.toml"
    f.write_text(WALLED_LIGHT)
    r = run_cfql("arena", "check", str(f))
    assert r.returncode == 2 and "walled.toml" in r.stderr and len(r.stderr.splitlines()) == 1
    assert "goal" in r.stderr and "not reachable from starts[0]" in r.stderr
    assert "Traceback" not in r.stderr


def test_reachable_goal_passes_the_check(tmp_path: Path) -> None:
    # Without the bottom wall of the four the light is reachable from below.
    f = tmp_path / "three_walls.toml"
    head, *boxes = WALLED_LIGHT.split("[[obstacles]]")
    f.write_text("[[obstacles]]".join([head, *boxes[:-4], *boxes[-3:]]))
    r = run_cfql("arena", "check", str(f))
    assert r.returncode == 0, r.stderr


def test_catalogue_has_at_least_30_cases() -> None:
    assert len(CASES) >= 30
    assert len({c.id for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_exits_2_with_one_line(case: Case, tmp_path: Path,
                                         policies: dict[str, bytes]) -> None:
    _POLICIES.update(policies)
    out = tmp_path / "out"
    if not case.id.startswith("arena-file-missing"):
        # Old outputs that a rejected run must leave exactly as they are.
        out.mkdir()
        (out / "learn.json").write_text('{"old": true}\n')
        (out / "faults.json").write_text('{"old": true}\n')
        (out / "policy.h").write_text("/* old */\n")
    argv, needles = case.build(tmp_path)
    before = snapshot(tmp_path)
    r = run_cfql(*argv)
    after = snapshot(tmp_path)
    lines = r.stderr.splitlines()
    assert r.returncode == 2, f"exit {r.returncode}; stderr: {r.stderr[-2000:]}"
    assert "Traceback" not in r.stderr
    assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}:\n{r.stderr[-2000:]}"
    assert lines[0].startswith("cfql: error: "), lines[0]
    for needle in needles:
        assert needle in lines[0], f"{needle!r} not named in: {lines[0]}"
    assert after == before, "a rejected run created, changed or removed files"
