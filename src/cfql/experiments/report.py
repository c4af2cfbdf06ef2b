"""``report.md`` and a self-contained ``report.html`` from the metrics and figures.

The report is a list of typed blocks (headings, paragraphs, tables, images) built by one
function per section and rendered twice: as Markdown with relative image links, and as HTML with
every image embedded as a base64 data URI, so the HTML file can be mailed or archived on its
own. It opens with "Does it learn?", the benchmark that can tell learning from a constant
policy; the paper's claims follow, each beside the baseline that puts it in context, and every
verdict is derived from the measured numbers, never typed in.
"""

from __future__ import annotations

import base64
import html
import itertools
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

from cfql.experiments.figures import AGENT_LABELS
from cfql.experiments.metrics import AVOID_AGENTS, NAV_AGENTS
from cfql.fileio import atomic_write_bytes


class Heading(NamedTuple):
    level: int
    text: str


class Para(NamedTuple):
    text: str


class Code(NamedTuple):
    text: str


class Table(NamedTuple):
    head: list[str]
    rows: list[list[str]]


class Image(NamedTuple):
    path: str
    caption: str


Block = Heading | Para | Code | Table | Image
LEARNERS_ORDER = ("ql", "fql", "cfql")


def _f(v: Any, nd: int = 1) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    return f"{v:.{nd}f}"


def _unit(v: float | None, nd: int, unit: str) -> str:
    return "n/a (no run reached)" if v is None else f"{v:.{nd}f} {unit}"


def _ci(s: dict[str, Any] | None, nd: int = 1) -> str:
    if not s or s.get("ci95") is None:
        return "n/a"
    return f"[{_f(s['ci95'][0], nd)}, {_f(s['ci95'][1], nd)}]"


def _pct(v: float) -> str:
    return f"{100 * v:.0f} %"


def _p(v: float | None) -> str:
    return "n/a" if v is None else (f"{v:.2g}" if v >= 0.001 else "< 0.001")


def _interval_word(n: int) -> str:
    """What an interval over ``n`` seeds is: with very few seeds, only a range."""
    return "95 % CI" if n >= 10 else f"range ({n} seeds, not a 95 % interval)"


# --------------------------------------------------------------------------- sections


def section_header(m: dict[str, Any]) -> list[Block]:
    cfg = m["config"]
    arena = Path(cfg["arena"]).stem
    return [
        Heading(1, "cfql reproduction of Wicaksono et al., Compact Fuzzy Q Learning"),
        Para(f"Arena `{arena}`, {cfg['seeds']} seeds per experiment, {cfg['learn_steps']} "
             f"learning iterations, navigation budget {cfg['nav_max_steps']} control steps of "
             f"32 ms{' (quick run)' if cfg['quick'] else ''}. Medians with 95 % bootstrap "
             "confidence intervals of the median (2000 resamples, fixed seed); success rates "
             "with Wilson 95 % intervals; with fewer than 10 seeds an interval is only a range "
             "and is labelled so. Single-run figures show the median-seed run, named in each "
             "caption."),
    ] + ([Para(f"**This is a quick run ({cfg['seeds']} seeds, shorter budgets): it is not the "
               "20-seed result.** A verdict drawn from fewer than 10 seeds reads \"cannot "
               "tell\"; run `cfql reproduce --seeds 20` for the study.")]
         if cfg["quick"] or cfg["seeds"] < MIN_VERDICT_SEEDS else [])


def _policy_label(key: str) -> str:
    """``fql`` -> FQL, ``fql-untrained`` -> FQL untrained, baselines by their labels."""
    base, _, rest = key.partition("-")
    return AGENT_LABELS.get(base, base) + (f" {rest}" if rest else "")


def _score_row(label: str, s: dict[str, Any]) -> list[str]:
    return [label, _f(s["summary"]["median"]), _ci(s["summary"]),
            _f(s["collisions"]["median"]), _f(s["coverage"]["median"])]


