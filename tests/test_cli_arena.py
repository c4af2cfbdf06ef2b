"""``cfql arena check`` and ``cfql arena show`` as a user runs them (subprocess)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "arenas" / "reference.toml"

GOOD = """\
name = "t"
[arena]
width_m = 1.0
height_m = 1.0
[light]
position_m = [0.8, 0.8]
[goal]
radius_m = 0.15
[[obstacles]]
shape = "box"
center_m = [0.5, 0.5]
size_m = [0.2, 0.05]
angle_deg = 30
[[obstacles]]
shape = "cylinder"
center_m = [0.3, 0.6]
radius_m = 0.04
[[obstacles]]
shape = "polygon"
vertices_m = [[0.6, 0.1], [0.7, 0.1], [0.65, 0.2]]
[[starts]]
position_m = [0.1, 0.1]
heading_deg = 0
"""

# (name, text replacement (old, new) applied to GOOD, text the message must contain)
BAD = [
    ("syntax", ("width_m = 1.0", "width_m = = 1.0"), "not valid TOML"),
    ("no_arena", ("[arena]\nwidth_m = 1.0\nheight_m = 1.0\n", ""), "arena is missing"),
    ("negative_width", ("width_m = 1.0", "width_m = -1.0"), "arena.width_m must be > 0"),
    ("nan_height", ("height_m = 1.0", "height_m = nan"), "arena.height_m must be finite"),
    ("string_width", ("width_m = 1.0", 'width_m = "wide"'), "arena.width_m must be a number"),
    ("unknown_top_key", ('name = "t"', 'name = "t"\ncolour = "red"'), "colour is not a known key"),
    ("unknown_obstacle_key", ("radius_m = 0.04", "radius_m = 0.04\nheight_m = 0.1"),
     "obstacles[1].height_m is not a known key"),
    ("negative_radius", ("radius_m = 0.04", "radius_m = -0.1"),
     "obstacles[1].radius_m must be > 0 (got -0.1)"),
    ("zero_size", ("size_m = [0.2, 0.05]", "size_m = [0.2, 0.0]"),
     "obstacles[0].size_m[1] must be > 0"),
    ("short_size", ("size_m = [0.2, 0.05]", "size_m = [0.2]"),
     "obstacles[0].size_m must be a list of 2 numbers"),
    ("unknown_shape", ('shape = "cylinder"', 'shape = "sphere"'),
     "obstacles[1].shape must be one of box, cylinder, polygon"),
    ("two_vertices", ("vertices_m = [[0.6, 0.1], [0.7, 0.1], [0.65, 0.2]]",
                      "vertices_m = [[0.6, 0.1], [0.7, 0.1]]"),
     "obstacles[2].vertices_m must be a list of >= 3"),
    ("bowtie", ("vertices_m = [[0.6, 0.1], [0.7, 0.1], [0.65, 0.2]]",
                "vertices_m = [[0.6, 0.1], [0.7, 0.2], [0.7, 0.1], [0.6, 0.2]]"),
     "obstacles[2].vertices_m must be a simple polygon"),
    ("outside", ("center_m = [0.3, 0.6]", "center_m = [0.98, 0.6]"),
     "obstacles[1] must lie inside the arena"),
    ("start_in_obstacle", ("position_m = [0.1, 0.1]", "position_m = [0.3, 0.62]"),
     "starts[0].position_m must leave the robot body"),
    ("start_touching_wall", ("position_m = [0.1, 0.1]", "position_m = [0.02, 0.1]"),
     "starts[0].position_m must leave the robot body"),
    ("light_in_obstacle", ("position_m = [0.8, 0.8]", "position_m = [0.3, 0.6]"),
     "light.position_m must not be inside obstacles[1]"),
    ("light_outside", ("position_m = [0.8, 0.8]", "position_m = [1.5, 0.8]"),
     "light.position_m must lie inside the arena"),
    ("bad_heading", ("heading_deg = 0", "heading_deg = inf"),
     "starts[0].heading_deg must be finite"),
    ("no_starts", ("[[starts]]\nposition_m = [0.1, 0.1]\nheading_deg = 0\n", ""),
     "starts is missing"),
    ("bad_attenuation",
     ("position_m = [0.8, 0.8]", "position_m = [0.8, 0.8]\nattenuation = [1, 0]"),
     "light.attenuation must be a list of 3 numbers"),
    ("bad_goal", ("radius_m = 0.15", "radius_m = 0"), "goal.radius_m must be > 0"),
]


def cfql(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cfql", *args], capture_output=True, text=True,
                          timeout=60, check=False)


def test_check_good_file(tmp_path: Path) -> None:
    f = tmp_path / "good.toml"
    f.write_text(GOOD)
    res = cfql("arena", "check", str(f))
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()
    assert len(lines) == 1 and "ok" in lines[0] and "3 obstacles" in lines[0]


def test_check_reference() -> None:
    res = cfql("arena", "check", str(REFERENCE))
    assert res.returncode == 0 and "3 starts" in res.stdout


@pytest.mark.parametrize("name, change, expect", BAD, ids=[b[0] for b in BAD])
def test_bad_files_exit_2_with_one_line(tmp_path: Path, name: str, change, expect: str) -> None:
    assert change[0] in GOOD, "the test's replacement must apply"
    f = tmp_path / f"{name}.toml"
    f.write_text(GOOD.replace(change[0], change[1], 1))
    res = cfql("arena", "check", str(f))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    assert str(f) in lines[0] and expect in lines[0], lines[0]


def test_missing_file_exit_2(tmp_path: Path) -> None:
    res = cfql("arena", "check", str(tmp_path / "none.toml"))
    assert res.returncode == 2 and "cannot read" in res.stderr


def test_show_writes_png(tmp_path: Path) -> None:
    out = tmp_path / "ref.png"
    res = cfql("arena", "show", str(REFERENCE), "--out", str(out))
    assert res.returncode == 0, res.stderr
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert [p.name for p in tmp_path.iterdir()] == ["ref.png"]  # No temporary left over.


def test_show_bad_input_leaves_no_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(GOOD.replace("radius_m = 0.04", "radius_m = -1"))
    out = tmp_path / "x.png"
    res = cfql("arena", "show", str(bad), "--out", str(out))
    assert res.returncode == 2 and not out.exists()
    res = cfql("arena", "show", str(REFERENCE), "--out", str(tmp_path / "no" / "x.png"))
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
    res = cfql("arena", "show", str(REFERENCE), "--out", str(tmp_path / "x.jpg"))
    assert res.returncode == 2 and "png" in res.stderr


def test_help() -> None:
    res = cfql("arena", "--help")
    assert res.returncode == 0 and "check" in res.stdout and "show" in res.stdout
