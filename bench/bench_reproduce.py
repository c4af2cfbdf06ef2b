#!/usr/bin/env python3
"""Wall and CPU time of ``cfql reproduce --quick`` and of the full study, on this machine.

    python3 bench/bench_reproduce.py [--full] [--jobs 2] [--out DIR]

Runs each command once in a fresh output folder (a run is deterministic, so one run is the
figure; the spread comes from the machine's load, which is printed beside it: on a shared
machine the CPU seconds are the figure to compare, the wall time the one the targets name).
Writes ``bench/results/reproduce_time.json``. Targets: ``--quick`` <= 180 s and the full study
<= 15 min on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results" / "reproduce_time.json"
TARGETS_S = {"quick": 180.0, "full": 900.0}


def _run(name: str, args: list[str], out: Path) -> dict:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    load0 = os.getloadavg()[0]
    t0 = time.monotonic()
    subprocess.run([sys.executable, "-m", "cfql", "reproduce", *args, "--out", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    row = {"command": "cfql reproduce " + " ".join(args), "wall_s": round(wall, 1),
           "cpu_s": round(cpu, 1), "load_average_before": round(load0, 2),
           "load_average_after": round(os.getloadavg()[0], 2), "target_s": TARGETS_S[name],
           "met": wall <= TARGETS_S[name]}
    print(f"{name:5s} wall {row['wall_s']:7.1f} s  cpu {row['cpu_s']:7.1f} s  load "
          f"{row['load_average_before']} -> {row['load_average_after']}  target "
          f"<= {TARGETS_S[name]:.0f} s: {'met' if row['met'] else 'MISSED'}")
    return row


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="also time the full study (minutes)")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        rows["quick"] = _run("quick", ["--quick", "--jobs", str(args.jobs)], Path(tmp) / "q")
        if args.full:
            rows["full"] = _run("full", ["--jobs", str(args.jobs)], Path(tmp) / "f")
    doc = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or
                       platform.machine(), "python": platform.python_version()}, "runs": rows}
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    print(f"-> {RESULTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