def section_learns(m: dict[str, Any]) -> list[Block]:
    """Does it learn? The benchmark, the curves, the tests, the learned search target."""
    b = m.get("benchmark")
    if not b:
        return []
    n = b["config"]["seeds"]
    word = _interval_word(n)
    sc, t, pr = b["scores"], b["tests"], b["paper_reward"]
    spin_paper = pr["spin"]
    out: list[Block] = [Heading(2, "Does it learn?")]
    out.append(Para(
        "The paper's obstacle-avoidance reward (+1 while both IR readings are far) is maximised "
        "by circling: a robot that turns on the spot in free space never meets an obstacle "
        "and never loses a point. From random poses of the benchmark's arenas the constant "
        f"turn `spin` scores a median {_f(spin_paper['paper_reward']['median'])} of 1000 on "
        f"that reward, {spin_paper['ceiling_runs']} of its {spin_paper['runs']} runs at the "
        f"ceiling and {spin_paper['no_obstacle_runs']} never meeting an obstacle; trained "
        f"learners reach the ceiling in {sum(pr[a]['ceiling_runs'] for a in LEARNERS_ORDER)} "
        f"of {sum(pr[a]['runs'] for a in LEARNERS_ORDER)} runs. So that reward cannot show "
        "learning, and we judge learning on a benchmark of our own."))
    out.append(Para(
        "**The benchmark.** The `progress` reward credits the body's forward travel in each "
        "control step (+1 for a full forward step, +1/2 for a pivot, 0 for a turn on the spot) "
        "and scores every refused move (a collision) -1, so no constant action maximises it. "
        f"Each learner trains {b['config']['train_steps']} steps in its own generated arena "
        "with nothing else driving (no escape reflex, no stuck watch), over the turn-on-the-spot "
        "actions of the paper's Fig. 8 (CFQL through its `spin` option). The frozen greedy "
        f"policy is then evaluated from {b['config']['poses']} random poses, "
        f"{b['config']['eval_steps']} steps each, in generated arenas it never saw; a score is "
        "the mean progress reward per 1000 steps over the poses, averaged over the "
        f"{len(b['target_arenas'])} medium and high density arenas. Baselines and untrained "
        "policies run from exactly the same poses, so every comparison is paired by seed."))
    rows = [_score_row(_policy_label(k), v) for k, v in sc.items()]
    out.append(Table(["policy", "median score", word, "median collisions",
                      "median cells visited"], rows))
    if "strongest" in b:
        out += _section_strongest(b)
    rows = []
    for a in LEARNERS_ORDER:
        for other, d in [("untrained", t["vs_untrained"][a])] + [
                (x, t["vs_baselines"][a][x]) for x in ("spin", "forward", "random",
                                                       "reactive", "braitenberg")]:
            rows.append([AGENT_LABELS[a], other, _f(d["mean_diff"]),
                         f"[{_f(d['ci95'][0])}, {_f(d['ci95'][1])}]", _f(d["d_z"], 2),
                         _p(d["p"]), "yes" if d["ci95"][0] > 0 else "**no**"])
    out.append(Heading(3, "Each learner against its untrained policy and the baselines"))
    out.append(Table(["learner", "against", "mean paired difference", word, "d_z",
                      "Wilcoxon p", "better (interval > 0)"], rows))
    out.append(Para(
        "Greedy ties go to the lowest action index in all three learners, so an untrained "
        "learner (a flat table) drives exactly like `spin`; their equal scores above confirm "
        "it. The hand-written reactive table is what a person would write for Table 1's 9 "
        "states; it is the bar a 9-state learner can be measured against."))
    out.append(Heading(3, "FQL, CFQL and QL against each other"))
    rows = []
    for key, d in t["learners"].items():
        x, y = key.split("_vs_")
        rows.append([f"{AGENT_LABELS[x]} - {AGENT_LABELS[y]}", _f(d["mean_diff"]),
                     f"[{_f(d['ci95'][0])}, {_f(d['ci95'][1])}]", _f(d["d_z"], 2),
                     _p(d["p"])])
    out.append(Table(["difference", "mean", word, "effect size d_z", "Wilcoxon p"], rows))
    r = t["cfql_vs_095_fql"]
    out.append(Para(
        f"The paper's claim re-tested where it can fail: CFQL / FQL = {_f(r['ratio'], 3)} "
        f"(paired bootstrap {word} {_f(r['ci95'][0], 3) if r['ci95'] else 'n/a'} .. "
        f"{_f(r['ci95'][1], 3) if r['ci95'] else 'n/a'}); one-sided Wilcoxon test of "
        f"CFQL - 0.95 FQL > 0: p = {_p(r['p'])}. Verdict: **{r['verdict']}** (shown = the "
        "whole interval at or above 0.95)."))
    out.append(Image("figures/bench_learning_curves.png", (
        f"Learning curves on the {len(b['validation_arenas'])} validation arenas "
        f"({b['config']['curve_poses']} poses each): the median of the seeds, and every seed "
        "as a thin line.")))
    out.append(Image("figures/bench_scores.png", "Every policy's score, one dot per seed."))
    out += _section_per_arena(b)
    out += _section_fig9(b, word)
    out += _section_seek(m, word)
    return out


def _verdict(d: dict[str, Any]) -> str:
    if d["superior"]:
        return "better"
    if d["equivalent"]:
        return "as good (equivalent)"
    return "as good (non-inferior)" if d["non_inferior"] else "**worse, or cannot tell**"


