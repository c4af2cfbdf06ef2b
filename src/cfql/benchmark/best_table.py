"""The best deterministic table and the best constant command, found by exhaustive search.

A learner that beats the study's baselines may still be far from what a fixed policy of its own
kind can do. Two searches answer "how good can it get":

- **Tables.** Every deterministic table over Table 1's 9 states (each IR reading far / medium /
  near at the QL robot's thresholds, :func:`~cfql.benchmark.policies.table1_state`) with one of
  the action set's 3 actions per state: ``3**9 = 19683`` tables. Table ``k``'s action in state
  ``s`` is the base-3 digit ``s`` of ``k`` (:func:`all_tables`, :func:`table_index`), so a QL
  greedy policy is one of them and its training score reads as an exact percentile.
- **Constants.** A coarse grid of constant wheel commands ``(left, right)`` over the speed range
  (:func:`constant_grid`, steps of 20 units from ``-SPEED_LIMIT`` to ``SPEED_LIMIT``).

Every candidate drives as its own robot of one batched :class:`~cfql.sim.World` per training
arena (``candidates x poses`` robots, one kernel call per control step for all of them), from the
same ``poses`` random collision-free start poses, ``steps`` control steps, scored by the
progress reward (:mod:`cfql.rewards`, QL/FQL scale). A candidate's **training score** is its
mean over arenas and poses of the progress reward summed over the ``steps`` steps.

The search runs in rounds (:class:`Round`, successive halving): round 0 scores every candidate
from a few poses, each later round re-scores the best ``keep`` of the round before from more,
fresh poses. The best is the last round's highest score (ties to the lowest index). Round 0's
scores of all candidates are the distribution a learner's score is read against
(:func:`percentile`). The best is judged on held-out arenas (:func:`heldout_scores`, the study's
target arenas and evaluation seeds) that it never saw.

Randomness: the start poses and the simulator noise of round ``r`` on training arena ``j`` come
from ``SeedSequence([seed, r]).spawn(n_arenas)[j].spawn(2)``, so the search is a pure function
of (candidates, arenas, SimParams, rounds, seed, action set, the compiled kernel).

Cache: a search's result is stored as canonical JSON under
``$CFQL_CACHE_DIR/best-table/<key>.json`` (default ``~/.cache/cfql``, :func:`cache_root`),
``key`` being the SHA-256 of everything that determines it
(:func:`search_key`), written atomically. A file is used only when it parses, names the same
key, its payload matches its recorded SHA-256 and its best entry is the argmax of its scores;
anything else (a truncated or edited file) is recomputed and replaced.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cfql import rules
from cfql.benchmark import suite
from cfql.benchmark.evaluate import random_poses
from cfql.benchmark.policies import (
    BatchPolicy,
    TablePolicy,
    WheelsPolicy,
    ql_thresholds,
    table1_state,
)
from cfql.rewards import action_pairs, forward_step_m, progress_level

#: Bump when a change here changes what a search returns (it is part of the cache key).
CODE_VERSION = 1
#: Table 1's states and the tables over them.
N_STATES = 9
N_TABLES = 3**N_STATES
#: Step of the constant-command grid, speed units.
CONSTANT_STEP = 20


@dataclass(frozen=True)
class Round:
    """One round of a search: ``poses`` start poses per arena, ``steps`` steps each, for the
    ``keep`` best candidates of the previous round (``keep = 0``: every candidate, round 0)."""

    keep: int
    poses: int
    steps: int


#: The default searches (``cfql evaluate --baseline best-table / best-constant``) run on the
#: training arenas of the study's seed indices 0 .. SEARCH_ARENAS - 1.
SEARCH_ARENAS = 20
SEARCH_SEED = 0
#: Tables: all 19683 from 1 pose per arena (300 steps), the best 1000 from 2 more (500 steps),
#: the best 100 of those from 16 more (500 steps): 320 poses decide among the finalists.
TABLE_ROUNDS = (Round(0, 1, 300), Round(1000, 2, 500), Round(100, 16, 500))
#: Constants: the 121 commands from 16 poses per arena, 500 steps, in one round.
CONSTANT_ROUNDS = (Round(0, 16, 500),)
#: Kinds of search and the comparator each one gives.
KINDS = {"table": "best-table", "constant": "best-constant"}
#: Subfolder of the cache root.
CACHE_SUBDIR = "best-table"


def all_tables() -> np.ndarray:
    """``(3**9, 9)`` int8: row ``k`` is table ``k``, its state-``s`` action the digit ``s``."""
    k = np.arange(N_TABLES, dtype=np.int64)[:, None]
    return ((k // 3 ** np.arange(N_STATES)) % 3).astype(np.int8)


def table_index(table: Sequence[int] | np.ndarray) -> int:
    """The index ``k`` of a table of 9 action indices (inverse of :func:`all_tables`)."""
    t = np.asarray(table, dtype=np.int64)
    if t.shape != (N_STATES,) or np.any((t < 0) | (t > 2)):
        raise ValueError(f"table must be 9 action indices in 0..2 (got {table!r})")
    return int(np.dot(t, 3 ** np.arange(N_STATES)))


def constant_grid() -> np.ndarray:
    """``(m, 2)`` int16 constant commands: every pair of a ``CONSTANT_STEP`` grid over
    ``-SPEED_LIMIT .. SPEED_LIMIT`` speed units (11 x 11 = 121 at the defaults)."""
    g = np.arange(-rules.SPEED_LIMIT, rules.SPEED_LIMIT + 1, CONSTANT_STEP)
    return np.array([(a, b) for a in g for b in g], dtype=np.int16)


def training_arenas(n: int = SEARCH_ARENAS) -> list[str]:
    """The study's training arenas of seed indices ``0 .. n - 1`` (never in its suite)."""
    return [suite.train_name(i) for i in range(n)]


