"""Gymnasium throughput, measured side by side in one run.

* Vector env: env-steps/s of ``gymnasium.make_vec("cfql/ObstacleAvoidance-v0", N)`` (the
  registered ``vector_entry_point``, one kernel call per step for all N robots) against
  ``SyncVectorEnv`` over N single envs (``vectorization_mode="sync"``), same actions.
* Single env: ``step()`` calls per second of ``gymnasium.make("cfql/ObstacleAvoidance-v0")``
  against ``gymnasium.make("CartPole-v1")`` (both with their registered wrappers).
* Rendering: ``rgb_array`` frames per second of the single env.

Each figure is the median of ``--repeats`` timed runs, printed with its spread (min..max).
Random actions are drawn before timing, so only ``step()`` is timed.

Usage::

    python bench/bench_envs.py [--num-envs 1024] [--vector-steps 300] [--sync-steps 20]
                               [--single-steps 20000] [--frames 60] [--repeats 5] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import cfql.envs  # noqa: E402, F401  (registers the environments)

ENV_ID = "cfql/ObstacleAvoidance-v0"


def _spread(rates: list[float]) -> dict[str, float]:
    return {"median": statistics.median(rates), "min": min(rates), "max": max(rates),
            "repeats": len(rates)}


def vector_rate(mode: str, n: int, steps: int, repeats: int) -> dict[str, float]:
    """Env-steps/s of ``make_vec(ENV_ID, n, mode)`` over ``steps`` vector steps per repeat."""
    envs = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode=mode)
    envs.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 3, size=(steps, n))
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for a in actions:
            envs.step(a)
        rates.append(n * steps / (time.perf_counter() - t0))
    envs.close()
    return _spread(rates)


def single_rate(env_id: str, steps: int, repeats: int) -> dict[str, float]:
    """``step()`` calls/s of ``gym.make(env_id)``, resetting when an episode ends."""
    env = gym.make(env_id)
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 2, size=steps).tolist()
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        rates.append(steps / (time.perf_counter() - t0))
    return _spread(rates)


def frame_rate(frames: int, repeats: int) -> dict[str, float]:
    """``rgb_array`` frames/s of the single env while it moves (one step + one render)."""
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(frames):
            env.step(i % 3)
            env.render()
        rates.append(frames / (time.perf_counter() - t0))
    return _spread(rates)


def machine() -> str:
    """CPU model and core count, for the record of where figures come from."""
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f
                       if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--vector-steps", type=int, default=300)
    ap.add_argument("--sync-steps", type=int, default=20)
    ap.add_argument("--single-steps", type=int, default=20000)
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    n, r = args.num_envs, args.repeats
    res: dict[str, Any] = {"machine": machine(), "command": " ".join(sys.argv),
                           "num_envs": n}
    res["vector_env_steps_per_s"] = vec = vector_rate("vector_entry_point", n,
                                                      args.vector_steps, r)
    res["sync_env_steps_per_s"] = sync = vector_rate("sync", n, args.sync_steps, r)
    res["vector_over_sync"] = vec["median"] / sync["median"]
    res["single_steps_per_s"] = one = single_rate(ENV_ID, args.single_steps, r)
    res["cartpole_steps_per_s"] = cart = single_rate("CartPole-v1", args.single_steps, r)
    res["single_over_cartpole"] = one["median"] / cart["median"]
    res["rgb_array_fps"] = fps = frame_rate(args.frames, r)

    def line(name: str, d: dict[str, float], unit: str) -> str:
        return (f"{name:34s} {d['median']:12,.0f} {unit}  (min {d['min']:,.0f}, "
                f"max {d['max']:,.0f}, {d['repeats']} repeats)")

    print(f"machine: {res['machine']}")
    print(line(f"vector env, {n} envs", vec, "env-steps/s"))
    print(line(f"SyncVectorEnv, {n} envs", sync, "env-steps/s"))
    print(f"{'vector / sync':34s} {res['vector_over_sync']:12.1f} x")
    print(line("single env step()", one, "steps/s"))
    print(line("CartPole-v1 step()", cart, "steps/s"))
    print(f"{'single env / CartPole-v1':34s} {res['single_over_cartpole']:12.2f} x")
    print(line("rgb_array step()+render()", fps, "frames/s"))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(res, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