def _section_strongest(b: dict[str, Any]) -> list[Block]:
    """The learners against the strongest comparators (hierarchical intervals, TOST)."""
    st = b["strongest"]
    ref, margin = st["reference"], st["margin"]
    out: list[Block] = [Heading(3, "Against the strongest comparators")]
    out.append(Para(
        "A learner earns its place only against what a person would write. The comparators "
        "below are reflexes of a few lines, the one-hot fuzzy rule base (never trained) and, "
        "where the study runs them, the best constant command and the best of all 3^9 crisp "
        "tables found by exhaustive search on the training arenas. Learning curves and every "
        "choice of budget use the validation arenas; the scores here are on the "
        f"{len(b['target_arenas'])} test arenas, which no policy and no choice saw. Intervals "
        "are a hierarchical bootstrap over seeds and test arenas. \"As good\" is a TOST "
        f"non-inferiority test with a margin fixed before the run: 5 % of {ref}'s score "
        f"({_f(margin)}). Strongest comparator: `{st['strongest']}`; best reflex: "
        f"`{st['best_reflex']}`."))
    rows = [[f"`{c}`", _f(v["mean"]), f"[{_f(v['ci95'][0])}, {_f(v['ci95'][1])}]"]
            for c, v in sorted(st["comparators"].items(), key=lambda kv: -kv[1]["mean"])]
    out.append(Table(["comparator", "mean score", "95 % interval (seeds and arenas)"], rows))
    rows = []
    for a in LEARNERS_ORDER:
        r = st["learners"][a]
        share = r["share_ci95"]
        vs = r["vs_strongest"]
        rows.append([
            AGENT_LABELS[a], _f(r["mean"]),
            f"{_f(r['share_of_reference'], 3)} [{_f(share[0], 3)}, {_f(share[1], 3)}]"
            if share else "n/a",
            f"{_f(vs['mean_diff'])} [{_f(vs['ci90'][0])}, {_f(vs['ci90'][1])}]", _verdict(vs),
            _verdict(r["vs_best_reflex"]) if "vs_best_reflex" in r else "n/a",
            f"{r['failed_seeds']} of {r['seeds']}", f"{r['forgetting_seeds']} of {r['seeds']}"])
    out.append(Table(["learner", "mean score", f"share of {ref} (95 %)",
                      f"minus {st['strongest']} (90 %)", f"against {st['strongest']}",
                      "against the best reflex", "seeds below 80 %", "seeds that forgot"],
                     rows))
    rows = [[AGENT_LABELS[a], ", ".join(_f(v, 2) for v in st["learners"][a]["per_seed_share"])
             if st["learners"][a]["per_seed_share"] else "n/a",
             ", ".join(_f(v, 2) for v in st["learners"][a]["final_share_of_best_checkpoint"])]
            for a in LEARNERS_ORDER]
    out.append(Table(["learner", f"every seed's score / {ref}'s on that seed",
                      "every seed's final / best curve point"], rows))
    out.append(Para(_training_sentence(b["config"], st, ref)))
    return out


def _training_sentence(cfg: dict[str, Any], st: dict[str, Any], ref: str) -> str:
    """How the learners were trained, and what early stopping changed."""
    text = (f"The learners train with the `{cfg.get('schedule', 'constant')}` schedule "
            "(`cfql learn --schedule`; docs/learning-benchmark.md has the sensitivity table "
            "behind it).")
    if not cfg.get("stopping"):
        return text + " The final policy is the last table."
    parts = []
    for a in LEARNERS_ORDER:
        r = st["learners"][a]
        steps = ", ".join(str(x) for x in r["selected_steps"])
        parts.append(f"{AGENT_LABELS[a]} {_f(r['last_table_share_of_reference'], 3)} of "
                     f"{ref}, {r['last_table_failed_seeds']} of {r['seeds']} seeds below 80 % "
                     f"(checkpoints chosen: {steps})")
    return text + (" Each learner's final policy is its checkpoint with the best score on the "
                   "validation arenas (early stopping). Its last table, scored on the same test "
                   "arenas: " + "; ".join(parts) + ".")


def section_transfer(m: dict[str, Any]) -> list[Block]:
    """Does it transfer? The same runs in the kinematic kernel and in MuJoCo."""
    nav, bench = m.get("transfer_navigation"), (m.get("benchmark") or {}).get("transfer")
    if not nav and not bench:
        return []
    out: list[Block] = [Heading(2, "Does it transfer?"), Para(
        "A controller learned in simulation is meant to be flashed onto a robot, so every "
        "result must survive a second, independent engine. The same runs (same starts, seeds, "
        "controller and sensor models) are repeated in MuJoCo, whose rigid-body contacts are "
        "not the kinematic kernel's rule (docs/mujoco.md).")]
    if nav:
        rows = []
        for a in LEARNERS_ORDER:
            if a not in nav:
                continue
            c, j = m["agents"][a]["navigation"], nav[a]
            rows.append([AGENT_LABELS[a], _pct(c["success_rate"]), _pct(j["success_rate"]),
                         _f(c["steps"]["median"], 0), _f(j["steps"]["median"], 0),
                         _f(c["collisions"]["median"], 0), _f(j["collisions"]["median"], 0)])
        out.append(Heading(3, "Navigation in both engines"))
        out.append(Table(["learner", "success, cfql", "success, MuJoCo", "median steps, cfql",
                          "median steps, MuJoCo", "median collisions, cfql",
                          "median collisions, MuJoCo"], rows))
    if bench:
        rows = [[AGENT_LABELS[a], _f(r["ratio_median"], 3), _f(r["ratio_min"], 3),
                 ", ".join("n/a" if v is None else _f(v, 2) for v in r["ratio"])]
                for a, r in ((a, bench["learners"][a]) for a in LEARNERS_ORDER
                             if a in bench["learners"])]
        out.append(Heading(3, "Every learned obstacle-avoidance policy in both engines"))
        out.append(Para(
            f"Each trained policy's progress score from the same {bench['poses']} poses of "
            f"each of {', '.join(bench['arenas'])}, in MuJoCo over cfql (a ratio below 1 "
            "means the policy relied on what the kinematic kernel allows)."))
        out.append(Table(["learner", "median ratio", "lowest ratio", "every seed's ratio"],
                         rows))
    return out


