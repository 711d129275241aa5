"""The README's tables as markdown, from results directories: the paper's claims across runs
(`claims.claims_table`), the comparison of controllers and scenarios, and the ambition search,
both from a sweep's summary.csv. `mm-drake table claims|comparison|ambition DIR...` prints them."""

from __future__ import annotations

import csv
import pathlib

from .claims import claims_table
from .results import ResultsError

# The ambition's threshold: mu, position and force errors at the last trial each at most this
# fraction of trial 1's (the project's visible form of Theorem 2, README "The ambition").
AMBITION_THRESHOLD = 0.35


def read_summary(out_dir) -> list[dict]:
    """The rows of a sweep's OUT/summary.csv; ResultsError when it is not there."""
    path = pathlib.Path(out_dir) / "summary.csv"
    if not path.is_file():
        raise ResultsError(f"{path}: no summary.csv; is {out_dir} the --out of mm-drake sweep?")
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def comparison_table(out_dirs) -> str:
    """Markdown: for each scenario and controller, the first and last trial's mu, position and
    force errors and the trial at which each first halves, from each OUT/summary.csv."""
    rows = [row for out_dir in out_dirs for row in read_summary(out_dir)]

    def cell(row, metric):
        half = row[f"{metric}_half_at"] or "never"
        return f"{float(row[f'{metric}_first']):.3g} -> {float(row[f'{metric}_last']):.3g} ({half})"

    lines = [
        "| scenario | controller | trials | mu: first -> last (halved at) | "
        "position error | force error | status |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in sorted(rows, key=lambda r: (r.get("scenario", ""), 0)):
        lines.append(
            f"| {row.get('scenario', '')} | {row['variant']} | {row['trials']} | "
            f"{cell(row, 'mu')} | {cell(row, 'position_error')} | "
            f"{cell(row, 'force_error')} | {row['status']} |"
        )
    return "\n".join(lines)


def ambition_table(out_dirs) -> str:
    """Markdown: per task, the rises of mu, and mu, position and force errors at the last trial
    as fractions of trial 1's, marking the tasks that meet AMBITION_THRESHOLD on all three."""
    lines = [
        "| variant | learning rate | rises of mu | mu_last / mu_1 | position | force | "
        f"meets all three <= {AMBITION_THRESHOLD} |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in (row for out_dir in out_dirs for row in read_summary(out_dir)):
        ratios = [
            float(r[f"{m}_last"]) / float(r[f"{m}_first"])
            for m in ("mu", "position_error", "force_error")
        ]
        ok = all(x <= AMBITION_THRESHOLD for x in ratios)
        status = f" (status: {r['status']})" if r["status"] != "done" else ""
        lines.append(
            f"| {r['variant']} | {r.get('network.learning_rate', '')} | {r['mu_rises']} | "
            + " | ".join(f"{x:.3f}" for x in ratios)
            + f" | {'yes' if ok else 'no'}{status} |"
        )
    return "\n".join(lines)


TABLES = {"claims": claims_table, "comparison": comparison_table, "ambition": ambition_table}
