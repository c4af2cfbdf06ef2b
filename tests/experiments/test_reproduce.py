"""`cfql reproduce` end to end on a tiny configuration: outputs, determinism, bad input."""

from __future__ import annotations

import contextlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

from cfql.cli import main
from cfql.fileio import MARKER

#: Every test here runs or reads a whole (tiny) reproduction.
pytestmark = pytest.mark.slow

# A tiny configuration through the hidden test knobs: 2 seeds, 60 learning iterations,
# 200-step navigation budget. Everything else is the real pipeline.
TINY = ["reproduce", "--seeds", "2", "--learn-steps", "60", "--max-steps", "200",
        "--bench-steps", "200"]
DETERMINISTIC = ["metrics.json", "runs.json", "figures/data.json"]


def _expected_files() -> list[str]:
    names = ["metrics.json", "runs.json", "report.md", "report.html", "timing.json",
             "figures/data.json"]
    paper = {11: "ql_avoid_rewards", 12: "ql_avoid_accumulated", 13: "ql_seek_rewards",
             14: "ql_seek_accumulated", 18: "fql_avoid_rewards", 19: "fql_avoid_accumulated",
             23: "cfql_avoid_rewards", 24: "cfql_avoid_accumulated"}
    for first, agent in ((15, "ql"), (20, "fql"), (25, "cfql")):
        for s in range(3):
            paper[first + s] = f"{agent}_trajectory_start{s}"
    stems = [f"fig{n}_{v}" for n, v in sorted(paper.items())]
    stems += ["cmp_avoid_accumulated", "cmp_navigation_bars", "bench_learning_curves",
              "bench_scores", "seek_shipped_start_rewards", "seek_shipped_start_accumulated"]
    stems += [f"cmp_trajectories_start{s}" for s in (0, 1, 2)]
    for stem in stems:
        names += [f"figures/{stem}.png", f"figures/{stem}.svg"]
    names += [f"figures/replay_{a}_start0.gif" for a in ("ql", "fql", "cfql")]
    names.append("figures/adapt.png")  # What learning is for (robot variants), PNG only.
    return names


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("repro") / "results"
    assert main([*TINY, "--jobs", "1", "--out", str(out)]) == 0
    return out


def test_every_output_is_written(tiny_run: Path) -> None:
    for name in _expected_files():
        assert (tiny_run / name).is_file(), name
        assert (tiny_run / name).stat().st_size > 0, name
    for gif in tiny_run.glob("figures/*.gif"):
        assert gif.stat().st_size < 1_500_000
    assert not list(tiny_run.parent.glob(".results.*"))  # No staging folder left behind.


def test_metrics_follow_the_contract(tiny_run: Path) -> None:
    m = json.loads((tiny_run / "metrics.json").read_text())
    for a in ("ql", "fql", "cfql"):
        acc = m["agents"][a]["avoid"]["accumulated_paper_scale"]
        assert set(acc) >= {"median", "mean", "ci95"}
        assert acc["ci95"][0] <= acc["median"] <= acc["ci95"][1]
        nav = m["agents"][a]["navigation"]
        assert 0.0 <= nav["success_rate"] <= 1.0
        for k in ("steps", "path_length_m", "turning_rad"):
            assert isinstance(nav[k]["median"], float)
        assert nav["runs"] == 2 * 3
    assert m["agents"]["ql"]["seek"]["iterations"] == 60
    assert "avoid" in m["agents"]["random"] and "navigation" in m["agents"]["braitenberg"]
    assert all(p["reachable"] and p["length_m"] > 0 for p in m["optimum"].values())
    assert len(m["targets"]) >= 10
    for t in m["targets"]:
        assert set(t) >= {"name", "value", "met"}
    b = m["benchmark"]
    assert set(b["scores"]) >= {"ql", "fql", "cfql", "spin", "forward", "random", "reactive",
                                "braitenberg", "ql-untrained"}
    assert len(b["scores"]["cfql"]["per_seed"]) == 2
    assert set(b["tests"]) >= {"vs_untrained", "vs_baselines", "learners", "cfql_vs_095_fql"}
    assert set(m["seek_learned"]["policies"]) == {"learned", "learned-shaped", "untrained",
                                                   "random", "prior", "prior+learned"}
    assert m["agents"]["spin"]["avoid"]["ceiling_runs"] <= 2
    # The random policy's accumulated reward is recomputed from runs.json.
    runs = json.loads((tiny_run / "runs.json").read_text())
    rnd = sorted(r["accumulated_paper_scale"] for r in runs
                 if r["agent"] == "random" and r["kind"] == "learn")
    assert m["agents"]["random"]["avoid"]["accumulated_paper_scale"]["median"] == sum(rnd) / 2
    assert "wall_time" not in (tiny_run / "metrics.json").read_text()


