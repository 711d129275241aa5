"""`mm-drake bench`: every law on a fixed suite (mm_drake.experiment.bench_suite), run on the sweep
machinery (mm_drake.experiment.sweep.run_tasks: resumable task by task, a lost worker survived),
measured
per cell and ranked by one score (docs/BENCHMARK.md).

Per run (a law on a team, a scenario and a seed):
- mu_ratio: mu at the last trial / mu at trial 1;
- rises: the trials whose mu rises over the one before (mm_drake.core.metrics.mu_rises, the
  claims' rule);
- position_ratio, force_ratio: the position and force errors at the suite's last trial over
  those of the uncompensated loop (no-compensator, the same team, scenario and seed): a law
  that learns nothing scores 1; where the uncompensated run diverged at trial P, at trial P - 1
  (compared_at), the last it finished;
- peak_torque: max |tau| of the controller over every finished trial (N m);
- wall_per_trial: the mean wall time of a trial (s);
- a divergence: its trial and reason.
A cell is a law on a team and a scenario: each measure's median [min, max] over the seeds.

The score of a law: the geometric mean over every run of the suite of
sqrt(position_ratio * force_ratio), a diverged run counted as DIVERGED_SCORE. Lower is better;
the uncompensated loop scores 1 where it does not diverge. Where the uncompensated run
diverged in its first trial, no run on that team, scenario and seed can be compared: it is
left out of every law's score. A law with a run missing or failed (its tasks not all finished)
is not ranked.
"""

from __future__ import annotations

import csv
import dataclasses as dc
import hashlib
import json
import math
import os
import pathlib
import statistics
import time

import numpy as np

from ..config.schema import ConfigError
from ..experiment.bench_suite import (
    MEASURES,
    UNCOMPENSATED,
    config_digests,
    load_suite,
    project_laws,
    resolve_law,
    suite_tasks,
)
from ..experiment.cluster import SweepError
from ..experiment.hidden import draw, read_or_make_secret
from ..experiment.results import ResultsError
from ..experiment.sweep import check_custom_compensators, run_task, run_tasks
from ..systems.law_sandbox import isolation_level

BENCH_FORMAT = 1  # bench.json's layout
DIVERGED_SCORE = 10.0  # a diverged run: ten times the errors of the uncompensated loop
PEAKS = "peak_torque.csv"  # in each task's folder: trial, max |tau| (written as trials finish)


def package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("mm_drake")
    except PackageNotFoundError:
        return "unknown (not installed)"


ONLY = ("repetition", "transfer")  # --only: one column of a suite


def plan(laws=(), suite: str = "quick", only: str | None = None, secret: str | None = None):
    """(suite, laws, tasks) of a bench: the project's laws and the ones named, the suite's
    tasks (`only`: those of one column, repetition or transfer: the suite without its
    scenarios or without its transfer teams; on the hidden plants `secret` draws); ConfigError
    (one line) on a bad law, suite or task."""
    the_suite, chosen = choose(laws, suite, only)
    return the_suite, chosen, suite_tasks(the_suite, chosen, secret)


def choose(laws=(), suite: str = "quick", only: str | None = None):
    """(suite, laws) of `plan`, its tasks not made yet."""
    chosen = project_laws()
    for text in laws:
        law = resolve_law(text)
        if law.name in [c.name for c in chosen]:
            raise ConfigError(f"LAW {text!r}: a law named {law.name!r} is already on the table")
        chosen.append(law)
    the_suite = load_suite(suite)
    if only is not None and only not in ONLY:
        raise ConfigError(f"--only: must be one of {', '.join(ONLY)}, got {only!r}")
    if only == "transfer":
        if not the_suite.transfer:
            raise ConfigError(
                f"--only transfer: suite {the_suite.version} has no transfer runs (from "
                "quick-2 and standard-3 on)"
            )
    return suite_column(the_suite, only), chosen


