"""Print the hostile-input cases of docs/reliability.md with their measured behaviour.

    PYTHONPATH=src python3 -m tests.reliability.measure_hostile

Each case runs ``python -m cfql ...`` in a fresh process; the table gives the exit status, the
wall time, the peak resident memory of that process (``wait4``) and the first stderr line.
"""

from __future__ import annotations

import json
import os
import stat
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
from tests.reliability.hostile import arena_text, cylinders, run_measured

from cfql import policy as P

REF = "reference"


def _polygon(n: int, r: float = 0.2) -> str:
    pts = ", ".join(f"[{0.5 + r * np.cos(2 * np.pi * k / n):.9f}, "
                    f"{0.5 + r * np.sin(2 * np.pi * k / n):.9f}]" for k in range(n))
    return f'[[obstacles]]\nshape = "polygon"\nvertices_m = [{pts}]\n'


def _policy(tmp: Path, name: str, edit: Callable[[dict], None], reseal: bool = True) -> str:
    tables = {n: np.zeros((9, 3), dtype="uint16") for n in ("avoid", "seek")}
    doc = json.loads(P.policy_bytes(P.Policy("cfql", tables, {"seed": 0})))
    edit(doc)
    if reseal:
        doc["sha256"] = P._checksum(doc)
    f = tmp / name
    f.write_text(json.dumps(doc))
    return str(f)