WheelsOf = Callable[[np.ndarray, np.ndarray], np.ndarray]


def _wheels_of(kind: str, candidates: np.ndarray, actions: str) -> WheelsOf:
    """``f(robot's candidate row offsets, sensors) -> (n, 2) wheels`` of a candidate set."""
    if kind == "constant":
        return lambda cand, sensors: candidates[cand]
    pairs, flat = action_pairs(actions), candidates.astype(np.int64).ravel()
    return lambda cand, sensors: pairs[flat[cand * N_STATES + table1_state(sensors)]]


def candidate_scores(arenas: Sequence[Any], n_candidates: int, wheels_of: WheelsOf, poses: int,
                     steps: int, seed: int | Sequence[int], params: Any = None,
                     threads: int = 1, starts: Sequence[np.ndarray] | None = None,
                     robot: Any = None) -> np.ndarray:
    """Training score of each of ``n_candidates`` batched policies, ``(n_candidates,)`` float64.

    Args:
        arenas: Loaded arenas; each gets one World of ``n_candidates * poses`` robots, robot
            ``c * poses + p`` being candidate ``c`` from start pose ``p``.
        n_candidates: Number of candidates, >= 1.
        wheels_of: ``f(candidate index of each robot (n,), sensors (n, 4)) -> (n, 2)`` integer
            wheel commands, speed units.
        poses: Random start poses per arena, >= 1 (the same for every candidate).
        steps: Control steps from each pose, >= 1.
        seed: Entropy of the poses and the noise (see the module's docstring).
        params: Simulator parameters (default :class:`~cfql.sim.SimParams`).
        threads: Kernel threads (results are identical for any value).
        starts: Collision-free ``(poses, 3)`` start poses per arena instead of random ones.
        robot: The robot variant the candidates drive (:mod:`cfql.sim.robot`; None: nominal).

    Returns:
        Each candidate's progress reward summed over ``steps``, averaged over arenas and poses.
    """
    from cfql.sim import SimParams
    from cfql.sim.engines import make_world

    if n_candidates < 1 or poses < 1 or steps < 1 or not arenas:
        raise ValueError(f"need candidates, poses, steps >= 1 and an arena (got {n_candidates}, "
                         f"{poses}, {steps}, {len(arenas)} arenas)")
    params = params or SimParams()
    cand = np.repeat(np.arange(n_candidates, dtype=np.int64), poses)
    total = np.zeros(n_candidates, dtype=np.float64)
    streams = np.random.SeedSequence(seed).spawn(len(arenas))
    for j, (arena, stream) in enumerate(zip(arenas, streams, strict=True)):
        pose_seq, sim_seq = stream.spawn(2)
        world = make_world("cfql", arena, len(cand), params, np.random.default_rng(sim_seq),
                           threads, robot=robot)
        start = (random_poses(world, poses, np.random.default_rng(pose_seq)) if starts is None
                 else np.asarray(starts[j], dtype=np.float64).reshape(poses, 3))
        # The poses are collision-free (random_poses checked each once): place them without
        # World.reset's per-robot check, which would dominate a short search.
        world.place(np.arange(len(cand)), np.tile(start, (n_candidates, 1)))
        levels = np.zeros(len(cand), dtype=np.int64)
        step_m, pose, sensors = forward_step_m(world.params), world.poses, world.sense()
        for _ in range(steps):
            wheels = np.ascontiguousarray(wheels_of(cand, sensors), dtype=np.int16)
            collided, sensors = world.step_sense(wheels)
            after = world.poses
            levels += progress_level(pose, after, collided, step_m)
            pose = after
        per_robot = levels / 2.0 - steps  # Sum of level / 2 - 1 over the steps.
        total += per_robot.reshape(n_candidates, poses).mean(axis=1)
    return total / len(arenas)


