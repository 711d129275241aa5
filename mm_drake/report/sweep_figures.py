"""Comparison figures of a sweep: errors against trial per task, final errors against each
swept value (one line per variant and scenario)."""

from __future__ import annotations

import pathlib

from .delay_study import delay_figure, varies_a_delay
from .plotting import new_figure, save_figure

METRICS = (
    ("mu", "mu_p (L2 norm of Delta_v)"),
    ("position_error", "position error (rad s^0.5)"),
    ("force_error", "force error (N s^0.5)"),
)


def sweep_figures(out, results, summary) -> list[pathlib.Path]:
    folder = pathlib.Path(out) / "figures"
    written = []
    fig, axes = new_figure(15, 4.5, 1, 3)
    axes = axes[0]
    for r in results:
        trials = [row["trial"] for row in r["rows"]]
        for ax, (metric, _) in zip(axes, METRICS):
            ax.plot(trials, [row[metric] for row in r["rows"]], label=r["task"].name)
    for ax, (_, label) in zip(axes, METRICS):
        ax.set_xlabel("trial p")
        ax.set_ylabel(label)
        ax.set_yscale("log")
    axes[0].legend(fontsize=7)
    fig.suptitle("Errors against trial, every task of the sweep")
    written += save_figure(fig, folder, "sweep_errors_by_trial")
    swept = sorted({k for r in results for k, _ in r["task"].swept})
    for key in swept:
        rows = [s for s in summary if isinstance(s.get(key), (int, float))]
        if not rows:
            continue
        fig, axes = new_figure(15, 4.5, 1, 3)
        axes = axes[0]
        for variant, scenario in sorted({(s["variant"], s["scenario"]) for s in rows}):
            mine = sorted(
                (s for s in rows if (s["variant"], s["scenario"]) == (variant, scenario)),
                key=lambda s: s[key],
            )
            label = f"{variant}@{scenario}" if scenario else variant
            for ax, (metric, _) in zip(axes, METRICS):
                ax.plot(
                    [s[key] for s in mine], [s[f"{metric}_last"] for s in mine], "o-", label=label
                )
        for ax, (_, text) in zip(axes, METRICS):
            ax.set_xlabel(key)
            ax.set_ylabel(f"last trial: {text}")
        axes[0].legend(fontsize=8)
        fig.suptitle(f"Final errors against {key}")
        written += save_figure(fig, folder, f"sweep_final_vs_{key.replace('.', '_')}")
    if varies_a_delay(summary):  # the delay study (docs/ROBOTS.md)
        written += delay_figure(out)
    return written
