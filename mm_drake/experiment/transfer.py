"""Transfer to held-out tasks: a task family's held-out trials (config.tasks.held_out, learning
frozen) measured against the uncompensated loop on the same tasks.

The uncompensated loop is the config's own with v = 0 and the nominal model (no network, no
baseline, controller_model nominal), run here on each held-out trial's task: the same plant,
scenario and task, so the ratio isolates what the learned compensation does on a task it did
not train on. transfer.csv holds one row per held-out trial (TRANSFER_COLUMNS); the transfer
ratio of a trial is sqrt(position ratio x force ratio), the bench's measure
(docs/BENCHMARK.md), and of a run the geometric mean over its held-out trials."""

from __future__ import annotations

import csv
import dataclasses as dc
import math
import pathlib

import numpy as np

from ..config.resolve import resolve
from ..config.schema import Config
from .results import ResultsError, atomic_save
from .trial_runner import TrialDiverged, TrialRunner

TRANSFER_CSV = "transfer.csv"
TRANSFER_COLUMNS = (
    "trial",
    "task",
    "distance",
    "position_error",
    "force_error",
    "uncompensated_position_error",
    "uncompensated_force_error",
    "ratio",
)


def uncompensated(config: Config) -> Config:
    """The config's loop with v = 0 on the nominal model (validated)."""
    return dc.replace(
        config,
        network=dc.replace(config.network, enabled=False),
        baseline=dc.replace(config.baseline, kind="none", factory="", parameters={}),
        controller_model="nominal",
    ).validate()


def held_out_trials(config: Config) -> list[int]:
    plan = resolve(config).tasks
    return [p for p in range(1, config.trials + 1) if plan.phase(p) == "held_out"]


def uncompensated_rows(config: Config) -> dict:
    """trial -> the uncompensated loop's metrics on each held-out trial's task (inf where it
    diverged)."""
    runner = TrialRunner(uncompensated(config))
    out = {}
    for trial in held_out_trials(config):
        try:
            out[trial] = runner.run_trial(trial).metrics()
        except TrialDiverged:
            out[trial] = {"position_error": math.inf, "force_error": math.inf}
    return out


def trial_ratio(row: dict, reference: dict) -> float:
    """sqrt(position ratio x force ratio) against the reference's (inf where a side is not
    finite or the reference's errors vanish)."""
    values = [row["position_error"], row["force_error"]]
    base = [reference["position_error"], reference["force_error"]]
    if not all(math.isfinite(x) for x in values + base) or min(base) <= 0:
        return math.inf if math.isfinite(min(base)) else math.nan
    return math.sqrt(values[0] / base[0] * values[1] / base[1])


def transfer_table(config: Config, rows: list[dict], reference: dict) -> list[dict]:
    """transfer.csv's rows from the run's trial rows and `uncompensated_rows`."""
    plan = resolve(config).tasks
    by_trial = {row["trial"]: row for row in rows}
    out = []
    for trial in held_out_trials(config):
        row, base = by_trial[trial], reference[trial]
        out.append(
            {
                "trial": trial,
                "task": plan.numbers[trial - 1],
                "distance": plan.distances[trial - 1],
                "position_error": row["position_error"],
                "force_error": row["force_error"],
                "uncompensated_position_error": base["position_error"],
                "uncompensated_force_error": base["force_error"],
                "ratio": trial_ratio(row, base),
            }
        )
    return out


def transfer_score(table: list[dict]) -> float:
    """The geometric mean of the held-out trials' ratios (NaN ratios, where the uncompensated
    loop diverged too, left out; NaN when none is left)."""
    ratios = [r["ratio"] for r in table if not math.isnan(r["ratio"])]
    if not ratios:
        return math.nan
    return float(np.exp(np.mean(np.log(ratios)))) if all(map(math.isfinite, ratios)) else math.inf


def write_transfer(root, config: Config, rows: list[dict]) -> list[dict]:
    """Runs the uncompensated loop on the held-out tasks and writes transfer.csv (atomic)."""
    table = transfer_table(config, rows, uncompensated_rows(config))
    lines = [",".join(TRANSFER_COLUMNS)]
    lines += [",".join(repr(float(r[c])) for c in TRANSFER_COLUMNS) for r in table]
    text = "\r\n".join(lines) + "\r\n"
    root = pathlib.Path(root)
    atomic_save(root / TRANSFER_CSV, lambda f: f.write(text.encode()), root)
    return table


def read_transfer_csv(root) -> list[dict] | None:
    """transfer.csv of a results directory (None where there is none); ResultsError when it is
    not as written."""
    path = pathlib.Path(root) / TRANSFER_CSV
    if not path.is_file():
        return None
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        header = next(reader, None)
        if tuple(header or ()) != TRANSFER_COLUMNS:
            raise ResultsError(f"{path} line 1: the header must be {','.join(TRANSFER_COLUMNS)}")
        rows = []
        for number, values in enumerate(reader, start=2):
            try:
                numbers = [float(v) for v in values]
            except ValueError:
                raise ResultsError(f"{path} line {number}: not a row of numbers") from None
            if len(numbers) != len(TRANSFER_COLUMNS):
                raise ResultsError(
                    f"{path} line {number}: {len(numbers)} values, want {len(TRANSFER_COLUMNS)}"
                )
            row = dict(zip(TRANSFER_COLUMNS, numbers))
            row["trial"], row["task"] = int(row["trial"]), int(row["task"])
            rows.append(row)
    return rows