def _kernel_digest() -> str:
    """SHA-256 of the compiled simulator kernel's code and data (a kernel built otherwise may
    move every robot): :func:`loaded_sections_digest` of its file."""
    from cfql.sim import _kernel

    return loaded_sections_digest(Path(_kernel.__file__).read_bytes())


def loaded_sections_digest(binary: bytes) -> str:
    """SHA-256 of the bytes a shared library runs on: the name and contents of each section of a
    host ELF file (one :func:`cfql.mcu.cache.elf_problem` accepts) that is loaded and stored in
    the file (machine code, constants, initial data), in file order. Anything else is hashed
    whole.

    Two builds of the same sources with the same compiler and flags differ in their build ID and
    debug information (the build folder, for one), never in these sections; a search cached by
    one build stays valid for the other.
    """
    from cfql.mcu.cache import SHF_ALLOC, SHT_PROGBITS, elf_problem, elf_sections

    if elf_problem(binary, 0, len(binary)) is not None:
        return hashlib.sha256(binary).hexdigest()
    digest = hashlib.sha256()
    for name, kind, flags, _addr, offset, size in sorted(elf_sections(binary),
                                                          key=lambda s: s[4]):
        if kind == SHT_PROGBITS and flags & SHF_ALLOC:
            body = binary[offset:offset + size]
            digest.update(name.encode("latin-1") + b"\0" + len(body).to_bytes(8, "little"))
            digest.update(body)
    return digest.hexdigest()


def _arena_text(arena: Any) -> str:
    """Everything the simulator sees of an arena (its source path left out)."""
    return repr(dataclasses.replace(arena, path=None))


def search_key(kind: str, candidates: np.ndarray, arenas: Sequence[Any],
               rounds: Sequence[Round], seed: int, actions: str, params: Any,
               robot: Any = None) -> str:
    """SHA-256 (hex) of everything that determines a search's result (a robot variant's
    description included; the nominal robot adds nothing, so its keys are what they were)."""
    from cfql.sim.robot import load_robot
    doc = {
        "code_version": CODE_VERSION, "kind": kind, "reward": "progress",
        "candidates": hashlib.sha256(np.ascontiguousarray(candidates).tobytes()).hexdigest(),
        "candidates_shape": list(candidates.shape), "candidates_dtype": str(candidates.dtype),
        "arenas": [_arena_text(a) for a in arenas], "params": repr(params),
        "rounds": [dataclasses.astuple(r) for r in rounds], "seed": int(seed),
        "actions": action_pairs(actions).tolist(), "thresholds": list(ql_thresholds()),
        "kernel": _kernel_digest(),
    }
    variant = load_robot(robot)
    if not variant.is_nominal:
        doc["robot"] = repr(dataclasses.replace(variant, name="variant"))
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _quantiles(scores: np.ndarray) -> dict[str, float]:
    qs = (0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 1.0)
    return {f"p{round(100 * q)}": float(np.quantile(scores, q)) for q in qs}