def suite_column(suite, only: str | None):
    """The suite without its scenarios (only transfer) or its transfer teams (only
    repetition); the whole suite without `only`."""
    if only == "transfer":
        return dc.replace(suite, scenarios=())
    if only == "repetition":
        return dc.replace(suite, transfer=())
    return suite


def check_laws(tasks) -> tuple[dict, dict]:
    """(config_digests(tasks), law -> why it failed): every config valid, and a custom law's
    system built once per law and team, in its own process (its ports checked:
    mm_drake.experiment.sweep.check_custom_compensators). A law that cannot be imported, built
    or that does not answer fails alone, in one line naming it; the others go on."""
    digests = config_digests(tasks)
    first, failed = {}, {}
    for task in tasks:
        first.setdefault((task.variant, task.config), task)
    for (law, _), task in first.items():
        if law in failed:
            continue
        try:
            check_custom_compensators([task])
        except ConfigError as error:
            failed[law] = " ".join(str(error).split())
    return digests, failed


def run_bench_task(task, out_dir: str) -> dict:
    """run_task, with each finished trial's peak torque appended to the task's PEAKS file."""
    directory = pathlib.Path(out_dir) / "tasks" / task.name

    def on_log(trial, log):
        peak = float(np.abs(log.tau).max()) if log.tau is not None and log.tau.size else math.nan
        with open(directory / PEAKS, "a") as handle:
            handle.write(f"{trial},{peak!r}\n")
            handle.flush()
            os.fsync(handle.fileno())

    return run_task(task, out_dir, on_log=on_log)


def read_peaks(directory: pathlib.Path, trials: int) -> dict:
    """trial -> peak torque of the PEAKS file (the last line of a trial wins; lines cut short
    or beyond `trials` left out)."""
    peaks = {}
    path = directory / PEAKS
    if path.is_file():
        for line in path.read_text().splitlines():
            trial, _, value = line.partition(",")
            try:
                number, peak = int(trial), float(value)
            except ValueError:
                continue
            if 1 <= number <= trials:
                peaks[number] = peak
    return peaks


def run_bench(
    laws,
    suite: str,
    out_dir,
    workers: int = 2,
    scheduler: str | None = None,
    resume: bool = False,
    progress=print,
    connect_timeout: float = 30.0,
    worker_timeout: float = 60.0,
    only: str | None = None,
) -> dict:
    """Runs (or resumes) the bench into out_dir and writes bench.json, leaderboard.md and
    leaderboard.html; returns the bench.json data."""
    from ..experiment.cluster import check_address
    from ..report.bench_board import write_boards

    if scheduler:
        check_address(scheduler)
    out = pathlib.Path(out_dir)
    the_suite, chosen = choose(laws, suite, only)
    secret = None
    if the_suite.hidden is not None:  # the hidden plants: drawn with a secret kept in OUT
        if not resume and ((out / "bench-plan.json").exists() or (out / "tasks").exists()):
            _check_plan(out, the_suite, chosen, {}, resume, only)  # names the folder, refuses
        out.mkdir(parents=True, exist_ok=True)
        secret = read_or_make_secret(out, resume)
    tasks = suite_tasks(the_suite, chosen, secret)
    digests, failed = check_laws(tasks)
    for law, reason in failed.items() if progress else ():
        progress(f"bench: law {law} failed, its runs are left out: {reason}")
    tasks = [task for task in tasks if task.variant not in failed]
    _check_plan(out, the_suite, chosen, digests, resume, only)
    started = time.perf_counter()
    stopped = None
    try:
        results, _ = run_tasks(
            tasks,
            out,
            workers=workers,
            scheduler=scheduler,
            progress=progress,
            connect_timeout=connect_timeout,
            worker_timeout=worker_timeout,
            function=run_bench_task,
        )
    except SweepError as error:  # every worker lost: the board of what finished, unranked
        if not hasattr(error, "results"):
            raise
        stopped, results = error, error.results
    data = measure(the_suite, chosen, tasks, results, digests, out)
    for law, reason in failed.items():
        data["scores"][law]["failed"] = reason
    if secret is not None:  # recorded only now that every run is done
        data["hidden"] = hidden_record(the_suite, secret)
    if only:
        data["only"] = only
    data["wall_time"] = round(time.perf_counter() - started, 1)
    data["isolation"] = isolation_level()  # what an isolated law got on this machine
    data["files"] = file_digests(out)  # what --verify checks the logs against
    _write_json(out / "bench.json", data)
    write_csv_cells(data, out / "cells.csv")
    write_boards(data, out)
    if stopped is not None:
        raise stopped
    return data


