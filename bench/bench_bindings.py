#!/usr/bin/env python3
"""Per-call overhead of the learner bindings (cfql.learners over cfql._core).

For each learner it times, in nanoseconds per call (median of ``--repeats`` runs of ``--number``
calls each, ``time.perf_counter_ns``):

* ``py act+learn``: one step through the Python classes (argument checks + cffi call), the way
  an experiment drives a learner;
* ``cffi act+learn``: the same two C calls made directly on ``cfql._core.lib``;
* ``cffi empty``: a direct cffi call of a C function that does almost nothing
  (``cfql_cfql_position``), i.e. the floor of any call from Python.

So ``py - cffi`` is the cost of the Python layer, ``cffi - 2 x empty`` roughly the C work.
Inputs cycle through a fixed list of sensor pairs. Run::

    python3 bench/bench_bindings.py [--number 20000] [--repeats 7] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from collections.abc import Callable

from cfql import _core
from cfql.learners import CFQL, FQL, QL, CompactQL

lib = _core.lib
PAIRS = [(0, 0), (40, 0), (130, 250), (300, 90), (700, 700), (10, 500), (128, 129), (0, 1023)]


def _time(fn: Callable[[int], None], number: int, repeats: int) -> float:
    """Median ns per call of fn(i) over ``repeats`` runs of ``number`` calls."""
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        for i in range(number):
            fn(i)
        runs.append((time.perf_counter_ns() - t0) / number)
    return statistics.median(runs)


def measure(number: int, repeats: int) -> dict[str, dict[str, float]]:
    """ns per call for each learner: Python step, direct cffi step, empty cffi call."""
    n = len(PAIRS)
    out: dict[str, dict[str, float]] = {}
    ql, cql, fql, cfql = QL(), CompactQL(), FQL(), CFQL()

    def py_step(agent: object, reward: float | int) -> Callable[[int], None]:
        def step(i: int) -> None:
            a, b = PAIRS[i % n]
            agent.learn(reward, a, b)  # type: ignore[attr-defined]
            agent.act(a, b)  # type: ignore[attr-defined]

        return step

    def c_step(prefix: str, state: object, reward: float | int) -> Callable[[int], None]:
        learn = getattr(lib, f"cfql_{prefix}_learn")
        act = getattr(lib, f"cfql_{prefix}_act")

        def step(i: int) -> None:
            a, b = PAIRS[i % n]
            learn(state, reward, a, b)
            act(state, a, b)

        return step

    learners: dict[str, tuple[Callable[[int], None], Callable[[int], None]]] = {
        "ql": (py_step(ql, 1.0), c_step("ql", QL()._state, 1.0)),
        "compact_ql": (py_step(cql, 1), c_step("cql", CompactQL()._state, 1)),
        "fql": (py_step(fql, 1.0), c_step("fql", FQL()._state, 1.0)),
        "cfql": (py_step(cfql, 1), c_step("cfql", CFQL()._state, 1)),
    }
    empty = _time(lambda i: lib.cfql_cfql_position(i & 1023), number, repeats)
    for name, (py, c) in learners.items():
        out[name] = {
            "py_act_learn_ns": _time(py, number, repeats),
            "cffi_act_learn_ns": _time(c, number, repeats),
            "cffi_empty_call_ns": empty,
        }
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--number", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args(argv)
    res = measure(args.number, args.repeats)
    print(f"{platform.python_implementation()} {platform.python_version()}, "
          f"{platform.machine()}, ns per call (median of {args.repeats} x {args.number})")
    print(f"{'learner':<11} {'py act+learn':>13} {'cffi act+learn':>15} {'cffi empty':>11} "
          f"{'python layer':>13}")
    for name, r in res.items():
        layer = r["py_act_learn_ns"] - r["cffi_act_learn_ns"]
        print(f"{name:<11} {r['py_act_learn_ns']:>13.0f} {r['cffi_act_learn_ns']:>15.0f} "
              f"{r['cffi_empty_call_ns']:>11.0f} {layer:>13.0f}")
    if args.json:
        with open(args.json + ".tmp", "w", encoding="utf-8") as f:
            json.dump({"machine": platform.platform(), "ns_per_call": res}, f, indent=2)
        os.replace(args.json + ".tmp", args.json)


if __name__ == "__main__":
    main()