def _survivors(indices: np.ndarray, scores: np.ndarray, keep: int) -> np.ndarray:
    """The ``keep`` best of ``indices`` by ``scores`` (ties to the lower index), in index order."""
    order = np.lexsort((indices, -np.asarray(scores, dtype=np.float64)))
    return np.sort(np.asarray(indices, dtype=np.int64)[order[:keep]])


def _check_rounds(rounds: Sequence[Round], n: int) -> None:
    if not rounds or rounds[0].keep != 0:
        raise ValueError("the first round must score every candidate (keep = 0)")
    for r in rounds:
        if r.poses < 1 or r.steps < 1:
            raise ValueError(f"a round needs poses and steps >= 1 (got {r})")
    for r in rounds[1:]:
        if not 1 <= r.keep <= n:
            raise ValueError(f"a later round keeps 1..{n} candidates (got {r.keep})")


def search(kind: str, arenas: Sequence[Any], rounds: Sequence[Round], seed: int,
           actions: str = "fig8", params: Any = None, candidates: np.ndarray | None = None,
           threads: int = 1, robot: Any = None) -> dict[str, Any]:
    """Score every candidate on ``arenas``, re-score the best in later rounds, pick the best
    (no cache).

    Round ``r`` runs its candidates from fresh poses and noise (entropy ``[seed, r]``); round 0
    scores every candidate, round ``r > 0`` the ``keep`` best of round ``r - 1``. The best is
    the last round's highest score (ties to the lowest index). More poses for fewer candidates
    spends the budget where the choice is made, so a choice among near-equal tables is not
    decided by the noise of a few poses.

    Args:
        kind: ``"table"`` (rows of 9 action indices) or ``"constant"`` (rows of 2 wheels).
        arenas: Loaded training arenas.
        rounds: The rounds (:class:`Round`); the first has ``keep = 0``.
        seed: Seed of every round's poses and noise.
        actions: Action set of the tables (``"fig8"`` or ``"fig9"``).
        params, threads, robot: As in :func:`candidate_scores`.
        candidates: The candidate rows (default: :func:`all_tables` or :func:`constant_grid`).

    Returns:
        ``{kind, n_candidates, scores (round 0's training score of every candidate), rounds
        (later rounds: candidates, scores), best_index, best (its row), best_score (its last
        round's score), quantiles (of round 0's scores), candidates (given or constant rows),
        setting}``, all JSON-ready.
    """
    cands = _candidates(kind, candidates)
    _check_rounds(rounds, len(cands))
    idx = np.arange(len(cands), dtype=np.int64)
    later: list[dict[str, Any]] = []
    scores = np.zeros(0)
    for r, rd in enumerate(rounds):
        if r:
            idx = _survivors(idx, scores, rd.keep)
        scores = candidate_scores(arenas, len(idx), _wheels_of(kind, cands[idx], actions),
                                  rd.poses, rd.steps, [seed, r], params, threads,
                                  robot=robot)
        if r == 0:
            first = scores
        else:
            later.append({"candidates": idx.tolist(), "scores": scores.tolist()})
    k = int(np.argmax(scores))  # The first maximum: the lowest index among ties.
    best = int(idx[k])
    return {
        "kind": kind, "n_candidates": int(len(cands)), "scores": first.tolist(),
        "rounds": later, "best_index": best, "best": cands[best].tolist(),
        "best_score": float(scores[k]), "quantiles": _quantiles(first),
        "candidates": cands.tolist() if kind == "constant" or candidates is not None else None,
        "setting": {"arenas": [a.name for a in arenas], "seed": int(seed), "actions": actions,
                    "rounds": [dataclasses.asdict(r) for r in rounds], "reward": "progress"},
    }