def section_adapt(m: dict[str, Any]) -> list[Block]:
    """What learning is for: fixed policies and online learning on robot variants (the
    tables of ``cfql adapt``, :mod:`cfql.experiments.adapt`)."""
    from cfql.experiments import adapt as A

    doc = m.get("adapt")
    if not doc:
        return []
    cfg = doc["config"]
    command = "cfql adapt" + (" --quick" if cfg["quick"] else "") + f" --seeds {cfg['seeds']}"
    if tuple(cfg["variants"]) != A.VARIANTS:
        command += f" --variants {','.join(cfg['variants'])}"
    out: list[Block] = [Heading(2, "What learning is for"), Para(
        "A fixed rule is only as good as its designer's assumptions about the robot. Each row "
        "is a robot variant (docs/robots.md): a motor wired backwards, swapped cables, other "
        "sensor angles or gains, a dead sensor, a weak motor, a bigger body. "
        + A.intro(doc, command))]
    out.append(Table(*A.share_table(doc)))
    out.append(Image("figures/adapt.png", "Every policy's fraction of each variant's ceiling "
                     "(test arenas)."))
    out.append(Para(A.steps_caption(doc)))
    out.append(Table(*A.steps_table(doc)))
    out.append(Para("Targets: " + "; ".join(A.target_lines(doc)) + "."))
    out.append(Para(A.SURVIVE_CAPTION + " " + "; ".join(
        f"{v}: {', '.join(keep) or 'none'}" for v, keep in A.survivors(doc)) + "."))
    return out


def _section_per_arena(b: dict[str, Any]) -> list[Block]:
    names = b["suite"]
    shown = [k for k in ("ql", "fql", "cfql", "spin", "random", "reactive") if k in b["per_arena"]]
    rows = [[n] + [_f(b["per_arena"][k][n]["progress"], 0) for k in shown] for n in names]
    return [Heading(3, "Per arena"),
            Para("Median over seeds of the mean progress reward per 1000 steps, in every arena "
                 "of the suite (generated arenas `gen-<density>-<seed>`, then the shipped ones)."),
            Table(["arena"] + [AGENT_LABELS.get(k, k) for k in shown], rows)]


def _section_fig9(b: dict[str, Any], word: str) -> list[Block]:
    f9 = b.get("fig9")
    if not f9:
        return []
    rows = [[_policy_label(k), _f(v["summary"]["median"]), _ci(v["summary"])]
            for k, v in f9["scores"].items()]
    better = [a for a in LEARNERS_ORDER if f9["vs_untrained"][a]["ci95"][0] > 0]
    return [
        Heading(3, "With the robots' own Fig. 9 pivots"),
        Para("The same protocol over the actions the robots drive with, Fig. 9's forward "
             "pivots (0, v), (v, v), (v, 0). A pivot cannot turn without moving forward, so a "
             "robot touching an obstacle has no move that is not refused until it has turned "
             "away, about 40 steps; with the learners' discount of 7/8 that escape is invisible "
             "to them, and a constant pivot already earns +1/2 per step. Learners above their "
             "untrained policy (interval > 0): "
             + (", ".join(AGENT_LABELS[a] for a in better) if better else "none") + "."),
        Table(["policy", "median score", word], rows)]


def _section_seek(m: dict[str, Any], word: str) -> list[Block]:
    s = m.get("seek_learned")
    if not s:
        return []
    c = s["config"]
    rows = [[k, _pct(v["overall"]["rate"]),
             f"[{_pct(v['overall']['ci95'][0])}, {_pct(v['overall']['ci95'][1])}]",
             _pct(v["summary"]["median"])] for k, v in s["policies"].items()]
    tests = [[k.replace("_", " "), _f(d["mean_diff"], 2),
              f"[{_f(d['ci95'][0], 2)}, {_f(d['ci95'][1], 2)}]", _p(d["p"])]
             for k, d in s["tests"].items()]
    return [
        Heading(3, "Search target, learned"),
        Para("From the arena's starts the light is hidden behind a wall, and with the "
             "hand-written phototactic prior off a QL learner never finds it (its reward is a "
             "flat -2). Here the QL robot's seek behaviour starts 0.2-0.45 m from the light "
             f"with the light in view, on `{c['arena']}`. It trains {c['episodes']} episodes of "
             f"{c['episode_steps']} steps with the prior off (exploration "
             f"{c['train_epsilon']}), then its frozen greedy policy drives from "
             f"{c['test_poses']} test poses per seed ({c['eval_steps']} steps); success = both "
             "light readings above 300. Every policy starts from the same poses."),
        Table(["policy", "success (all runs)", "Wilson 95 % CI", "median per seed"], rows),
        Table(["paired comparison (per-seed success rate)", "mean difference", word,
               "Wilcoxon p"], tests),
        *_seek_fix(s),
        Image("figures/fig13_ql_seek_rewards.png", "Paper Fig. 13, light in view."),
        Image("figures/fig14_ql_seek_accumulated.png", "Paper Fig. 14, light in view."),
    ]


def _seek_fix(s: dict[str, Any]) -> list[Block]:
    """What ``learned-shaped`` is, and both settings' verdicts (older studies lack it)."""
    c, t = s["config"], s["target"]
    if "learned-shaped" not in s["policies"]:
        return []
    paper = s.get("target_paper_setting", {})
    return [Para(
        "Why `learned` fails: far from the light the paper's reward is -2 at every step and "
        "every q value starts at that reward's fixed point, so the table keeps no direction. "
        f"`learned-shaped` is the bare QL learner (nothing hand-written driving) trained on "
        f"the same kind of starts with our `{c['shaped_reward']}` reward (the paper's reward "
        f"plus the rise of the summed light readings / 10 at each step), "
        f"{c.get('shaped_episodes', c['episodes'])} episodes, step size "
        f"{c['shaped_alpha']}, discount {c['shaped_gamma']}, exploration "
        f"{c['shaped_epsilon']}; its frozen table drives like `learned`. `prior` is the "
        "one-line phototaxis table. Target, prior off: learned-shaped reaches the light "
        f"{_pct(t['detail']['learned_shaped'])} of the runs against the table's "
        f"{_pct(t['detail']['one_line_table'])} (difference {_f(100 * t['value'], 1)} points, "
        "threshold -5, share >= 90 %): " + ("**met**" if t["met"] else "**not met**")
        + ("; paired interval within the margin too" if t["detail"]["non_inferior"] else
           "; the paired interval reaches below the margin")
        + ". The paper's setting (learned above random): "
        + ("met" if paper.get("met") else "not met") + ".")]