def cases(tmp: Path) -> list[tuple[str, list[str], dict]]:
    """(name, argv, run_measured options) of every case."""
    def arena(name: str, text: str) -> str:
        f = tmp / name
        f.write_text(text)
        return str(f)

    def check(name: str, text: str) -> list[str]:
        return ["arena", "check", arena(name, text)]

    dev = tmp / "full"
    if os.geteuid() == 0:
        os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
    link = tmp / "fd1.h"
    link.symlink_to("/dev/null")
    fifo = tmp / "fifo.toml"
    os.mkfifo(fifo)
    big = tmp / "big.json"
    with open(big, "wb") as f:
        f.truncate(3 << 30)
    good = _policy(tmp, "good.json", lambda d: None)
    huge_int = _policy(tmp, "huge.json",
                       lambda d: d["tables"]["avoid"]["values"].__setitem__(0, 10**400))
    nan_meta = _policy(tmp, "nan.json", lambda d: d["meta"].__setitem__("x", float("nan")))
    deep = tmp / "deep.json"
    deep.write_text(Path(good).read_text().replace('"meta": {', '"meta": {"x": ' + "[" * 100000
                                                   + "]" * 100000 + ", ", 1))
    ver = _policy(tmp, "vtrue.json", lambda d: d.__setitem__("version", True))
    dup = tmp / "dup.json"
    dup.write_text(Path(good).read_text().replace('"agent": "cfql"',
                                                  '"agent": "ql", "agent": "cfql"', 1))
    export = ["export", "--format", "c-header", "--policy"]
    nav = ["navigate", "--agent", "cfql", "--arena", REF, "--start", "0", "--seed", "0"]
    tiny_box = '[[obstacles]]\nshape = "box"\ncenter_m = [0.5, 0.5]\nsize_m = [1e-300, 0.1]\n'
    tiny_edge = ('[[obstacles]]\nshape = "polygon"\n'
                 "vertices_m = [[0.0, 0.0], [5e-324, 0.0], [0.05, 0.05], [0.0, 0.05]]\n")
    out = [
        ("1 export --out device node", [*export, good, "--out", str(dev)], {}),
        ("1 export --out symlink to /dev/null", [*export, good, "--out", str(link)], {}),
        ("2 arena 45 m x 45 m", check("a45.toml", arena_text(width=45, height=45)), {}),
        ("2 arena width 1e308", check("a308.toml", arena_text(width="1e308")), {}),
        ("2 arena 10 m x 10 m (accepted)",
         check("a10.toml", arena_text(width=10, height=10, light="[9.0, 9.0]")), {}),
        ("2 10 000 obstacles", check("o10k.toml", arena_text(obstacles=cylinders(10_000))), {}),
        ("2 100 000 obstacles", check("o100k.toml", arena_text(obstacles=cylinders(100_000))),
         {}),
        ("2 256 obstacles in 1 m", check("o256.toml", arena_text(obstacles=cylinders(256))),
         {}),
        ("2 240 obstacles in 1 m (accepted)",
         check("o240.toml", arena_text(obstacles=cylinders(240))), {}),
        ("2 20 000-vertex polygon", check("p20k.toml", arena_text(obstacles=_polygon(20_000))),
         {}),
        ("2 5 000-vertex polygon", check("p5k.toml", arena_text(obstacles=_polygon(5_000))), {}),
        ("2 arena check /dev/zero", ["arena", "check", "/dev/zero"], {}),
        ("2 arena check FIFO", ["arena", "check", str(fifo)], {}),
        ("3 box of size 1e-300", check("box.toml", arena_text(obstacles=tiny_box)), {}),
        ("3 subnormal polygon edge", check("edge.toml", arena_text(obstacles=tiny_edge)), {}),
        ("4 width 10**400", check("w400.toml", arena_text(width=str(10**400))), {}),
        ("4 goal radius 1e300", check("g300.toml", arena_text(goal="radius_m = 1e300")), {}),
        ("5 TOML nested 5000 deep",
         check("deep.toml", "x = " + "[" * 5000 + "]" * 5000 + "\n" + arena_text()), {}),
        ("5 policy nested 100 000 deep", [*export, str(deep), "--out", str(tmp / "p.h")], {}),
        ("6 policy value 10**400 (export)", [*export, huge_int, "--out", str(tmp / "p.h")], {}),
        ("6 policy value 10**400 (navigate)",
         [*nav, "--max-steps", "20", "--policy", huge_int, "--out", str(tmp / "n")], {}),
        ("7 3 GB sparse policy", [*export, str(big), "--out", str(tmp / "p.h")], {}),
        ("8 goal radius 1e154", check("g154.toml", arena_text(goal="radius_m = 1e154")), {}),
        ("9 NaN in policy meta",
         [*nav, "--max-steps", "20", "--policy", nan_meta, "--out", str(tmp / "n")], {}),
        ("12 navigate --max-steps 10**12",
         [*nav, "--max-steps", str(10**12), "--out", str(tmp / "n")], {}),
        ("12 reproduce --seeds 10000000", ["reproduce", "--seeds", "10000000"], {}),
        ("12 reproduce --jobs 1000", ["reproduce", "--jobs", "1000"], {}),
        ("13 learn, ulimit -f 1 KB",
         ["learn", "--behaviour", "avoid", "--agent", "ql", "--arena", REF, "--steps", "2000",
          "--seed", "0", "--out", str(tmp / "l")], {"fsize": 1024}),
        ("14 policy version true", [*export, ver, "--out", str(tmp / "p.h")], {}),
        ("14 policy duplicate key", [*export, str(dup), "--out", str(tmp / "p.h")], {}),
        ("14 --steps in Arabic-Indic digits",
         ["learn", "--behaviour", "avoid", "--agent", "ql", "--arena", REF, "--steps", "١٠",
          "--seed", "0", "--out", str(tmp / "l")], {}),
        ("14 arena name with a newline", check("nl.toml", arena_text(name='"a\\nb"')), {}),
        ("14 arena name of 2 MB", check("n2m.toml", arena_text(name='"' + "x" * 2_000_000 + '"')),
         {}),
    ]
    return out + round2_cases(tmp, arena)