def _consistent(result: dict[str, Any]) -> bool:
    """Whether a stored result's rounds and best follow from its own scores."""
    idx = np.arange(result["n_candidates"], dtype=np.int64)
    scores = np.asarray(result["scores"], dtype=np.float64)
    if scores.shape != idx.shape:
        return False
    for stored, spec in zip(result["rounds"], result["setting"]["rounds"][1:], strict=True):
        idx = _survivors(idx, scores, spec["keep"])
        scores = np.asarray(stored["scores"], dtype=np.float64)
        if stored["candidates"] != idx.tolist() or scores.shape != idx.shape:
            return False
    k = int(np.argmax(scores))
    return result["best_index"] == int(idx[k]) and result["best_score"] == float(scores[k])


def _candidates(kind: str, candidates: np.ndarray | None) -> np.ndarray:
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)} (got {kind!r})")
    if candidates is None:
        return all_tables() if kind == "table" else constant_grid()
    c = np.asarray(candidates)
    width = N_STATES if kind == "table" else 2
    if c.ndim != 2 or c.shape[1] != width or len(c) < 1 or c.dtype.kind not in "iu":
        raise ValueError(f"{kind} candidates must be an integer (m, {width}) array "
                         f"(got shape {c.shape}, dtype {c.dtype})")
    if kind == "table" and np.any((c < 0) | (c > 2)):
        raise ValueError("table candidates must hold action indices in 0..2")
    return c.astype(np.int8 if kind == "table" else np.int16)


def cache_root() -> Path:
    """``$CFQL_CACHE_DIR``, else ``$XDG_CACHE_HOME/cfql``, else ``~/.cache/cfql`` (the
    package's one cache rule, :func:`cfql.mcu.cache.cache_root`, as for the firmware builds)."""
    from cfql.mcu.cache import cache_root as root

    return root()


def cache_path(key: str, cache_dir: str | Path | None = None) -> Path:
    """The cache file of a search key (under ``cache_dir``, default :func:`cache_root`)."""
    return Path(cache_root() if cache_dir is None else cache_dir) / CACHE_SUBDIR / f"{key}.json"


def _payload_digest(result: dict[str, Any]) -> str:
    from cfql.fileio import dumps_json

    return hashlib.sha256(dumps_json(result)).hexdigest()


#: Largest cached search result read, bytes (a full table search's entry is about 230 KB).
MAX_CACHE_BYTES = 64 << 20


def _load_valid(path: Path, key: str) -> dict[str, Any] | None:
    """The cached result at ``path`` when it is whole and consistent, else None.

    Read with the caches' one reader (:func:`cfql.mcu.cache.read_regular`): a FIFO, a
    directory, a symlink or an oversized file in its place is never read, only recomputed."""
    from cfql.mcu.cache import read_regular

    try:
        doc = json.loads(read_regular(path, MAX_CACHE_BYTES))
        result = doc["result"]
        ok = (doc["key"] == key == result["key"]
              and doc["payload_sha256"] == _payload_digest(result) and _consistent(result))
    except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError):
        return None  # Unreadable, truncated or not the layout written: recompute.
    return result if ok else None


def cached_search(kind: str, arenas: Sequence[Any], rounds: Sequence[Round], seed: int,
                  actions: str = "fig8", params: Any = None,
                  candidates: np.ndarray | None = None, threads: int = 1,
                  cache_dir: str | Path | None = None, robot: Any = None) -> dict[str, Any]:
    """:func:`search` plus ``key``, loaded from the cache when a valid entry exists, else run
    and stored.

    A hit returns the same data, hence the same bytes (:func:`cfql.fileio.dumps_json`), as
    the run that stored it. A cache that cannot be written is skipped: the search's result is
    returned all the same.
    """
    from cfql.errors import InputError
    from cfql.fileio import atomic_write_bytes, dumps_json
    from cfql.sim import SimParams

    params = params or SimParams()
    cands = _candidates(kind, candidates)
    key = search_key(kind, cands, arenas, rounds, seed, actions, params, robot)
    path = cache_path(key, cache_dir)
    hit = _load_valid(path, key)
    if hit is not None:
        return hit
    result = {**search(kind, arenas, rounds, seed, actions, params, candidates, threads, robot),
              "key": key}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(path, dumps_json({"key": key, "payload_sha256":
                                             _payload_digest(result), "result": result}))
    except (OSError, InputError):
        pass  # A cache is an optimisation; an unwritable one must not stop the run.
    return result