# ----------------------------------------------------------------- the paper's claims, as data


def _acc(m: dict[str, Any], a: str) -> float | None:
    s = m["agents"].get(a, {}).get("avoid")
    return s["accumulated_paper_scale"]["median"] if s else None


def _nav(m: dict[str, Any], a: str, k: str) -> float | None:
    s = m["agents"].get(a, {}).get("navigation", {}).get(k)
    if isinstance(s, dict):
        return s["median"]
    return s


def _spin_context(m: dict[str, Any]) -> str:
    spin = _acc(m, "spin")
    return (f"a constant pivot (spin) scores {_f(spin)} in the same runs" if spin is not None
            else "no constant-pivot baseline was run")


def _uninformative(passes: bool, spin_passes: bool,
                   why: str = "spin passes it too") -> str:
    """The verdict of a claim on the paper's reward: a constant pivot passing it voids it."""
    if spin_passes:
        return f"uninformative: {why}" + (" (ours passes)" if passes else " (ours fails)")
    return "agree" if passes else "disagree"


def _claim_fql_600(m: dict[str, Any]) -> tuple[str, str]:
    fql, spin = _acc(m, "fql"), _acc(m, "spin")
    return (f"FQL median {_f(fql)}; {_spin_context(m)}",
            _uninformative(fql is not None and fql > 600, spin is not None and spin > 600))


def _claim_ql_below(m: dict[str, Any]) -> tuple[str, str]:
    ql, fql, spin = _acc(m, "ql"), _acc(m, "fql"), _acc(m, "spin")
    known = ql is not None and fql is not None
    return (f"QL median {_f(ql)}; {_spin_context(m)}",
            _uninformative(known and ql < fql, spin is not None and known and spin >= fql,
                           "a constant pivot scores above FQL, so orderings on this reward "
                           "do not rank learning"))


def _claim_cfql_near_fql(m: dict[str, Any]) -> tuple[str, str]:
    cfql, fql, spin = _acc(m, "cfql"), _acc(m, "fql"), _acc(m, "spin")
    known = cfql is not None and bool(fql)
    share = _f(100 * cfql / fql) if known else "n/a"
    return (f"CFQL median {_f(cfql)} = {share} % of FQL; {_spin_context(m)}",
            _uninformative(known and 0.8 * fql <= cfql,
                           spin is not None and known and spin >= 0.8 * fql))


_RATIO_VERDICT = {"shown": "agree (CFQL >= 0.95 FQL, interval)",
                  "point estimate only": "cannot tell: the point estimate is above 0.95, the "
                                         "interval straddles it",
                  "missed": "disagree", "undefined": "undefined (FQL's score not positive)"}


def _claim_cfql_benchmark(m: dict[str, Any]) -> tuple[str, str] | None:
    bench = m.get("benchmark")
    if not bench:
        return None
    r, sc = bench["tests"]["cfql_vs_095_fql"], bench["scores"]
    return (f"progress score CFQL {_f(sc['cfql']['summary']['median'])}, FQL "
            f"{_f(sc['fql']['summary']['median'])}, spin {_f(sc['spin']['summary']['median'])}, "
            f"reactive table {_f(sc['reactive']['summary']['median'])}; CFQL / FQL "
            f"{_f(r['ratio'], 3)}", _RATIO_VERDICT[r["verdict"]])


def _nav_ci(m: dict[str, Any], a: str, k: str) -> list[float] | None:
    s = m["agents"].get(a, {}).get("navigation", {}).get(k)
    return s.get("ci95") if isinstance(s, dict) else None


def _ordering(m: dict[str, Any], key: str, nd: int, unit: str) -> tuple[str, str]:
    order = ("fql", "cfql", "ql")
    vals = {a: _nav(m, a, key) for a in order}
    brait = _nav(m, "braitenberg", key)
    known = all(v is not None for v in vals.values())
    ours = (", ".join(f"{AGENT_LABELS[a]} {_unit(v, nd, unit)}" for a, v in vals.items())
            + f"; Braitenberg (no learning) {_unit(brait, nd, unit)}")
    cis = [_nav_ci(m, a, key) for a in order]
    if known and all(cis):
        # Neighbours in the claimed order whose intervals of the median overlap are not ranked.
        if any(a[1] >= b[0] and b[1] >= a[0] for a, b in itertools.pairwise(cis)):
            return ours, "cannot tell: the medians' 95 % intervals overlap"
    return ours, "agree" if known and vals["fql"] <= vals["cfql"] <= vals["ql"] else "disagree"


