"""A sweep's summary over seeds: the runs of one setting that differ only in a seed, grouped,
with the median and range of each measure and how many finished (OUT/seeds.csv)."""

from __future__ import annotations

import csv
import math
import pathlib
import statistics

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


# The swept keys that only draw another sample of the same setting: a table groups the runs
# that differ in them and gives the median and range over the group.
SEED_KEYS = ("network.seed", "baseline.adaptive_seed", "scenario.noise_seed")
METRICS = ("mu", "position_error", "force_error")
# summary.csv's own columns (mm_drake.sweep.summarise); every other column is a swept key.
SUMMARY_COLUMNS = {
    "task",
    "variant",
    "scenario",
    "status",
    "trials",
    "wall_time",
    "mu_rises",
    *(f"{m}_{k}" for m in METRICS for k in ("first", "last", "half_at")),
}


def run_outcome(row: dict) -> dict:
    """One run of a summary: last / first of mu, position and force errors, the rises of mu,
    whether it finished, whether it finished with all three ratios <= AMBITION_THRESHOLD
    (`errors`) and whether it meets the ambition (`meets`: that and no rise). A run that stopped
    early is measured at its last finished trial."""
    ratios = {}
    for m in METRICS:
        first, last = float(row[f"{m}_first"]), float(row[f"{m}_last"])
        ratios[m] = last / first if first > 0 else float("nan")
    finished = row["status"] == "done"
    rises = int(row["mu_rises"])
    errors = finished and all(r <= AMBITION_THRESHOLD for r in ratios.values())
    return {
        "ratios": ratios,
        "rises": rises,
        "finished": finished,
        "errors": errors,
        "meets": errors and rises == 0,
        "trials": int(row["trials"]),
    }


def setting_key(row: dict) -> tuple:
    """(scenario, variant, the swept keys other than the seeds, as (key, value) pairs)."""
    swept = tuple(
        (k, v)
        for k, v in row.items()
        if k not in SUMMARY_COLUMNS and k not in SEED_KEYS and v not in ("", None)
    )
    return (row.get("scenario", ""), row["variant"], swept)


def group_by_setting(rows) -> list[tuple[tuple, list[dict]]]:
    """The rows grouped by setting_key, in the order each setting first appears."""
    groups = {}
    for row in rows:
        groups.setdefault(setting_key(row), []).append(row)
    return list(groups.items())


def stats(values) -> tuple:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return (math.nan, math.nan, math.nan)
    return (statistics.median(finite), min(finite), max(finite))


def seed_aggregate(rows) -> list[dict]:
    """Per setting (scenario, variant, swept keys but the seeds): the number of seeds, how many
    finished, how many meet the ambition, and the median, min and max over the seeds of the
    first and last trial's mu, position and force errors, of their ratios and of the rises."""
    out = []
    for (scenario, variant, swept), group in group_by_setting(rows):
        outcomes = [run_outcome(r) for r in group]
        row = {
            "scenario": scenario,
            "variant": variant,
            **dict(swept),
            "seeds": len(group),
            "finished": sum(o["finished"] for o in outcomes),
            "meets": sum(o["meets"] for o in outcomes),
        }
        columns = {
            f"{m}_{k}": [float(r[f"{m}_{k}"]) for r in group]
            for m in METRICS
            for k in ("first", "last")
        }
        columns.update({f"{m}_ratio": [o["ratios"][m] for o in outcomes] for m in METRICS})
        columns["mu_rises"] = [float(o["rises"]) for o in outcomes]
        columns["trials"] = [float(o["trials"]) for o in outcomes]
        for name, values in columns.items():
            row[f"{name}_median"], row[f"{name}_min"], row[f"{name}_max"] = stats(values)
        out.append(row)
    return out


def write_seed_aggregate(path, summary_path) -> None:
    """OUT/seeds.csv: seed_aggregate of OUT/summary.csv."""
    with open(summary_path, newline="") as handle:
        rows = seed_aggregate(list(csv.DictReader(handle)))
    columns = list(dict.fromkeys(k for row in rows for k in row))
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, columns)
        writer.writeheader()
        writer.writerows(rows)
