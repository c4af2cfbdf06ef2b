"""Figures of the benchmark study and of the learned search target (PNG + SVG, reproducible)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from cfql.experiments.figures import AGENT_COLOURS, AGENT_LABELS, plt, save

BASELINE_COLOURS = {"spin": "#9467bd", "forward": "#8c564b", "random": "#d62728",
                    "reactive": "#17becf", "braitenberg": "#7f7f7f"}


def curves_figure(out_dir: Path, name: str, curves: dict[str, Any], n_seeds: int) -> dict:
    """Learning curves: the frozen greedy policy's progress score against training steps.

    Each learner's line is the median over seeds with the bootstrap 95 % interval of the median
    (a band) and every seed's own curve as a thin line; the baselines are flat lines at their
    medians on the same poses.
    """
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    for a in ("ql", "fql", "cfql"):
        c = curves[a]
        steps = np.array(c["steps"])
        for seed_curve in c.get("per_seed", []):
            ax.plot(steps, seed_curve, color=AGENT_COLOURS[a], lw=0.5, alpha=0.35)
        lo, hi = np.array(c["ci95"]).T
        ax.plot(steps, c["median"], color=AGENT_COLOURS[a], lw=1.8, marker="o", ms=3,
                label=f"{AGENT_LABELS[a]} (median of {n_seeds} seeds)")
        ax.fill_between(steps, lo, hi, color=AGENT_COLOURS[a], alpha=0.18, lw=0)
    for b, v in curves["baselines"].items():
        ax.axhline(v, color=BASELINE_COLOURS[b], lw=1, ls="--", label=f"{b} (median)")
    ax.set_xlabel("training steps (control steps of 32 ms)")
    ax.set_ylabel("progress reward per 1000 steps\n(frozen greedy policy)")
    interval = "95 % CI of the median" if n_seeds >= 10 else f"range of medians, {n_seeds} seeds"
    ax.set_title(f"Learning curves on the benchmark (band: {interval}; thin: every seed)")
    ax.legend(loc="lower right", fontsize=7, ncol=2)
    save(fig, out_dir, name)
    return {a: {"steps": curves[a]["steps"], "median": curves[a]["median"]}
            for a in ("ql", "fql", "cfql")}


def scores_figure(out_dir: Path, name: str, scores: dict[str, Any], title: str) -> dict:
    """Every policy's per-seed scores as dots, with the median as a bar."""
    labels = list(scores)
    fig, ax = plt.subplots(figsize=(8.5, 3.8), layout="constrained")
    for i, lab in enumerate(labels):
        vals = np.array(scores[lab]["per_seed"])
        base = lab.split("-")[0]
        colour = AGENT_COLOURS.get(base, BASELINE_COLOURS.get(base, "#333333"))
        jitter = (np.arange(vals.size) - (vals.size - 1) / 2) * (0.5 / max(vals.size, 1))
        ax.scatter(i + jitter, vals, s=10, color=colour, alpha=0.8)
        ax.hlines(np.median(vals), i - 0.35, i + 0.35, color="k", lw=2)
    ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right", fontsize=8)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylabel("progress reward per 1000 steps")
    ax.set_title(title)
    save(fig, out_dir, name)
    return {lab: scores[lab]["per_seed"] for lab in labels}


#: The three policies of Figs. 13-14 in the learned-seek study: colour and legend label.
SEEK_STYLES = {"learned": ("#1f77b4", "QL, prior off, after training"),
               "untrained": ("#7f7f7f", "QL, prior off, untrained"),
               "prior": ("#2ca02c", "QL, hand-written prior on, untrained")}


def seek_rewards_figure(out_dir: Path, name: str, fig: dict[str, Any],
                        n_seeds: int) -> dict[str, Any]:
    """Fig. 13 in a setting where the light can be found: reward per iteration, mean over
    seeds, learned vs untrained vs prior."""
    data: dict[str, Any] = {}
    f13, ax = plt.subplots(figsize=(7.5, 3.6), layout="constrained")
    for k, (c, lab) in SEEK_STYLES.items():
        y = np.array(fig[k]["mean"])
        ax.plot(np.arange(1, y.size + 1), y, color=c, lw=1.2, label=lab)
        data[f"fig13_{k}"] = y.tolist()
    ax.set_yticks([-2, -1, 0, 1, 2])
    ax.set_xlabel("iteration (control step of 32 ms)")
    ax.set_ylabel(f"seek reward, mean of {n_seeds} seeds")
    ax.set_title("Fig. 13: search-target reward per iteration, light in view")
    ax.legend(loc="center right", fontsize=8)
    save(f13, out_dir, name)
    return data


def seek_accumulated_figure(out_dir: Path, name: str, fig: dict[str, Any],
                            n_seeds: int) -> dict[str, Any]:
    """Fig. 14 in the same setting: accumulated reward, median over seeds."""
    data: dict[str, Any] = {}
    f14, ax = plt.subplots(figsize=(7.5, 3.6), layout="constrained")
    for k, (c, lab) in SEEK_STYLES.items():
        y = np.array(fig[k]["accumulated_median"])
        ax.plot(np.arange(1, y.size + 1), y, color=c, lw=1.6, label=lab)
        data[f"fig14_{k}"] = y.tolist()
    ax.set_xlabel("iteration (control step of 32 ms)")
    ax.set_ylabel(f"accumulated seek reward, median of {n_seeds} seeds")
    ax.set_title("Fig. 14: accumulated search-target reward, light in view")
    ax.legend(loc="lower left", fontsize=8)
    save(f14, out_dir, name)
    return data