def _claim_mission(m: dict[str, Any]) -> tuple[str, str]:
    sr = {a: m["agents"][a]["navigation"]["success_rate"] for a in LEARNERS_ORDER}
    b_sr = _nav(m, "braitenberg", "success_rate")
    low = min(sr.values())
    verdict = "agree" if low >= 0.95 else ("partly" if low >= 0.5 else "disagree")
    if b_sr is not None and b_sr >= 0.95:
        verdict += " (a hand-written vehicle does too)"
    return (", ".join(f"{AGENT_LABELS[a]} {_pct(v)}" for a, v in sr.items())
            + (f"; Braitenberg {_pct(b_sr)}" if b_sr is not None else "")
            + "; the search target's phototactic prior and the escape reflex are hand-written",
            verdict)


class Claim(NamedTuple):
    """One claim of the paper and how our measurements judge it: ``(ours, verdict)``."""

    paper: str
    judge: Callable[[dict[str, Any]], tuple[str, str] | None]


#: Every claim of the paper, in the order of the paper.
CLAIMS: tuple[Claim, ...] = (
    Claim("FQL collects more than 600 accumulated OA reward in 1000 iterations", _claim_fql_600),
    Claim("QL collects only about 200 in 1000 iterations, less than FQL", _claim_ql_below),
    Claim("CFQL collects a little less than FQL (paper's reward)", _claim_cfql_near_fql),
    Claim("CFQL learns obstacle avoidance nearly as well as FQL (re-tested on the benchmark)",
          _claim_cfql_benchmark),
    Claim("FQL gives the shortest paths, CFQL next, QL last",
          lambda m: _ordering(m, "path_length_m_reached", 2, "m")),
    Claim("FQL gives the smoothest paths, CFQL next, QL last",
          lambda m: _ordering(m, "turning_rad_reached", 1, "rad")),
    Claim("Every learner accomplishes the mission (reaches the light) from 3 starts",
          _claim_mission),
)


#: Fewer seeds than this give no verdict on a claim ("cannot tell").
MIN_VERDICT_SEEDS = 10


def _status(verdict: str) -> str:
    """A claim's status from its verdict: reproduced, not reproduced, or cannot tell."""
    if verdict.startswith("agree"):
        return "reproduced"
    return "not reproduced" if verdict.startswith("disagree") else "cannot tell"


def _claim_rows(m: dict[str, Any]) -> list[list[str]]:
    """``[paper, ours, verdict, status]`` per claim; with fewer than
    :data:`MIN_VERDICT_SEEDS` seeds every informative verdict becomes "cannot tell"."""
    seeds = m["config"]["seeds"]
    rows = []
    for claim in CLAIMS:
        judged = claim.judge(m)
        if judged is None:
            continue
        ours, verdict = judged
        if seeds < MIN_VERDICT_SEEDS and not verdict.startswith(("uninformative",
                                                                  "cannot tell")):
            verdict = f"cannot tell: {seeds} seeds (fewer than {MIN_VERDICT_SEEDS}); the " \
                      f"point estimates say {verdict}"
        rows.append([claim.paper, ours, verdict, _status(verdict)])
    return rows


def section_claims(m: dict[str, Any]) -> list[Block]:
    """What was reproduced: every claim of the paper, its status and the reason."""
    rows = _claim_rows(m)
    count = {k: sum(r[3] == k for r in rows) for k in ("reproduced", "not reproduced",
                                                        "cannot tell")}
    return [
        Heading(2, "What was reproduced"),
        Para(f"Of the paper's {len(rows)} claims: {count['reproduced']} reproduced, "
             f"{count['not reproduced']} not reproduced, {count['cannot tell']} cannot tell. "
             "Each row gives our measurement with the baseline that says what its number "
             "means and the reason for its status. A verdict that a constant policy would also "
             "pass is uninformative (cannot tell), never reproduced; so is one from fewer than "
             f"{MIN_VERDICT_SEEDS} seeds or from intervals that straddle the claim."),
        Table(["the paper claims", "status", "ours, with its baseline", "reason"],
              [[r[0], f"**{r[3]}**", r[1], r[2]] for r in rows]),
    ]


def section_targets(m: dict[str, Any]) -> list[Block]:
    seeds = m["config"]["seeds"]
    few = seeds < MIN_VERDICT_SEEDS
    rows = []
    for t in m["targets"]:
        thr = f"{t['op']} {_f(t['threshold'], 3)}" if "op" in t else "see text"
        name = t["name"].replace("95 %", f"{seeds}-seed range, not 95 %") if few else t["name"]
        rows.append([name, _f(t["value"], 3), thr, "yes" if t["met"] else "**no**"])
    missed = [t["name"] for t in m["targets"] if not t["met"]]
    out: list[Block] = [
        Heading(2, "Targets"), Table(["target", "value", "threshold", "met"], rows),
        Para(f"{len(rows) - len(missed)} of {len(rows)} targets met."
             + (" Missed: " + "; ".join(missed) + "." if missed else ""))]
    if few:
        out.append(Para(f"With {seeds} seeds an interval is only the range of a few values: "
                        "these rows say what this run measured, not whether a target is met."))
    return out


