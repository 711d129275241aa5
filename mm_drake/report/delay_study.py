"""The delay study (docs/ROBOTS.md, scripts/delay_sweep.yaml): a sweep over the real loop's
delays, each run's learning (mu_last / mu_1) and its end (done, or diverged at a trial)
against the loop's total delay, beside the sampled force loop's linear model
(mm_drake.config.loop.force_loop_radius). `mm-drake table delay OUT` prints it; `mm-drake sweep`
draws it (figures/delay_study.png) for a sweep that varies a delay."""

from __future__ import annotations

import math
import pathlib
from typing import NamedTuple

from ..config.loop import force_loop_radius
from ..experiment.results import load_results
from ..experiment.seeds import read_summary
from .plotting import new_figure, save_figure

DELAYS = ("loop.measurement_delay", "loop.actuation_delay")


class DelayRun(NamedTuple):
    task: str
    delay: float  # s, measurement + actuation
    radius: float  # the force loop's linear model: < 1 stable
    trials: int
    status: str  # done, or "diverged at trial p, t = ..."
    mu_first: float
    mu_last: float
    at_limit: float  # s: the longest any joint spent at its effort limit in a trial (nan: none)

    @property
    def ratio(self) -> float:
        return self.mu_last / self.mu_first if self.mu_first > 0 else math.nan

    @property
    def diverged(self) -> bool:
        return self.status != "done"


def varies_a_delay(summary) -> bool:
    return any(key in row for row in summary for key in DELAYS)


def delay_runs(out_dir) -> list[DelayRun]:
    """The sweep's runs, each with its total delay (from its saved config), by delay."""
    out_dir = pathlib.Path(out_dir)
    runs = []
    for row in read_summary(out_dir):
        config, rows = load_results(out_dir / "tasks" / row["task"])
        loop = config.loop
        runs.append(
            DelayRun(
                row["task"],
                loop.measurement_delay + loop.actuation_delay,
                force_loop_radius(config),
                len(rows),
                row["status"],
                rows[0]["mu"] if rows else math.nan,
                rows[-1]["mu"] if rows else math.nan,
                max((r["time_at_limit"] for r in rows), default=math.nan)
                if rows and "time_at_limit" in rows[0]
                else math.nan,
            )
        )
    return sorted(runs, key=lambda r: (r.delay, r.task))


def delay_table(out_dirs) -> str:
    """Markdown: one row per run, by total delay."""
    lines = [
        "| run | total delay (ms) | force loop's radius (model) | trials | mu_1 | mu_last | "
        "mu_last / mu_1 | longest time at an effort limit (s) | end |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for out_dir in out_dirs:
        for r in delay_runs(out_dir):
            lines.append(
                f"| {r.task} | {r.delay * 1e3:g} | {r.radius:.3f} | {r.trials} | "
                f"{r.mu_first:.4g} | {r.mu_last:.4g} | {r.ratio:.3f} | "
                f"{'-' if math.isnan(r.at_limit) else f'{r.at_limit:.3g}'} | {r.status} |"
            )
    return "\n".join(lines)


def delay_figure(out_dir) -> list[pathlib.Path]:
    runs = delay_runs(out_dir)
    if not runs:
        return []
    fig, axes = new_figure(16.0, 4.2, 1, 3)
    ax = axes[0, 0]
    done = [r for r in runs if not r.diverged]
    ax.plot([r.delay * 1e3 for r in done], [r.ratio for r in done], "o-", label="finished")
    for r in runs:
        if r.diverged:
            ax.axvline(r.delay * 1e3, color="tab:red", linewidth=0.8, alpha=0.6)
    if any(r.diverged for r in runs):
        ax.plot([], [], color="tab:red", label="diverged (exit 3, log kept)")
    ax.axhline(1.0, color="0.5", linewidth=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("total loop delay, measurement + actuation (ms)")
    ax.set_ylabel("mu_last / mu_1 (below 1: it learns)")
    ax.set_title(f"(a) learning over {max(r.trials for r in runs)} trials", fontsize=9)
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    ax.plot([r.delay * 1e3 for r in runs], [r.radius for r in runs], "s-", color="tab:purple")
    ax.axhline(1.0, color="0.5", linewidth=0.8)
    ax.set_xlabel("total loop delay (ms)")
    ax.set_ylabel("spectral radius (> 1: unstable)")
    ax.set_title("(b) the sampled force loop's linear model", fontsize=9)
    ax = axes[0, 2]
    limited = [r for r in runs if not math.isnan(r.at_limit)]
    ax.plot([r.delay * 1e3 for r in limited], [r.at_limit for r in limited], "^-", color="tab:red")
    ax.set_xlabel("total loop delay (ms)")
    ax.set_ylabel("longest time at an effort limit in a trial (s)")
    ax.set_title("(c) saturation (anti-windup freezes learning there)", fontsize=9)
    fig.suptitle("How much delay breaks it: " + runs[0].task.split("@")[0])
    return save_figure(fig, pathlib.Path(out_dir) / "figures", "delay_study")