def default_search(kind: str, actions: str = "fig8", threads: int = 1,
                   cache_dir: str | Path | None = None) -> dict[str, Any]:
    """The benchmark's search of ``kind`` (``"table"`` or ``"constant"``) on its training
    arenas (:data:`TABLE_ROUNDS` / :data:`CONSTANT_ROUNDS`, cached)."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)} (got {kind!r})")
    arenas = [suite.arena(n) for n in training_arenas()]
    rounds = TABLE_ROUNDS if kind == "table" else CONSTANT_ROUNDS
    return cached_search(kind, arenas, rounds, SEARCH_SEED, actions, threads=threads,
                         cache_dir=cache_dir)


def policy_of(result: dict[str, Any], actions: str = "fig8") -> BatchPolicy:
    """The best candidate of a search result as a policy (``best-table`` / ``best-constant``)."""
    if result["kind"] == "table":
        return TablePolicy(KINDS["table"], np.asarray(result["best"]), actions)
    return WheelsPolicy(KINDS["constant"], tuple(result["best"]))


def comparator(name: str, actions: str = "fig8") -> BatchPolicy:
    """``best-table`` or ``best-constant`` of the default search (run or loaded)."""
    kind = {v: k for k, v in KINDS.items()}.get(name)
    if kind is None:
        raise ValueError(f"comparator must be one of {', '.join(KINDS.values())} (got {name!r})")
    result = default_search(kind, actions)
    policy = policy_of(result, actions)
    policy.provenance = {"search_key": result["key"], "best": result["best"],  # type: ignore[attr-defined]
                         "training_score": result["best_score"],
                         "search": result["setting"]}
    return policy


def percentile(result: dict[str, Any], score: float) -> float:
    """Percent of the search's candidates whose training score is below ``score`` (ties count
    half), for a score measured in the same setting (:func:`policy_score`)."""
    s = np.asarray(result["scores"], dtype=np.float64)
    return float(100.0 * (np.sum(s < score) + 0.5 * np.sum(s == score)) / s.size)


def policy_score(policy: BatchPolicy, arenas: Sequence[Any], first: Round, seed: int,
                 params: Any = None) -> float:
    """A policy's training score in round 0 of a search: the same arenas, start poses and steps
    (its own noise draws), e.g. a learner's greedy policy, for :func:`percentile`."""
    rng = np.random.default_rng([seed, 0, 1])  # A random policy's own stream.
    return float(candidate_scores(arenas, 1, lambda cand, sensors: policy.act(sensors, rng),
                                  first.poses, first.steps, [seed, 0], params)[0])


def heldout_scores(policy: BatchPolicy, seeds: int = 20, poses: int | None = None,
                   steps: int | None = None, quick: bool = False) -> np.ndarray:
    """The study's score of ``policy`` per seed index (``(seeds,)``): the mean over the target
    arenas of its mean progress over ``poses`` poses of ``steps`` steps (default: the study's
    :class:`~cfql.benchmark.study.BenchConfig`), on the study's evaluation poses and noise of
    each seed index (:func:`cfql.benchmark.study.eval_arenas`)."""
    from cfql.benchmark.study import BenchConfig, eval_arenas

    cfg = BenchConfig()
    poses = cfg.poses if poses is None else poses
    steps = cfg.eval_steps if steps is None else steps

    names = suite.target_names(quick)
    out = []
    for i in range(seeds):
        ev = eval_arenas(policy, names, poses, steps, i)
        out.append(float(np.mean([ev[n]["progress"] for n in names])))
    return np.array(out)