def section_avoid(m: dict[str, Any]) -> list[Block]:
    ag, cfg = m["agents"], m["config"]
    rows = []
    for a in AVOID_AGENTS:
        s = ag.get(a, {}).get("avoid")
        if not s:
            continue
        acc = s["accumulated_paper_scale"]
        rows.append([AGENT_LABELS[a], _f(acc["median"]), _f(acc["mean"]), _ci(acc),
                     _f(s["collisions"]["median"]), f"{s.get('ceiling_runs', 'n/a')} / "
                     f"{s.get('runs', 'n/a')}", _f(s.get("no_obstacle_runs"))])
    return [
        Heading(2, f"The paper's obstacle-avoidance experiment ({cfg['learn_steps']} "
                   "iterations)"),
        Table(["agent", "median acc. reward", "mean", _interval_word(cfg["seeds"]) +
               " (median)", "median collisions", "runs at the ceiling",
               "runs never meeting an obstacle"], rows),
        Para("The paper's reward, exactly as the paper defines it, on the QL/FQL scale (+1 both "
             "IR <= 100, 0 one, -1 none); CFQL learns on its own non-negative scale (2/1/0) and "
             "is converted. The robots learn in their avoid mode, whose escape reflex pivots a "
             "pinned robot out. Baselines: spin (a constant pivot), forward, the reactive table "
             "(all three over the robots' Fig. 9 actions), the Braitenberg avoider and the "
             "random policy (the QL robot's three actions drawn uniformly). The constant pivot "
             "reaches the ceiling: this experiment shows what a reward is collected, not that "
             "anything was learned; see \"Does it learn?\"."),
    ]


def section_seek_paper(m: dict[str, Any]) -> list[Block]:
    seek = m["agents"]["ql"].get("seek")
    if not seek:
        return []
    acc = seek["accumulated_paper_scale"]
    return [Heading(2, "Search-target learning in the paper's setting (QL, prior on)"),
            Table(["agent", "median acc. reward", "mean", _interval_word(m["config"]["seeds"])
                   + " (median)"], [["QL", _f(acc["median"]), _f(acc["mean"]), _ci(acc)]]),
            Para("From the arena's starts, with the hand-written phototactic prior on; what "
                 "learning adds over that prior is measured under \"Search target, "
                 "learned\".")]


def section_navigation(m: dict[str, Any]) -> list[Block]:
    ag = m["agents"]
    rows = []
    for a in NAV_AGENTS:
        n = ag[a]["navigation"]
        ratio, ci = n["path_length_ratio"], n["success_rate_ci95"]
        rows.append([AGENT_LABELS[a], f"{_pct(n['success_rate'])} [{_pct(ci[0])}, "
                     f"{_pct(ci[1])}]", _pct(n["all_starts_success_rate"]),
                     _f(n["steps"]["median"], 0), _f(n["path_length_m"]["median"], 2),
                     f"{_f(ratio['median'], 2)} {_ci(ratio, 2)}" if ratio else "n/a",
                     f"{_f(n['turning_rad']['median'], 1)} {_ci(n['turning_rad'])}",
                     _f(n["collisions"]["median"], 0)])
    per = []
    for a in NAV_AGENTS:
        for k, ps in ag[a]["navigation"]["per_start"].items():
            ci = ps["success_rate_ci95"]
            per.append([AGENT_LABELS[a], k.replace("start", "start "),
                        f"{_pct(ps['success_rate'])} [{_pct(ci[0])}, {_pct(ci[1])}]",
                        _f(ps["path_length_m_median"], 2), _f(ps["turning_rad_median"], 1)])
    return [
        Heading(2, "Navigation (3 starts x all seeds)"),
        Table(["agent", "success [95 % CI]", "seeds with all 3 starts", "median steps",
               "median path (m)", "path / shortest (reached)", "median turning (rad)",
               "median collisions"], rows),
        Para("The full subsumption controller, learning online; its search target has the "
             "hand-written phototactic prior and its avoid layer the escape reflex, so these "
             "runs measure the controller, not learning alone (the Braitenberg vehicle learns "
             "nothing). Steps, path length and turning are over all runs (a failed run counts "
             "its whole budget); the ratio to the shortest path is over runs that reached the "
             "target. A run reaches the target when the stop behaviour is active with the "
             "robot's centre within the goal radius of the light. A collision is a control step "
             "whose move the simulator refused."),
        Heading(3, "Navigation per start"),
        Table(["agent", "start", "success [95 % CI]", "median path (m)",
               "median turning (rad)"], per),
        Heading(3, "Shortest collision-free paths (robot radius from SimParams)"),
        Table(["start", "length (m)"], [[k.replace("start", "start "), _f(v["length_m"], 3)]
                                        for k, v in sorted(m["optimum"].items())]),
    ]


_FOOTPRINT_COLS = ("state_bytes", "ram_bytes", "flash_bytes", "cycles_per_step_median",
                   "cycles_per_step_max", "us_per_step_median", "fits")


def section_footprint(m: dict[str, Any]) -> list[Block]:
    fp = m.get("footprint")
    if not fp:
        return []
    rows = []
    for mcu, builds in sorted(fp.items()):
        if not isinstance(builds, dict):
            continue
        for build, d in sorted(builds.items()):
            if isinstance(d, dict) and any(c in d for c in _FOOTPRINT_COLS):
                rows.append([mcu, build, *(_f(d.get(c), 1) for c in _FOOTPRINT_COLS)])
    out: list[Block] = [Heading(2, "Footprint on the MCU"), Para(
        "These figures are **not measured in this run**: they are read from the committed "
        "`bench/results/mcu.json`, measured on simavr's models by `python3 bench/run_bench.py "
        "--mcu-only` (cycles are independent of the host; `bench/check_mcu.py` re-measures "
        "them and fails on any change).")]
    if rows:
        out.append(Table(["MCU", "build", "state (B)", "RAM (B)", "flash (B)",
                          "median cycles/step", "max cycles/step", "median us/step", "fits"],
                         rows))
    else:
        out.append(Code(_json_block(fp)))
    return out


