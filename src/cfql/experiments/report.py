"""``report.md`` and a self-contained ``report.html`` from the metrics and figures.

The report is built as a list of blocks (headings, paragraphs, tables, images) rendered twice:
as Markdown with relative image links, and as HTML with every image embedded as a base64 data
URI, so the HTML file can be mailed or archived on its own. The paper's claims stand beside our
measurements, and the agreement statements are derived from the measured numbers, never typed in.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Any

from cfql.experiments.figures import AGENT_LABELS
from cfql.experiments.metrics import AVOID_AGENTS, NAV_AGENTS
from cfql.fileio import atomic_write_bytes

Block = tuple[Any, ...]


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
    if not s:
        return "n/a"
    return f"[{_f(s['ci95'][0], nd)}, {_f(s['ci95'][1], nd)}]"


def _pct(v: float) -> str:
    return f"{100 * v:.0f} %"


def _claims(m: dict[str, Any]) -> list[list[str]]:
    ag = m["agents"]

    def acc(a: str) -> float:
        return ag[a]["avoid"]["accumulated_paper_scale"]["median"]

    def nav(a: str, k: str) -> float | None:
        s = ag[a]["navigation"].get(k)
        return s["median"] if s else None

    rows = []
    fql, ql, cfql = acc("fql"), acc("ql"), acc("cfql")
    rows.append(
        [
            "FQL collects more than 600 accumulated OA reward in 1000 iterations",
            f"FQL median {_f(fql)}",
            "agree" if fql > 600 else "disagree",
        ]
    )
    rows.append(
        [
            "QL collects only about 200 in 1000 iterations (the paper's Fig. 12 shows 500)",
            f"QL median {_f(ql)}",
            "agree" if ql < fql else "disagree (QL not below FQL)",
        ]
    )
    rows.append(
        [
            "CFQL collects a little less than FQL, not significantly",
            f"CFQL median {_f(cfql)} = {_f(100 * cfql / fql if fql else 0)} % of FQL",
            "agree"
            if 0.8 * fql <= cfql <= fql
            else ("CFQL above FQL" if cfql > fql else "disagree (CFQL well below FQL)"),
        ]
    )
    lens = {a: nav(a, "path_length_m_reached") for a in ("fql", "cfql", "ql")}
    turns = {a: nav(a, "turning_rad_reached") for a in ("fql", "cfql", "ql")}
    known = all(v is not None for v in (*lens.values(), *turns.values()))
    order_ok = known and lens["fql"] <= lens["cfql"] <= lens["ql"]
    turn_ok = known and turns["fql"] <= turns["cfql"] <= turns["ql"]
    rows.append(
        [
            "FQL gives the shortest paths, CFQL next, QL last",
            ", ".join(f"{AGENT_LABELS[a]} {_unit(v, 2, 'm')}" for a, v in lens.items()),
            "agree" if order_ok else "disagree",
        ]
    )
    rows.append(
        [
            "FQL gives the smoothest paths, CFQL next, QL last",
            ", ".join(f"{AGENT_LABELS[a]} {_unit(v, 1, 'rad')}" for a, v in turns.items()),
            "agree" if turn_ok else "disagree",
        ]
    )
    sr = {a: ag[a]["navigation"]["success_rate"] for a in LEARNERS_ORDER}
    rows.append(
        [
            "Every learner accomplishes the mission (reaches the light) from 3 starts",
            ", ".join(f"{AGENT_LABELS[a]} {_pct(v)}" for a, v in sr.items()),
            "agree"
            if min(sr.values()) >= 0.95
            else ("partly" if min(sr.values()) >= 0.5 else "disagree"),
        ]
    )
    return rows


LEARNERS_ORDER = ("ql", "fql", "cfql")


def build_blocks(
    m: dict[str, Any], captions: dict[str, str], replays: dict[str, str], timing: dict[str, Any]
) -> list[Block]:
    """The report's content, independent of the output format."""
    ag = m["agents"]
    cfg = m["config"]
    b: list[Block] = [("h", 1, "cfql reproduction of Wicaksono et al., Compact Fuzzy Q Learning")]
    b.append(
        (
            "p",
            f"Arena `{cfg['arena']}`, {cfg['seeds']} seeds per experiment, "
            f"{cfg['learn_steps']} learning iterations, navigation budget "
            f"{cfg['nav_max_steps']} control steps of 32 ms"
            f"{' (quick run)' if cfg['quick'] else ''}. Medians with 95 % bootstrap "
            f"confidence intervals of the median (2000 resamples, fixed seed); success "
            f"rates with Wilson 95 % intervals. Single-run figures show the median-seed "
            f"run, named in each caption.",
        )
    )
    b.append(("h", 2, "Run"))
    b.append(("code", timing["command"]))
    b.append(
        (
            "p",
            f"Wall time {timing['wall_time_s']} s for {timing['tasks']} tasks "
            f"(executor {timing['executor']}, jobs {timing['jobs']}). The wall time is the "
            f"only figure that differs between runs; it is kept out of metrics.json.",
        )
    )

    b.append(("h", 2, "Paper's claims beside our measurements"))
    claims = _claims(m)
    b.append(("table", ["paper", "ours", "verdict"], claims))
    agree = [c[0] for c in claims if c[2] == "agree"]
    disagree = [f"{c[0]}: ours {c[1]} ({c[2]})" for c in claims if c[2] != "agree"]
    b.append(("p", "Where we agree: " + ("; ".join(agree) if agree else "nowhere") + "."))
    b.append(("p", "Where we do not: " + ("; ".join(disagree) if disagree else "nowhere") + "."))

    b.append(("h", 2, "Targets (issue 5)"))
    b.append(
        (
            "table",
            ["target", "value", "threshold", "met"],
            [
                [
                    t["name"],
                    _f(t["value"], 3),
                    f"{t['op']} {_f(t['threshold'], 3)}",
                    "yes" if t["met"] else "**no**",
                ]
                for t in m["targets"]
            ],
        )
    )
    missed = [t["name"] for t in m["targets"] if not t["met"]]
    b.append(
        (
            "p",
            f"{len(m['targets']) - len(missed)} of {len(m['targets'])} targets met."
            + (" Missed: " + "; ".join(missed) + "." if missed else ""),
        )
    )

    b.append(("h", 2, f"Obstacle avoidance learning ({cfg['learn_steps']} iterations)"))
    rows = []
    for a in AVOID_AGENTS:
        s = ag[a].get("avoid")
        if not s:
            continue
        acc = s["accumulated_paper_scale"]
        rows.append(
            [
                AGENT_LABELS[a],
                _f(acc["median"]),
                _f(acc["mean"]),
                _ci(acc),
                _f(s["collisions"]["median"]),
            ]
        )
    b.append(
        (
            "table",
            ["agent", "median acc. reward", "mean", "95 % CI (median)", "median collisions"],
            rows,
        )
    )
    b.append(
        (
            "p",
            "Accumulated reward on the QL/FQL scale (+1 both IR <= 100, 0 one, -1 none); "
            "CFQL learns on its own non-negative scale (2/1/0) and is converted. The "
            "Braitenberg avoider and the random policy (the QL robot's three actions drawn "
            "uniformly at every step) learn nothing.",
        )
    )
    seek = ag["ql"].get("seek")
    if seek:
        b.append(("h", 2, "Search-target learning (QL)"))
        acc = seek["accumulated_paper_scale"]
        b.append(
            (
                "table",
                ["agent", "median acc. reward", "mean", "95 % CI (median)"],
                [["QL", _f(acc["median"]), _f(acc["mean"]), _ci(acc)]],
            )
        )

    b.append(("h", 2, "Navigation (3 starts x all seeds)"))
    rows = []
    for a in NAV_AGENTS:
        n = ag[a]["navigation"]
        ratio = n["path_length_ratio"]
        rows.append(
            [
                AGENT_LABELS[a],
                f"{_pct(n['success_rate'])} [{_pct(n['success_rate_ci95'][0])}, "
                f"{_pct(n['success_rate_ci95'][1])}]",
                _pct(n["all_starts_success_rate"]),
                _f(n["steps"]["median"], 0),
                _f(n["path_length_m"]["median"], 2),
                f"{_f(ratio['median'], 2)} {_ci(ratio, 2)}" if ratio else "n/a",
                f"{_f(n['turning_rad']['median'], 1)} {_ci(n['turning_rad'])}",
                _f(n["collisions"]["median"], 0),
            ]
        )
    b.append(
        (
            "table",
            [
                "agent",
                "success [95 % CI]",
                "seeds with all 3 starts",
                "median steps",
                "median path (m)",
                "path / shortest (reached)",
                "median turning (rad)",
                "median collisions",
            ],
            rows,
        )
    )
    b.append(
        (
            "p",
            "Steps, path length and turning are over all runs (a failed run counts its "
            "whole budget); the ratio to the shortest path is over runs that reached the "
            "target. A run reaches the target when the stop behaviour is active with the "
            "robot's centre within the goal radius of the light. A collision is a control "
            "step whose move the simulator refused because the body would have entered an "
            "obstacle or wall.",
        )
    )
    b.append(("h", 3, "Navigation per start"))
    rows = []
    for a in NAV_AGENTS:
        for k, ps in ag[a]["navigation"]["per_start"].items():
            ci = ps["success_rate_ci95"]
            rows.append(
                [
                    AGENT_LABELS[a],
                    k,
                    f"{_pct(ps['success_rate'])} [{_pct(ci[0])}, {_pct(ci[1])}]",
                    _f(ps["path_length_m_median"], 2),
                    _f(ps["turning_rad_median"], 1),
                ]
            )
    b.append(
        (
            "table",
            ["agent", "start", "success [95 % CI]", "median path (m)", "median turning (rad)"],
            rows,
        )
    )
    b.append(("h", 3, "Shortest collision-free paths (robot radius from SimParams)"))
    b.append(
        (
            "table",
            ["start", "length (m)"],
            [[k, _f(v["length_m"], 3)] for k, v in sorted(m["optimum"].items())],
        )
    )
    fp = m.get("footprint")
    if fp:
        b.append(("h", 2, "Footprint on the MCU (bench/results/mcu.json)"))
        cols = (
            "state_bytes",
            "ram_bytes",
            "flash_bytes",
            "cycles_per_step_median",
            "cycles_per_step_max",
            "us_per_step_median",
            "fits",
        )
        rows = []
        for mcu, builds in sorted(fp.items()):
            if not isinstance(builds, dict):
                continue
            for build, d in sorted(builds.items()):
                if isinstance(d, dict) and any(c in d for c in cols):
                    rows.append([mcu, build, *(_f(d.get(c), 1) for c in cols)])
        if rows:
            b.append(
                (
                    "table",
                    [
                        "MCU",
                        "build",
                        "state (B)",
                        "RAM (B)",
                        "flash (B)",
                        "median cycles/step",
                        "max cycles/step",
                        "median us/step",
                        "fits",
                    ],
                    rows,
                )
            )
        else:
            b.append(("code", _json_block(fp)))
    b.append(("h", 2, "Figures"))
    for name, cap in captions.items():
        b.append(("img", f"figures/{name}.png", cap))
    b.append(("h", 2, "Replays"))
    for name, cap in replays.items():
        b.append(("img", f"figures/{name}", cap))
    return b


