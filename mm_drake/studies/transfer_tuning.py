"""The network's tuning for transfer, on tuning seeds only: each variant (settings laid over a
law's) trained on a task family and scored on its held-out tasks against the uncompensated loop
(mm_drake.experiment.transfer), on task draws and initial weights of seeds the suites never use
(100 and up: the suites' seeds are 0 to 4). `scripts/transfer_tuning.py` prints the table."""

from __future__ import annotations

import concurrent.futures
import math

from ..config.schema import load_config
from ..core.exits import SEEDS
from ..experiment.bench_suite import Team, fit_settings, resolve_law
from ..experiment.sensitivity import probe_preconditioner
from ..experiment.transfer import transfer_score, transfer_table, uncompensated_rows
from ..experiment.trial_runner import TrialDiverged, TrialRunner

TUNING_SEEDS = (100, 101)
DIVERGED = 10.0  # the bench's count of a diverged run


def variant_config(base: str, law: str, settings, seed: int, extra=()):
    """The base config (a named config with a task family) with the law's settings, then the
    variant's, every seed at `seed` (the task draws' too)."""
    sizes = load_config(base).team().sizes
    laid = fit_settings(resolve_law(law), Team(base, base, 0), sizes)
    seeds = [f"{key}={seed}" for key in SEEDS]
    return load_config(base, [*laid, *settings, *seeds, *extra])


def run_variant(base: str, law: str, settings, seed: int, extra=()) -> tuple[float, int | None]:
    """(transfer ratio, trial it diverged at or None) of one variant on one tuning seed."""
    config = variant_config(base, law, settings, seed, extra)
    reference = uncompensated_rows(config)
    runner, rows = TrialRunner(config, preconditioner=probe_preconditioner(config)), []
    try:
        for trial in range(1, config.trials + 1):
            rows.append({"trial": trial, **runner.run_trial(trial).metrics()})
    except TrialDiverged as error:
        return DIVERGED, error.trial
    return transfer_score(transfer_table(config, rows, reference)), None


def tune(base: str, variants: dict, seeds=TUNING_SEEDS, workers: int = 2, extra=()) -> dict:
    """name -> (geometric mean of the ratios over `seeds`, [(ratio, diverged at)] per seed) for
    variants {name: (law, settings)}; the seeds must lie outside the suites' 0 to 4."""
    if any(0 <= seed <= 4 for seed in seeds):
        raise ValueError(f"tuning seeds must not be the suites' (0 to 4), got {list(seeds)}")
    jobs = {
        (name, seed): (base, law, tuple(settings), seed, tuple(extra))
        for name, (law, settings) in variants.items()
        for seed in seeds
    }
    with concurrent.futures.ProcessPoolExecutor(workers) as pool:
        futures = {key: pool.submit(run_variant, *args) for key, args in jobs.items()}
        done = {key: future.result() for key, future in futures.items()}
    out = {}
    for name in variants:
        runs = [done[(name, seed)] for seed in seeds]
        ratios = [r for r, _ in runs]
        score = (
            math.exp(sum(math.log(r) for r in ratios) / len(ratios))
            if all(math.isfinite(r) and r > 0 for r in ratios)
            else math.nan
        )
        out[name] = (score, runs)
    return out