def round2_cases(tmp: Path, arena: Callable[[str, str], str]) -> list[tuple[str, list[str], dict]]:
    """The cases of hardening round 2 (docs/reliability.md, section 7), one or more per class."""
    from cfql.fileio import out_lock, published_dir

    user = tmp / "r2-user"
    (user / "figures").mkdir(parents=True)
    (user / "figures" / "mine.png").write_text("a user's figure")
    (tmp / ".r2-nav.cfql-lock").symlink_to(tmp / "r2-victim")
    results = tmp / "r2-results"
    with out_lock(results), published_dir(results) as st:
        (st / "metrics.json").write_text("{}")
    corridor = arena("corridor.toml", arena_text(
        width=0.064, height=1.0, light="[0.032, 0.9]",
        starts="[[starts]]\nposition_m = [0.032, 0.1]\nheading_deg = 90\n"))
    key = arena("key.toml", '"\\u001b[2J' + "k" * 250_000 + '" = 1\n' + arena_text())
    digits40 = _policy(tmp, "d40.json", lambda d: d["meta"].__setitem__("x", 10**39))
    seek = _policy(tmp, "seek.json", lambda d: d["meta"].__setitem__("behaviour", "seek"))
    rep = ["reproduce", "--seeds", "1", "--learn-steps", "10", "--max-steps", "10", "--jobs", "1"]
    ev = ["--arena", REF, "--seed", "0", "--poses", "4", "--steps", "5", "--out", str(tmp / "e")]
    return [
        ("R2.1 reproduce, a user file in --out/figures/", [*rep, "--out", str(user)], {}),
        ("R2.1 navigate, symlink planted at the lock",
         ["navigate", "--agent", "ql", "--arena", REF, "--start", "0", "--seed", "0",
          "--max-steps", "5", "--out", str(tmp / "r2-nav")], {}),
        ("R2.2 reproduce --out a mount point", [*rep, "--out", "/dev/shm"], {}),
        ("R2.2 reproduce --out inside a results folder",
         [*rep, "--out", str(results / "again")], {}),
        ("R2.5 evaluate, no random pose fits",
         ["evaluate", "--baseline", "spin", *ev[:1], corridor, *ev[2:]], {}),
        ("R2.6 unknown key: ESC and 250 KB", ["arena", "check", key], {}),
        ("R2.6 policy integer of 40 digits", [*["export", "--format", "c-header", "--policy"],
                                              digits40, "--out", str(tmp / "p.h")], {}),
        ("R2.6 arena generate low 0.5 m (accepted)",
         ["arena", "generate", "--density", "low", "--size-m", "0.5", "--out",
          str(tmp / "g.toml")], {}),
        ("R2.8 evaluate a seek-learned policy", ["evaluate", "--policy", seek, *ev], {}),
        *cache_cases(tmp),
    ]


def cache_cases(tmp: Path) -> list[tuple[str, list[str], dict]]:
    """Round 2's cache cases (R2.9): the firmware cache spoiled before ``navigate --mcu`` (a
    first run fills a private cache, then its entry is spoiled), and a cache that is a file."""
    import shutil

    from cfql.mcu.pil import build_firmware

    nav = ["navigate", "--mcu", "atmega328p", "--arena", REF, "--start", "0", "--seed", "0",
           "--max-steps", "20"]
    out = []
    for name, spoil in (("foreign ELF (/bin/true)", "true"), ("FIFO", "fifo")):
        cache = tmp / f"r2-cache-{spoil}"
        old = os.environ.get("CFQL_CACHE_DIR")
        os.environ["CFQL_CACHE_DIR"] = str(cache)
        try:
            elf = build_firmware("atmega328p").elf
        finally:
            if old is None:
                del os.environ["CFQL_CACHE_DIR"]
            else:
                os.environ["CFQL_CACHE_DIR"] = old
        elf.unlink()
        if spoil == "true":
            shutil.copyfile("/bin/true", elf)
        else:
            os.mkfifo(elf)
        out.append((f"R2.9 navigate --mcu, {name} as the cached firmware (rebuilt)",
                    [*nav, "--out", str(tmp / f"r2-nav-{spoil}")],
                    {"env_extra": {"CFQL_CACHE_DIR": str(cache)}}))
    plain = tmp / "r2-cache-file"
    plain.write_text("a file where the cache should be")
    out.append(("R2.9 navigate --mcu, CFQL_CACHE_DIR a file",
                [*nav, "--out", str(tmp / "r2-nav-file")],
                {"env_extra": {"CFQL_CACHE_DIR": str(plain)}}))
    return out


def main() -> int:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        print("| case | exit | time s | peak MB | stderr |")
        print("|---|---:|---:|---:|---|")
        for name, argv, opts in cases(tmp):
            m = run_measured(*argv, cwd=tmp, timeout=60, **opts)
            line = (m.stderr.splitlines() or [m.stdout.strip()])[0].replace(d, "…")
            line = line if len(line) <= 140 else line[:137] + "..."
            print(f"| {name} | {m.returncode} | {m.seconds:.2f} | {m.rss_mb:.0f} | `{line}` |")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
