"""CFQL vs FQL: how often the integer learner picks the same greedy action as the float one.

Two protocols, default parameters of each learner, ``STEPS`` control steps per seed in the
scripted world (tests/core/scripted_world.py), the learner driving every step
(obstacle-avoidance mode), rewards on each learner's own scale (FQL -1/0/+1, CFQL 0/1/2):

* replay (the same training stream): FQL drives and learns online; CFQL learns from exactly the
  same experience, i.e. the same inputs x, the same per-rule choices k_i (``act_choice``), the
  same rewards (+1) and next inputs. Only the arithmetic differs, so this isolates the integer
  design;
* online: each learner drives its own run from the same start pose and seed; the
  trajectories differ because the actions (Fig. 8 vs Fig. 9) and exploration draws do.

Then both greedy policies are evaluated on a grid of inputs (ir0, ir1) in 0..1023, step 16.

Greedy action classes (two definitions, both reported):
  * turning direction of the greedy global action A = (left, right): the turn
    t = (right - left) / span, span = 2 v for FQL (its actions are (-v, v) .. (v, -v)) and v
    for CFQL ((0, v) .. (v, 0)); class left if t > 1/3, right if t < -1/3, else forward;
  * dominant rule: the greedy action of the rule with the largest firing strength.
The share is given over the whole grid and over the trained part (grid points whose dominant
rule was updated by both learners), since untrained rules agree trivially (all ties -> left).

Run::

    python3 tests/core/agreement.py [--seeds 10] [--steps 3000]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fql_oracle import avoid_reward  # noqa: E402
from scripted_world import random_start  # noqa: E402

from cfql.learners import CFQL, FQL  # noqa: E402

GRID = np.arange(0, 1024, 16)
STEPS = 3000


@dataclass
class Agreement:
    """Shares (0..1) of grid inputs where the two greedy classes agree, and run figures."""

    turn_all: float
    turn_trained: float
    rule_all: float
    rule_trained: float
    trained_points: int
    fql_accumulated: float
    cfql_accumulated: float


def train(agent: FQL | CFQL, seed: int, steps: int) -> float:
    """One online run; returns the accumulated reward on the QL/FQL scale (-1/0/+1)."""
    world = random_start(np.random.default_rng(seed))
    total = 0.0
    for _ in range(steps):
        ir0, ir1 = world.sense()
        r = avoid_reward(ir0, ir1)
        total += r
        agent.learn(float(r) if isinstance(agent, FQL) else r + 1, ir0, ir1)
        world.step(*agent.act(ir0, ir1))
    return total


def train_replay(fql: FQL, cfql: CFQL, seed: int, steps: int) -> float:
    """FQL drives; CFQL learns from the same (x, k_i, r, x') stream. Returns FQL's total."""
    world = random_start(np.random.default_rng(seed))
    total = 0.0
    for _ in range(steps):
        ir0, ir1 = world.sense()
        r = avoid_reward(ir0, ir1)
        total += r
        fql.learn(float(r), ir0, ir1)
        cfql.learn(r + 1, ir0, ir1)
        wheels = fql.act(ir0, ir1)
        cfql.act_choice(ir0, ir1, fql.last_choice)
        world.step(*wheels)
    return total


def _turn_class(left: int, right: int, span: float) -> int:
    t = (right - left) / span
    return 0 if t > 1 / 3 else (2 if t < -1 / 3 else 1)


def _dominant_rule(phi: np.ndarray) -> int:
    return int(np.argmax(phi))


def compare(fql: FQL, cfql: CFQL, fql_q0: np.ndarray, cfql_q0: np.ndarray) -> np.ndarray:
    """Per grid point: [turn classes agree, rule classes agree, trained] as a (N, 3) array."""
    v_fql = float(abs(fql.params["actions"][0][0]))
    # Fig. 9 actions turn by v at most, Fig. 8 ones (spin) by 2 v.
    v_cfql = float(cfql.params["speed"]) * (2.0 if cfql.params["spin"] else 1.0)
    qf, qc = fql.q, cfql.q
    out = []
    for a in GRID:
        for b in GRID:
            ia, ib = int(a), int(b)
            turn_f = _turn_class(*fql.greedy(ia, ib), 2.0 * v_fql)
            turn_c = _turn_class(*cfql.greedy(ia, ib), v_cfql)
            rule = _dominant_rule(fql.firing(ia, ib))
            trained = bool(np.any(qf[rule] != fql_q0[rule]) and np.any(qc[rule] != cfql_q0[rule]))
            same_rule = int(np.argmax(qf[rule])) == int(np.argmax(qc[rule]))
            out.append((turn_f == turn_c, same_rule, trained))
    return np.array(out, dtype=bool)


def measure(seeds: int = 10, steps: int = STEPS, spin: int = 0, replay: bool = False) -> Agreement:
    """Trains both learners for each seed and pools the grid comparisons.

    ``spin`` selects CFQL's output actions: 0 the paper's Fig. 9, 1 Fig. 8 (cfql/cfql.h);
    ``replay`` selects the protocol (see the module docstring).
    """
    rows = []
    acc_f, acc_c = [], []
    for seed in range(seeds):
        fql = FQL(seed=np.random.default_rng(1000 + seed))
        cfql = CFQL(seed=np.random.default_rng(1000 + seed), spin=spin)
        q0f, q0c = fql.q, cfql.q
        if replay:
            acc_f.append(train_replay(fql, cfql, seed, steps))
            acc_c.append(float("nan"))
        else:
            acc_f.append(train(fql, seed, steps))
            acc_c.append(train(cfql, seed, steps))
        rows.append(compare(fql, cfql, q0f, q0c))
    m = np.concatenate(rows)
    tr = m[:, 2]
    return Agreement(
        turn_all=float(m[:, 0].mean()),
        turn_trained=float(m[tr, 0].mean()) if tr.any() else float("nan"),
        rule_all=float(m[:, 1].mean()),
        rule_trained=float(m[tr, 1].mean()) if tr.any() else float("nan"),
        trained_points=int(tr.sum()),
        fql_accumulated=float(np.median(acc_f)),
        cfql_accumulated=float(np.median(acc_c)),
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--steps", type=int, default=STEPS)
    args = ap.parse_args(argv)
    n = args.seeds * GRID.size**2
    print(f"CFQL vs FQL greedy agreement, {args.seeds} seeds x {args.steps} steps, "
          f"{GRID.size}x{GRID.size} grid of (ir0, ir1) in 0..1023:")
    runs = (
        (True, 0, "replay, the same training stream (FQL's experience)"),
        (False, 0, "online, CFQL with Fig. 9 actions (paper)"),
        (False, 1, "online, CFQL with spin=1 (Fig. 8 output)"),
    )
    for replay, spin, label in runs:
        r = measure(args.seeds, args.steps, spin, replay)
        print(f"{label}:")
        print(f"  turning direction: {100 * r.turn_all:.1f} % of {n} grid points, "
              f"{100 * r.turn_trained:.1f} % of the {r.trained_points} trained ones")
        print(f"  dominant rule:     {100 * r.rule_all:.1f} % of {n} grid points, "
              f"{100 * r.rule_trained:.1f} % of the {r.trained_points} trained ones")
        if not replay:
            print(f"  median accumulated reward (QL/FQL scale): FQL {r.fql_accumulated:.0f}, "
                  f"CFQL {r.cfql_accumulated:.0f}")

if __name__ == "__main__":
    main()