def hidden_record(suite, secret: str) -> dict:
    """bench.json's `hidden`: the distribution, the secret and each team and seed's draw."""
    from ..config.schema import load_config

    plants = {}
    for team in suite.teams:
        joints = load_config(team.config, list(team.overrides)).team().sizes.joints
        for seed in suite.seeds:
            plants[f"{team.name}__seed={seed}"] = draw(
                secret, suite.version, team.name, seed, suite.hidden, joints
            )
    return {"distribution": dc.asdict(suite.hidden), "secret": secret, "plants": plants}


def file_digests(out: pathlib.Path) -> dict:
    """relative path -> sha256 of every file the run's trust rests on: OUT/bench-plan.json and
    everything under OUT/tasks."""
    paths = [out / "bench-plan.json", out / "summary.csv", *sorted((out / "tasks").rglob("*"))]
    return {
        str(p.relative_to(out)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in paths
        if p.is_file()
    }


def _write_json(path: pathlib.Path, data) -> None:
    temporary = path.with_name(path.name + ".partial")
    temporary.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n")
    os.replace(temporary, path)


def _check_plan(out: pathlib.Path, suite, laws, digests, resume: bool, only=None) -> None:
    """OUT/bench-plan.json: what this directory runs. A fresh bench refuses a directory that
    holds another run's tasks; --resume refuses one that holds another plan."""
    path = out / "bench-plan.json"
    mine = {
        "suite": suite.version,
        "suite_digest": suite.digest,
        "laws": {law.name: law.digest for law in laws},
        "configs": digests,
        **({"only": only} if only else {}),
    }
    if resume:
        if not path.is_file():
            raise ResultsError(f"--resume: {out} holds no bench run (no bench-plan.json)")
        theirs = json.loads(path.read_text())
        for key in ("suite", "suite_digest", "laws", "configs", "only"):
            if theirs.get(key) != mine.get(key):
                what = _difference(theirs.get(key), mine.get(key))
                raise ResultsError(
                    f"--resume: {out} holds another bench ({key} differs: {what}); run it into "
                    "a new --out"
                )
        return
    if path.exists() or (out / "tasks").exists():
        raise ResultsError(
            f"--out: {out} holds a bench run already; --resume continues it, or choose another "
            "--out"
        )
    out.mkdir(parents=True, exist_ok=True)
    _write_json(path, mine)


def _difference(theirs, mine) -> str:
    if isinstance(theirs, dict) and isinstance(mine, dict):
        changed = sorted(k for k in set(theirs) | set(mine) if theirs.get(k) != mine.get(k))
        return f"{', '.join(changed[:3])}{' ...' if len(changed) > 3 else ''}"
    return f"{theirs!r} there, {mine!r} now"


# ---------------------------------------------------------------- measures


def run_measures(result: dict, trials: int, reference: dict | None, peaks: dict) -> dict:
    """The measures of one run (see the module's text); `reference` is the uncompensated run's
    result on the same team, scenario and seed."""
    rows, status = result["rows"], result["status"]
    finished = status == "done" and len(rows) == trials
    diverged = status.startswith("diverged")
    out = {
        "status": status,
        "reason": result.get("reason", ""),
        "trials": len(rows),
        "complete": finished or diverged,
        "diverged_at": _diverged_at(status),
    }
    mu = [r["mu"] for r in rows]
    out["mu_ratio"] = mu[-1] / mu[0] if rows and mu[0] > 0 else math.nan
    out["rises"] = int(np.sum(_rises(mu))) if len(mu) > 1 else 0
    ref_rows = reference["rows"] if reference else []
    # The trial compared: the suite's last; where the uncompensated run diverged at trial P,
    # P - 1, the last it finished (none before trial 2: the run cannot be scored).
    at = len(ref_rows) if _diverged(reference) else trials
    comparable = finished and at >= 1 and len(ref_rows) >= at
    out["compared_at"] = at if comparable else None
    for measure, column in (("position_ratio", "position_error"), ("force_ratio", "force_error")):
        out[measure] = (
            rows[at - 1][column] / ref_rows[at - 1][column]
            if comparable and ref_rows[at - 1][column] > 0
            else math.nan
        )
    found = [peaks[t] for t in range(1, len(rows) + 1) if t in peaks]
    out["peak_torque"] = max(found) if found else math.nan
    out["peak_torque_trials"] = len(found)
    walls = [r["wall_time"] for r in rows]
    out["wall_per_trial"] = sum(walls) / len(walls) if walls else math.nan
    if diverged:
        out["run_score"] = DIVERGED_SCORE
    elif comparable and math.isfinite(out["position_ratio"] * out["force_ratio"]):
        out["run_score"] = math.sqrt(out["position_ratio"] * out["force_ratio"])
    else:
        out["run_score"] = math.nan
    return out


def _diverged_at(status: str) -> int | None:
    """The trial a run's status 'diverged at trial P, ...' names; None for any other status."""
    return int(status.split()[3].rstrip(",")) if status.startswith("diverged") else None


def _diverged(reference) -> bool:
    """Whether the uncompensated run (a result, or None) stopped at a divergence."""
    return reference is not None and str(reference.get("status", "")).startswith("diverged")


def _never_finished(reference) -> bool:
    """Whether the uncompensated run diverged before finishing a trial: no law's run on its
    team, scenario and seed can then be compared, and each is left out of every law's score
    (the same runs for every law)."""
    return _diverged(reference) and not reference["rows"]


def _rises(mu):
    from ..core.metrics import mu_rises

    return mu_rises(mu)


def spread(values) -> list:
    """[median, min, max] of the finite values, [None] * 3 when there are none."""
    finite = [float(v) for v in values if v is not None and math.isfinite(v)]
    if not finite:
        return [None, None, None]
    return [statistics.median(finite), min(finite), max(finite)]


def measure(suite, laws, tasks, results, digests, out: pathlib.Path) -> dict:
    """bench.json's data from the tasks' results (run_task's dicts)."""
    by_name = {r["task"].name: r for r in results}
    trials = {team.name: team.trials for team in suite.teams}
    cells, runs_of = [], {law.name: [] for law in laws}
    for law in laws:
        for team in suite.teams:
            for scenario in suite.scenarios:
                runs = []
                for seed in suite.seeds:
                    name = f"{law.name}@{team.name}@{scenario.name}__seed={seed}"
                    reference = by_name.get(
                        f"{UNCOMPENSATED}@{team.name}@{scenario.name}__seed={seed}"
                    )
                    result = by_name.get(name)
                    if result is None:
                        run = {"status": "not run", "complete": False, "run_score": math.nan}
                    else:
                        peaks = read_peaks(out / "tasks" / name, trials[team.name])
                        run = run_measures(result, trials[team.name], reference, peaks)
                        run["mu"] = [r["mu"] for r in result["rows"]]
                    run.update(seed=seed, task=name, config_digest=digests.get(name))
                    run["scored"] = not _never_finished(reference)
                    runs.append(run)
                    runs_of[law.name].append(run)
                cells.append(
                    {
                        "law": law.name,
                        "team": team.name,
                        "scenario": scenario.name,
                        "complete": all(r["complete"] for r in runs),
                        "partial": sum(not r["complete"] for r in runs),
                        "left_out": sum(not r["scored"] for r in runs),
                        "compared_earlier": sorted(
                            {r["compared_at"] for r in runs if r.get("compared_at")}
                            - {trials[team.name]}
                        ),
                        **{m: spread([r.get(m) for r in runs]) for m in MEASURES},
                        "divergences": [
                            {"seed": r["seed"], "trial": r["diverged_at"], "reason": r["reason"]}
                            for r in runs
                            if r.get("diverged_at")
                        ],
                        "runs": [_clean(r) for r in runs],
                    }
                )
    transfer_cells, transfer_of = _transfer_cells(suite, laws, by_name, digests, out)
    scores = {}
    for law in laws:
        runs = runs_of[law.name]
        values = [r["run_score"] for r in runs if r["scored"]]
        missing = sum(not r["complete"] for r in runs)
        unmeasured = sum(not math.isfinite(v) for v in values)
        ranked = missing == 0 and unmeasured == 0 and bool(values)
        scores[law.name] = {
            "score": math.exp(statistics.fmean(math.log(v) for v in values)) if ranked else None,
            "ranked": ranked,
            "runs": len(runs),
            "left_out": len(runs) - len(values),
            "unfinished": missing,
            "unmeasured": unmeasured,
            "diverged": sum(bool(r.get("diverged_at")) for r in runs),
        }
        stopped = [r for r in runs if str(r.get("status", "")).startswith("failed at trial")]
        if stopped:  # a law that failed within a run (an isolated law's stop): why
            scores[law.name]["failed"] = f"{stopped[0]['status']}: {stopped[0]['reason']}"
        if suite.transfer:
            scores[law.name]["transfer"] = _transfer_score(transfer_of[law.name])
    return {
        "bench": BENCH_FORMAT,
        "suite": suite.version,
        "suite_digest": suite.digest,
        "package_version": package_version(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "score_formula": (
            "geometric mean over every run of sqrt(position_ratio * force_ratio); a diverged "
            f"run counts {DIVERGED_SCORE:g}; lower is better, the uncompensated loop scores 1"
        ),
        "teams": [{"name": t.name, "config": t.config, "trials": t.trials} for t in suite.teams],
        "scenarios": [s.name for s in suite.scenarios],
        "seeds": list(suite.seeds),
        "laws": [
            {
                "name": law.name,
                "kind": law.kind,
                "source": law.source,
                "about": law.about,
                "digest": law.digest,
            }
            for law in laws
        ],
        "scores": scores,
        "cells": cells,
        **(
            {
                "transfer_formula": TRANSFER_FORMULA,
                "transfer": [
                    {"team": t.name, "trials": t.trials, "held_out": t.held_out}
                    for t in suite.transfer
                ],
                "transfer_cells": transfer_cells,
            }
            if suite.transfer
            else {}
        ),
    }


TRANSFER_FORMULA = (
    "train on the team's task family, then run its held-out tasks with learning frozen; a "
    "run's transfer ratio is the geometric mean over the held-out trials of sqrt(position "
    "ratio x force ratio) against the uncompensated loop on the same tasks (transfer.csv); a "
    f"diverged run counts {DIVERGED_SCORE:g}; the law's transfer score is the geometric mean "
    "over its transfer runs; lower is better, the uncompensated loop scores 1"
)


def _transfer_cells(suite, laws, by_name, digests, out: pathlib.Path):
    """(cells, law -> runs) of the transfer runs: per law and transfer team, each seed's run
    with its transfer ratio (mm_drake.experiment.transfer) and where it diverged."""
    from ..experiment.bench_suite import TRANSFER
    from ..experiment.transfer import read_transfer_csv, transfer_score

    cells, runs_of = [], {law.name: [] for law in laws}
    for law in laws:
        for entry in suite.transfer:
            runs = []
            for seed in suite.seeds:
                name = f"{law.name}@{entry.name}@{TRANSFER}__seed={seed}"
                result = by_name.get(name)
                run = {"seed": seed, "task": name, "config_digest": digests.get(name)}
                if result is None:
                    run.update(status="not run", complete=False, transfer_ratio=math.nan)
                else:
                    status = result["status"]
                    diverged = status.startswith("diverged")
                    done = status == "done" and len(result["rows"]) == entry.trials
                    run.update(status=status, reason=result.get("reason", ""))
                    run["complete"] = done or diverged
                    run["diverged_at"] = _diverged_at(status)
                    run["held_out_diverged"] = bool(
                        diverged and run["diverged_at"] > entry.trials - entry.held_out
                    )
                    try:
                        table = read_transfer_csv(out / "tasks" / name) if done else None
                    except ResultsError as error:  # damaged: the run is not measured
                        table, run["reason"] = None, str(error)
                    if diverged:
                        run["transfer_ratio"] = DIVERGED_SCORE
                    elif table:
                        run["transfer_ratio"] = transfer_score(table)
                        run["distance"] = float(np.median([r["distance"] for r in table]))
                        run["held_out"] = [_clean(r) for r in table]
                    else:
                        run["transfer_ratio"] = math.nan
                    run["mu"] = [r["mu"] for r in result["rows"]]
                    run["error"] = [
                        math.sqrt(r["position_error"] * r["force_error"]) for r in result["rows"]
                    ]
                runs.append(run)
                runs_of[law.name].append(run)
            cells.append(
                {
                    "law": law.name,
                    "team": entry.name,
                    "scenario": TRANSFER,
                    "complete": all(r["complete"] for r in runs),
                    "transfer_ratio": spread(
                        [r["transfer_ratio"] for r in runs if r.get("diverged_at") is None]
                    ),
                    "divergences": [
                        {"seed": r["seed"], "trial": r["diverged_at"], "reason": r["reason"]}
                        for r in runs
                        if r.get("diverged_at")
                    ],
                    "runs": [_clean(r) for r in runs],
                }
            )
    return cells, runs_of


def _transfer_score(runs) -> dict:
    values = [r["transfer_ratio"] for r in runs]
    missing = sum(not r["complete"] for r in runs)
    unmeasured = sum(not math.isfinite(v) for v in values)
    ranked = missing == 0 and unmeasured == 0 and bool(values)
    return {
        "score": math.exp(statistics.fmean(math.log(v) for v in values)) if ranked else None,
        "ranked": ranked,
        "runs": len(runs),
        "unfinished": missing,
        "unmeasured": unmeasured,
        "diverged": sum(bool(r.get("diverged_at")) for r in runs),
    }


def _clean(run: dict) -> dict:
    """A run for JSON: NaN as null."""
    out = {}
    for key, value in run.items():
        if isinstance(value, float) and not math.isfinite(value):
            value = None
        elif isinstance(value, list):
            value = [
                v if not (isinstance(v, float) and not math.isfinite(v)) else None for v in value
            ]
        out[key] = value
    return out


def read_bench(path, what: str = "--compare") -> dict:
    """A bench.json, checked for its format; ResultsError (one line) otherwise."""
    path = pathlib.Path(path)
    try:
        data = json.loads(path.read_text())
    except OSError as error:
        raise ResultsError(f"{what}: cannot read {str(path)!r}: {error.strerror}") from None
    except (UnicodeDecodeError, ValueError) as error:
        raise ResultsError(f"{what}: {str(path)!r} is not JSON ({error})") from None
    if not isinstance(data, dict) or data.get("bench") != BENCH_FORMAT:
        raise ResultsError(
            f"{what}: {str(path)!r} is not a bench.json of format {BENCH_FORMAT} (written by "
            "mm-drake bench)"
        )
    for key in ("suite", "scores", "cells", "laws"):
        if key not in data:
            raise ResultsError(f"{what}: {str(path)!r} has no {key!r}")
    return data


def write_csv_cells(data: dict, path) -> None:  # a flat table beside bench.json
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["law", "team", "scenario", "complete"]
            + [f"{m}_{k}" for m in MEASURES for k in ("median", "min", "max")]
        )
        for cell in data["cells"]:
            writer.writerow(
                [cell["law"], cell["team"], cell["scenario"], cell["complete"]]
                + [v for m in MEASURES for v in cell[m]]
            )
