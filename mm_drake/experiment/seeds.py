"""A sweep's summary over seeds: the runs of one setting that differ only in a seed, grouped,
with the median and range of each measure and how many finished (OUT/seeds.csv)."""

from __future__ import annotations

import csv
import math
import pathlib
import statistics

from ..core.exits import SEEDS
from .results import ResultsError

# The ambition's threshold: mu, position and force errors at the last trial each at most this
# fraction of trial 1's (the project's visible form of Theorem 2, docs/AMBITION.md).
AMBITION_THRESHOLD = 0.35


# The swept keys that only draw another sample of the same setting: a table groups the runs
# that differ in them and gives the median and range over the group.
SEED_KEYS = SEEDS  # what --seed sets (mm_drake.core.exits)
METRICS = ("mu", "position_error", "force_error")
# summary.csv's own columns (mm_drake.experiment.sweep.summarise); every other column is a swept
# key.
SUMMARY_COLUMNS = {
    "task",
    "variant",
    "scenario",
    "status",
    "trials",
    "wall_time",
    "mu_rises",
    "reason",
    *(f"{m}_{k}" for m in METRICS for k in ("first", "last", "half_at")),
}
# the columns a summary.csv must have (`reason` came later: older sweeps lack it)
REQUIRED_COLUMNS = SUMMARY_COLUMNS - {"reason"}


def read_summary(out_dir) -> list[dict]:
    """The rows of a sweep's OUT/summary.csv, checked: every column of SUMMARY_COLUMNS there,
    each number a number (`nan` where a run has none), each count a whole number. ResultsError
    (naming the file, the line, the column and the value) when it is not there or damaged."""
    path = pathlib.Path(out_dir) / "summary.csv"
    if not path.is_file():
        raise ResultsError(f"{path}: no summary.csv; is {out_dir} the --out of mm-drake sweep?")
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            header = reader.fieldnames or []
            missing = [c for c in sorted(REQUIRED_COLUMNS) if c not in header]
            if missing:
                raise ResultsError(
                    f"{path}: line 1: no column {missing[0]!r}; summary.csv has the columns "
                    f"{', '.join(sorted(REQUIRED_COLUMNS))} (written by mm-drake sweep)"
                )
            rows = list(reader)
    except (UnicodeDecodeError, csv.Error) as error:
        raise ResultsError(f"{path}: not a readable CSV file ({error})") from None
    for line, row in enumerate(rows, start=2):
        for column in REQUIRED_COLUMNS:
            _check_cell(path, line, column, row.get(column))
    return rows


# summary.csv's columns by what they hold (the rest are text: task, variant, scenario, status)
_NUMBERS = ("wall_time", *(f"{m}_{k}" for m in METRICS for k in ("first", "last")))
_COUNTS = ("trials", "mu_rises")
_OPTIONAL_COUNTS = tuple(f"{m}_half_at" for m in METRICS)  # empty: never halved


def _check_cell(path, line: int, column: str, value) -> None:
    if value is None:
        raise ResultsError(f"{path}: line {line}: {column}: missing (the line is cut short)")
    if column in _NUMBERS:
        try:
            float(value)
            return
        except ValueError:
            allowed = "a number (nan where the run has none)"
    elif column in _COUNTS or (column in _OPTIONAL_COUNTS and value != ""):
        if value.isdigit():
            return
        allowed = "a whole number >= 0" + (" or empty" if column in _OPTIONAL_COUNTS else "")
    elif column == "status" and not value:
        allowed = "done, diverged at ..., or failed: ..."
    else:
        return
    raise ResultsError(f"{path}: line {line}: {column}: must be {allowed}, got {value!r}")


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