def test_report_has_tables_claims_and_embedded_images(tiny_run: Path) -> None:
    md = (tiny_run / "report.md").read_text()
    assert md.index("## What was reproduced") < md.index("## Does it learn?")
    assert "uninformative" in md and "**cannot tell**" in md
    # Two seeds give no verdict: a quick or few-seed run says so, and reproduces nothing.
    assert "it is not the 20-seed result" in md and "**reproduced**" not in md
    assert "not measured in this run" in md
    assert "| target | value | threshold | met |" in md and "Wall time" in md
    html = (tiny_run / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 27 and html.count("data:image/gif") == 3
    assert "## What learning is for" in md
    assert "src='figures/" not in html


def _files(out: Path) -> dict[str, bytes]:
    """Every output file's bytes; the reports up to their "Run" section (command, wall time)."""
    files = {p.relative_to(out).as_posix(): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    for name, run in (("report.md", b"\n## Run\n"), ("report.html", b"<h2 id='run'>")):
        files[name] = files[name][: files[name].rindex(run)]
    del files["timing.json"]
    return files


def test_two_workers_give_identical_bytes(
    tiny_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Runs and render tasks in this process vs on 2 spawned workers: the same files, byte for
    # byte (same machine, same matplotlib and Pillow).
    from cfql.commands import reproduce as cmd
    from cfql.experiments.render import RenderTask

    total, done = [], []
    monkeypatch.setattr(cmd, "progress_bar",
                        lambda _desc: contextlib.nullcontext((total.append, done.append)))
    out = tmp_path / "again"
    assert main([*TINY, "--jobs", "2", "--out", str(out)]) == 0
    # The progress bar counts every render task, and reaches its total only with the report.
    assert total == [len(done)] and done[-1].kind == "render"
    assert sum(isinstance(t, RenderTask) for t in done) == 26 + 3  # Figures, GIFs.
    one, two = _files(tiny_run), _files(out)
    expected = {*_expected_files(), MARKER} - {"timing.json"}
    assert sorted(one) == sorted(two) == sorted(expected)
    for name in sorted(one):
        assert two[name] == one[name], name


@pytest.mark.slow
def test_ray_gives_identical_bytes(tiny_run: Path, tmp_path: Path) -> None:
    pytest.importorskip("ray")
    out = tmp_path / "ray"
    assert main([*TINY, "--executor", "ray", "--out", str(out)]) == 0
    for name in DETERMINISTIC:
        assert (out / name).read_bytes() == (tiny_run / name).read_bytes(), name


def test_interrupted_run_leaves_out_untouched(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from cfql.experiments import figures
    from cfql.fileio import WHOLE, _record_bytes

    out = tmp_path / "results"
    out.mkdir()
    (out / "metrics.json").write_text("old\n")
    # An earlier run's results: its record lists what it wrote, so a new run may replace them.
    (out / MARKER).write_bytes(_record_bytes(WHOLE, {"metrics.json"}))
    real_save = figures.save
    calls = []

    def save_then_fail(*args: object, **kwargs: object) -> list[str]:
        # Some figures are already written into the staging folder when the run dies.
        calls.append(1)
        if len(calls) > 3:
            raise RuntimeError("injected failure while drawing figures")
        return real_save(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(figures, "save", save_then_fail)
    with pytest.raises(RuntimeError, match="injected"):
        main([*TINY, "--seeds", "1", "--jobs", "1", "--out", str(out)])
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "metrics.json"]
    assert (out / "metrics.json").read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]
    fresh = tmp_path / "fresh"
    calls.clear()
    with pytest.raises(RuntimeError, match="injected"):
        main([*TINY, "--seeds", "1", "--jobs", "1", "--out", str(fresh)])
    assert not fresh.exists()


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--seeds", "0"], "--seeds"),
        (["--seeds", "many"], "--seeds"),
        (["--jobs", "0"], "--jobs"),
        (["--executor", "slurm"], "--executor"),
        (["--ray-address", "10.0.0.1:6379"], "--ray-address"),
        (["--executor", "ray", "--jobs", "2"], "--jobs"),
        (["--executor", "ray", "--ray-address", "127.0.0.1:1"], "ray"),
        (["--arena", "no/such/arena.toml"], "arena.toml"),
        (["--out", "FILE"], "--out"),
        (["--out", "FILE/sub"], "--out"),
        (["--bogus"], "--bogus"),
    ],
)
def test_bad_options_exit_2_with_one_line(args: list[str], needle: str, tmp_path: Path) -> None:
    f = tmp_path / "file.txt"
    f.write_text("x")
    args = [str(f) if a == "FILE" else a.replace("FILE", str(f)) for a in args]
    if "--out" not in args:
        args += ["--out", str(tmp_path / "out")]
    proc = subprocess.run([sys.executable, "-m", "cfql", "reproduce", *args],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists()
    assert f.read_text() == "x"


def test_unreachable_goal_is_rejected_before_any_run(tmp_path: Path) -> None:
    # The light walled in on four sides: valid geometry, but no start reaches the goal circle.
    text = Path("arenas/reference.toml").read_text()
    for x, y, w, h in ((0.85, 0.72, 0.3, 0.02), (0.85, 0.98, 0.3, 0.02),
                       (0.72, 0.85, 0.02, 0.3), (0.98, 0.85, 0.02, 0.3)):
        text += f'\n[[obstacles]]\nshape = "box"\ncenter_m = [{x}, {y}]\nsize_m = [{w}, {h}]\n'
    arena = tmp_path / "walled.toml"
    arena.write_text(text.replace("[[obstacles]]\nshape = \"box\"\ncenter_m = [0.86, 0.45]\n"
                                  "size_m = [0.28, 0.05]\n", ""))
    proc = subprocess.run([sys.executable, "-m", "cfql", "reproduce", "--arena", str(arena),
                           "--out", str(tmp_path / "out")], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    # Arena loading or, failing that, the planner rejects it; either way one line naming both.
    assert len(lines) == 1 and "walled.toml" in lines[0] and "starts[0]" in lines[0]
    assert not (tmp_path / "out").exists()


def _chromium() -> str | None:
    import shutil

    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(_chromium() is None, reason="needs Debian's chromium (scripts/setup.sh)")
def test_report_renders_in_a_real_browser(tiny_run: Path, tmp_path: Path) -> None:
    """report.html in headless Chromium: no console errors, every image decodes, not blank."""
    from PIL import Image

    page = tmp_path / "report.html"
    probe = ("<script>window.addEventListener('load', () => { const im = [...document.images];"
             " const bad = im.filter(i => !(i.complete && i.naturalWidth > 0)).length;"
             " document.title = 'IMAGES ' + im.length + ' BAD ' + bad; });</script></body>")
    page.write_text((tiny_run / "report.html").read_text().replace("</body>", probe))
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr", "--v=0",
             "--virtual-time-budget=5000"]
    dom = subprocess.run([_chromium(), *flags, "--dump-dom", page.as_uri()],
                         capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    title = dom.stdout.split("<title>", 1)[1].split("</title>", 1)[0]
    n_images = int(title.split()[1])
    assert title.endswith("BAD 0") and n_images == 30, title
    console = [ln for ln in dom.stderr.splitlines() if "CONSOLE" in ln]
    assert not [ln for ln in console if "ERROR" in ln or "Uncaught" in ln], console
    shot = tmp_path / "shot.png"
    r = subprocess.run([_chromium(), *flags, "--window-size=1200,1600",
                        f"--screenshot={shot}", (tiny_run / "report.html").as_uri()],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and shot.is_file(), r.stderr[-2000:]
    pixels = Image.open(shot).convert("L")
    lo, hi = pixels.getextrema()
    assert hi - lo > 100  # Text and figures, not a blank page.
