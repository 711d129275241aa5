"""The paper's claims, measured on a results directory (section 5 and 6)."""
from __future__ import annotations

import pathlib

import numpy as np

from .metrics import NOISE, mu_rises
from .results import ResultsDirectory, ResultsError, load_results


def weight_change_ratio(results: ResultsDirectory, p: int) -> float | None:
    """Proposition 1: max over time and weights of |dTheta(p+1, xi) - dTheta(p, xi)|, over
    max |dTheta(p, xi)|, with dTheta(p, xi) = Theta(p, xi) - Theta(p, 0); None without logs."""
    paths = [results.log_path(p), results.log_path(p + 1)]
    if not all(path.exists() for path in paths):
        return None
    changes = []
    for path in paths:
        with np.load(path) as log:
            if "weights" not in log:
                return None
            weights = log["weights"]
        changes.append(weights - weights[:, :1])
    n = min(c.shape[1] for c in changes)
    scale = np.abs(changes[0][:, :n]).max()
    return float(np.abs(changes[1][:, :n] - changes[0][:, :n]).max() / scale) if scale else None


def evaluate(results_dir) -> dict:
    """Every claim's measured quantity, from trials.csv and the kept logs."""
    config, rows = load_results(results_dir)
    if not rows:
        raise ResultsError(f"{results_dir}: no finished trial to evaluate")
    results = ResultsDirectory(results_dir)
    mu = np.array([r["mu"] for r in rows])
    rises = np.diff(mu)
    first, last = rows[0], rows[-1]
    return {
        "trials": len(rows),
        "trials_asked": config.trials,
        "peak_residual": max(r["peak_residual"] for r in rows),
        "peak_position_error_deg": max(r["peak_position_error_deg"] for r in rows),
        "peak_force_error": max(r["peak_force_error"] for r in rows),
        "max_weight_norm": max(r["weight_norm"] for r in rows),
        "largest_weight_change": max(r["max_weight_change"] for r in rows),
        "ratio_5_6": weight_change_ratio(results, 5),
        "ratio_10_11": weight_change_ratio(results, 10),
        "mu_rises_above_noise": int(mu_rises(mu).sum()),
        "largest_mu_rise": float(rises.max()) if len(rises) else 0.0,
        "mu": {p: float(mu[p - 1]) for p in (1, 2, 5, 10, 50, 100, 150, 200, 250)
               if p <= len(mu)},
        "mu_ratio": float(mu[-1] / mu[0]),
        "position_ratio": last["position_error"] / first["position_error"],
        "force_ratio": last["force_error"] / first["force_error"],
        "wall_time": sum(r["wall_time"] for r in rows),
    }


def verdicts(m: dict) -> list[tuple[str, str, str]]:
    """(claim, what was measured, verdict) rows for a report."""
    def fmt(x):
        return "n/a" if x is None else f"{x:.3g}"
    bounded = m["trials"] == m["trials_asked"] and m["peak_residual"] < 1e-5
    prop = [x for x in (m["ratio_5_6"], m["ratio_10_11"]) if x is not None]
    return [
        ("Theorem 1: all signals bounded",
         f"{m['trials']}/{m['trials_asked']} trials without a monitor stop; peak constraint "
         f"residual {m['peak_residual']:.2g}; peak joint error {m['peak_position_error_deg']:.3g} deg",
         "holds" if bounded else "fails"),
        ("Corollary 3: weights bounded within a trial",
         f"largest 2-norm of Theta {m['max_weight_norm']:.3g}, largest change of a weight in a trial "
         f"{m['largest_weight_change']:.3g}", "holds" if np.isfinite(m["max_weight_norm"])
         else "fails"),
        ("Proposition 1: successive weight changes nearly equal",
         f"ratio trials 5/6 {fmt(m['ratio_5_6'])}, 10/11 {fmt(m['ratio_10_11'])}",
         "n/a" if not prop else ("holds" if max(prop) < 0.1 else "partly" if max(prop) < 0.5
                                 else "fails")),
        ("Theorem 2: mu_p strictly decreasing",
         f"{m['mu_rises_above_noise']} rises (> {NOISE:g} relative) in {m['trials'] - 1} steps; "
         f"largest rise {m['largest_mu_rise']:.3g}; mu_last / mu_1 = {m['mu_ratio']:.3g}",
         "holds" if m["mu_rises_above_noise"] == 0 and m["mu_ratio"] < 1 - 1e-6 else
         ("fails: mu does not move" if abs(m["mu_ratio"] - 1) < 1e-6 else "fails")),
        ("Conjecture: position and force errors fall",
         f"last / first: position {m['position_ratio']:.3g}, force {m['force_ratio']:.3g}",
         "holds" if m["position_ratio"] < 1 - 1e-6 and m["force_ratio"] < 1 - 1e-6 else "fails"),
    ]


def report(results_dir) -> str:
    m = evaluate(results_dir)
    lines = [f"{results_dir}: {m['trials']} trials, {m['wall_time']:.1f} s of trials",
             "mu_p: " + ", ".join(f"{p}: {v:.4f}" for p, v in m["mu"].items())]
    lines += [f"- {claim}: {verdict} ({measured})" for claim, measured, verdict in verdicts(m)]
    return "\n".join(lines)


def claims_table(results_dirs) -> str:
    """Markdown: one row per claim, one column per results directory (its config's name is
    the directory's name), then mu_p at trials 1, 2, 5, 10, 50, 100, 250."""
    measured = [evaluate(d) for d in results_dirs]
    names = [pathlib.Path(d).name for d in results_dirs]
    lines = ["| claim | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    rows = [verdicts(m) for m in measured]
    for index, (claim, _, _) in enumerate(rows[0]):
        cells = [f"**{r[index][2]}**: {r[index][1]}" for r in rows]
        lines.append(f"| {claim} | " + " | ".join(cells) + " |")
    for p in (1, 2, 5, 10, 50, 100, 250):
        cells = [f"{m['mu'][p]:.4f}" if p in m["mu"] else "" for m in measured]
        lines.append(f"| mu_{p} | " + " | ".join(cells) + " |")
    lines.append("| wall time of the trials | " + " | ".join(
        f"{m['wall_time']:.1f} s" for m in measured) + " |")
    return "\n".join(lines)
