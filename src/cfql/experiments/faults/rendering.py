"""Sensor faults, the rendering: the ``faults.md`` tables and the ``faults.png`` figure of a
:func:`cfql.experiments.faults.run_faults` result."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from cfql._optional import require


def faults_markdown(doc: dict[str, Any]) -> str:
    """The ``faults.md`` table of a :func:`run_faults` result."""
    cfg = doc["config"]
    lines = [
        "# Sensor faults",
        "",
        f"Arena `{cfg['arena']}`, {cfg['seeds']} seeds; navigation: {cfg['starts']} starts x "
        f"{cfg['seeds']} seeds, at most {cfg['nav_steps']} steps; obstacle avoidance: "
        f"{cfg['avoid_steps']} iterations per seed. Accumulated OA reward on the QL/FQL scale "
        "(-1/0/+1) from the true IR readings; collisions per run."
        + (" Quick run." if cfg["quick"] else ""),
        "",
        "| learner | condition | success rate | nav. collisions | OA reward median | "
        "OA reward mean | OA collisions |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for agent, per in doc["results"].items():
        for condition, r in per.items():
            nav, av = r["navigation"], r["avoid"]
            lines.append(
                f"| {agent.upper()} | {doc['conditions'][condition]} | "
                f"{100 * nav['success_rate']:.1f} % | {nav['collisions_mean']:.2f} | "
                f"{av['accumulated']['median']:.1f} | {av['accumulated']['mean']:.1f} | "
                f"{av['collisions_mean']:.2f} |"
            )
    deg = doc["degradation"]
    lines += [
        "",
        "Mean drop from the default-noise condition over the five other conditions:",
        "",
        "| learner | success rate, default noise | success rate drop (pp) | relative drop | "
        "OA reward mean drop |",
        "|---|---:|---:|---:|---:|",
    ]
    for agent, d in deg["per_learner"].items():
        rel = d["success_rate_relative_drop"]
        lines.append(
            f"| {agent.upper()} | {100 * d['reference_success_rate']:.1f} % | "
            f"{d['success_rate_drop_pp']:.1f} | {'-' if rel is None else f'{100 * rel:.0f} %'} | "
            f"{d['accumulated_reward_drop']:.1f} |"
        )
    if deg["degrades_least"] is not None:
        lines += ["", f"**{deg['degrades_least'].upper()} degrades least** ({deg['rule']})."]
        rel = sorted(d["success_rate_relative_drop"] for d in deg["per_learner"].values()
                     if d["success_rate_relative_drop"] is not None)
        runs = next(iter(doc["results"].values()))["noise_x1"]["navigation"]["runs"]
        if len(rel) >= 2:
            # Binomial standard error of one success rate at p = 0.5, the widest case.
            se = 100 * (0.25 / runs) ** 0.5
            lines.append(
                f"The two smallest relative drops differ by {100 * (rel[1] - rel[0]):.0f} points; "
                f"with {runs} runs per condition one success rate has a standard error of up "
                f"to {se:.1f} pp, so read small differences as ties."
            )
    return "\n".join(lines) + "\n"


def faults_figure(doc: dict[str, Any], path: Path) -> None:
    """Three bar panels per condition: success rate, collisions per navigation run, and the mean
    accumulated OA reward with min-max whiskers over the seeds."""
    require("matplotlib", "the faults figure").use("Agg")
    import matplotlib.pyplot as plt

    agents = list(doc["results"])
    conditions = list(doc["conditions"])
    x = np.arange(len(conditions))
    width = 0.8 / max(len(agents), 1)
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.4))
    for i, agent in enumerate(agents):
        per = doc["results"][agent]
        dx = x + (i - (len(agents) - 1) / 2) * width
        sr = [100 * per[c]["navigation"]["success_rate"] for c in conditions]
        col = [per[c]["navigation"]["collisions_mean"] for c in conditions]
        acc = [per[c]["avoid"]["accumulated"] for c in conditions]
        mean = np.array([a["mean"] for a in acc])
        err = np.array([[m - a["min"] for m, a in zip(mean, acc, strict=True)],
                        [a["max"] - m for m, a in zip(mean, acc, strict=True)]])
        axes[0].bar(dx, sr, width, label=agent.upper())
        axes[1].bar(dx, col, width, label=agent.upper())
        axes[2].bar(dx, mean, width, yerr=err, capsize=2, label=agent.upper())
    axes[0].set_ylabel("navigation success rate (%)")
    axes[0].set_ylim(0, 105)
    axes[1].set_ylabel("collisions per navigation run")
    axes[2].set_ylabel(
        f"accumulated OA reward, {doc['config']['avoid_steps']} it. (mean, min-max)"
    )
    labels = [doc["conditions"][c] for c in conditions]
    for ax in axes:
        ax.set_xticks(x)
        ax.set_xticklabels(labels, rotation=25, ha="right", fontsize=8)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(
        f"Sensor faults ({doc['config']['seeds']} seeds, arena {doc['config']['arena']})"
    )
    fig.tight_layout()
    # No software/date metadata, so the PNG bytes are a pure function of the data.
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