def section_figures(captions: dict[str, str], replays: dict[str, str]) -> list[Block]:
    out: list[Block] = [Heading(2, "Figures")]
    out += [Image(f"figures/{name}.png", cap) for name, cap in captions.items()
            if not name.startswith("bench_") and not name.startswith(("fig13", "fig14"))]
    out.append(Heading(2, "Replays"))
    out += [Image(f"figures/{name}", cap) for name, cap in replays.items()]
    return out


def section_run(timing: dict[str, Any]) -> list[Block]:
    return [Heading(2, "Run"), Code(timing["command"]),
            Para(f"Wall time {timing['wall_time_s']} s for {timing['tasks']} tasks (executor "
                 f"{timing['executor']}, jobs {timing['jobs']}). The wall time is the only "
                 "figure that differs between runs; it is kept out of metrics.json.")]


def _toc(blocks: list[Block]) -> list[Block]:
    heads = [b.text for b in blocks if isinstance(b, Heading) and b.level == 2]
    return [Heading(2, "Contents"), Para(" · ".join(heads))]


def build_blocks(
    m: dict[str, Any], captions: dict[str, str], replays: dict[str, str], timing: dict[str, Any]
) -> list[Block]:
    """The report's content, independent of the output format, one section after another."""
    sections: list[Callable[[], list[Block]]] = [
        lambda: section_claims(m), lambda: section_learns(m), lambda: section_targets(m),
        lambda: section_avoid(m), lambda: section_seek_paper(m),
        lambda: section_navigation(m), lambda: section_transfer(m), lambda: section_adapt(m),
        lambda: section_footprint(m),
        lambda: section_figures(captions, replays), lambda: section_run(timing),
    ]
    body = [blk for make in sections for blk in make()]
    return section_header(m) + _toc(body) + body


def _json_block(obj: Any) -> str:
    import json

    return json.dumps(obj, indent=1, sort_keys=True)


def _anchor(text: str) -> str:
    return "".join(c if c.isalnum() else "-" for c in text.lower()).strip("-")


def to_markdown(blocks: list[Block]) -> str:
    """Render blocks as GitHub-flavoured Markdown."""
    out = []
    for blk in blocks:
        if isinstance(blk, Heading):
            out.append("#" * blk.level + " " + blk.text)
        elif isinstance(blk, Para):
            out.append(blk.text)
        elif isinstance(blk, Code):
            out.append("```\n" + blk.text + "\n```")
        elif isinstance(blk, Table):
            lines = ["| " + " | ".join(blk.head) + " |", "|" + "---|" * len(blk.head)]
            lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in blk.rows]
            out.append("\n".join(lines))
        elif isinstance(blk, Image):
            out.append(f"![{blk.caption}]({blk.path})\n\n*{blk.caption}*")
    return "\n\n".join(out) + "\n"


def _inline(text: str) -> str:
    t = html.escape(text)
    while "**" in t:
        t = t.replace("**", "<b>", 1).replace("**", "</b>", 1)
    parts = t.split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))


def to_html(blocks: list[Block], root: Path) -> str:
    """Render blocks as one HTML page with every image inlined as a data URI."""
    out = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>cfql reproduction</title>",
        "<style>body{font-family:sans-serif;max-width:60em;margin:auto;padding:1em}"
        "table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px}"
        "img{max-width:100%}figure{margin:1em 0}figcaption{font-style:italic}</style>",
        "</head><body>",
    ]
    for blk in blocks:
        if isinstance(blk, Heading):
            out.append(f"<h{blk.level} id='{_anchor(blk.text)}'>{_inline(blk.text)}"
                       f"</h{blk.level}>")
        elif isinstance(blk, Para):
            out.append(f"<p>{_inline(blk.text)}</p>")
        elif isinstance(blk, Code):
            out.append(f"<pre>{html.escape(blk.text)}</pre>")
        elif isinstance(blk, Table):
            rows = "".join("<th>" + _inline(h) + "</th>" for h in blk.head)
            body = "".join(
                "<tr>" + "".join(f"<td>{_inline(str(c))}</td>" for c in r) + "</tr>"
                for r in blk.rows
            )
            out.append(f"<table><tr>{rows}</tr>{body}</table>")
        elif isinstance(blk, Image):
            path = root / blk.path
            mime = "image/gif" if path.suffix == ".gif" else "image/png"
            data = base64.b64encode(path.read_bytes()).decode()
            out.append(
                f"<figure><img src='data:{mime};base64,{data}' alt='{html.escape(blk.caption)}'>"
                f"<figcaption>{_inline(blk.caption)}</figcaption></figure>"
            )
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def write_report(
    stage: Path,
    metrics: dict[str, Any],
    captions: dict[str, str],
    replays: dict[str, str],
    timing: dict[str, Any],
) -> None:
    """Write ``report.md`` and ``report.html`` into ``stage`` (figures must already be there)."""
    blocks = build_blocks(metrics, captions, replays, timing)
    atomic_write_bytes(stage / "report.md", to_markdown(blocks).encode())
    atomic_write_bytes(stage / "report.html", to_html(blocks, stage).encode())