def _json_block(obj: Any) -> str:
    import json

    return json.dumps(obj, indent=1, sort_keys=True)


def to_markdown(blocks: list[Block]) -> str:
    """Render blocks as GitHub-flavoured Markdown."""
    out = []
    for blk in blocks:
        kind = blk[0]
        if kind == "h":
            out.append("#" * blk[1] + " " + blk[2])
        elif kind == "p":
            out.append(blk[1])
        elif kind == "code":
            out.append("```\n" + blk[1] + "\n```")
        elif kind == "table":
            head, rows = blk[1], blk[2]
            lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
            out.append("\n".join(lines))
        elif kind == "img":
            out.append(f"![{blk[2]}]({blk[1]})\n\n*{blk[2]}*")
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
        kind = blk[0]
        if kind == "h":
            out.append(f"<h{blk[1]}>{_inline(blk[2])}</h{blk[1]}>")
        elif kind == "p":
            out.append(f"<p>{_inline(blk[1])}</p>")
        elif kind == "code":
            out.append(f"<pre>{html.escape(blk[1])}</pre>")
        elif kind == "table":
            rows = "".join("<th>" + _inline(h) + "</th>" for h in blk[1])
            body = "".join(
                "<tr>" + "".join(f"<td>{_inline(str(c))}</td>" for c in r) + "</tr>" for r in blk[2]
            )
            out.append(f"<table><tr>{rows}</tr>{body}</table>")
        elif kind == "img":
            path = root / blk[1]
            mime = "image/gif" if path.suffix == ".gif" else "image/png"
            data = base64.b64encode(path.read_bytes()).decode()
            out.append(
                f"<figure><img src='data:{mime};base64,{data}' alt='{html.escape(blk[2])}'>"
                f"<figcaption>{_inline(blk[2])}</figcaption></figure>"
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
