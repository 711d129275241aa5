"""Comparison figures of a sweep: errors against trial per task, final errors against each
swept value."""
from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METRICS = (("mu", "mu_p (L2 norm of Delta_v)"), ("position_error", "position error (rad s^0.5)"),
           ("force_error", "force error (N s^0.5)"))


def sweep_figures(out, results, summary) -> list[pathlib.Path]:
    folder = pathlib.Path(out) / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for r in results:
        trials = [row["trial"] for row in r["rows"]]
        for ax, (metric, _) in zip(axes, METRICS):
            ax.plot(trials, [row[metric] for row in r["rows"]], label=r["task"].name)
    for ax, (_, label) in zip(axes, METRICS):
        ax.set_xlabel("trial p")
        ax.set_ylabel(label)
        ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Errors against trial, every task of the sweep")
    written += _save(fig, folder / "sweep_errors_by_trial")
    swept = sorted({k for r in results for k, _ in r["task"].swept})
    for key in swept:
        rows = [s for s in summary if isinstance(s.get(key), (int, float))]
        if not rows:
            continue
        fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
        for variant in sorted({s["variant"] for s in rows}):
            mine = sorted((s for s in rows if s["variant"] == variant), key=lambda s: s[key])
            for ax, (metric, label) in zip(axes, METRICS):
                ax.plot([s[key] for s in mine], [s[f"{metric}_last"] for s in mine], "o-",
                        label=variant)
                ax.set_xlabel(key)
                ax.set_ylabel(f"last trial: {label}")
                ax.grid(True, alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle(f"Final errors against {key}")
        written += _save(fig, folder / f"sweep_final_vs_{key.replace('.', '_')}")
    return written


def _save(fig, stem: pathlib.Path) -> list[pathlib.Path]:
    fig.tight_layout()
    paths = [stem.with_suffix(f".{suffix}") for suffix in ("png", "svg")]
    for path in paths:
        fig.savefig(path, dpi=110)
    plt.close(fig)
    return paths
