"""The repeated trials into a results directory, without the report: `run_trials` writes each
trial (mm_drake.experiment.results) as it finishes, so a run that stops keeps every finished trial
and can
resume; a trial that diverges leaves its log up to the stop in logs/diverged_trial_NNNN.npz.
mm_drake.studies.run.run_experiment runs it and then writes claims.md and the figures, as `mm-drake
run` does; a sweep's tasks run it alone (mm_drake.experiment.sweep). The runner of the trials is
mm_drake.experiment.trial_runner.TrialRunner."""

from __future__ import annotations

import pathlib
import time

import numpy as np

from ..config.resolve import resolve
from ..config.schema import Config, as_config
from ..systems.custom import with_compensator
from ..systems.isolated import hidden_paths
from .results import ResultsDirectory, ResultsError, atomic_save, read_trials_csv, writer
from .sensitivity import probe_preconditioner
from .transfer import write_transfer
from .trial_runner import TrialDiverged, TrialRunner

__all__ = ["TrialDiverged", "diverged_log_path", "run_trials"]


def run_trials(
    config: Config,
    out_dir=None,
    resume: bool = False,
    progress=None,
    keep_last: bool = True,
    on_log=None,
    compensator=None,
    preconditioner=None,
    origin: str = "",
    accept_changed: bool = False,
) -> list[dict]:
    """Runs config.trials trials (continuing a run in out_dir with resume); returns the rows of
    the trials run now. Each finished trial is on disk before the next starts; then
    on_log(trial, log) (a TrialLog, kept or not) and progress(row, total) are called.
    `compensator` (a system or a callable of the config) takes the compensator's place
    (mm_drake.systems.custom); `preconditioner` is the one network.preconditioner asks for (default:
    measured by mm_drake.experiment.sensitivity.probe_preconditioner). The diagram is built before
    anything is written, so a config or a compensator that cannot be built leaves out_dir as
    it was. A trial that diverges raises TrialDiverged after its log up to the stop is in
    logs/diverged_trial_NNNN.npz. The config is resolved here (mm_drake.config.resolve.resolve,
    once per config in a process). While it writes, it holds out_dir's lock
    (mm_drake.core.out_dir.writer: one writer per directory); `origin` (where the config came
    from) and the inputs' digests are recorded in config.yaml, and a resume refuses inputs
    changed since unless `accept_changed` (mm_drake.experiment.provenance)."""
    config = resolve(with_compensator(as_config(config), compensator)).config
    if preconditioner is None:  # what network.preconditioner asks for, measured (or None)
        preconditioner = probe_preconditioner(config)
    with hidden_paths([results_root(out_dir)]):  # an isolated law is not shown the results
        runner = TrialRunner(config, compensator=compensator, preconditioner=preconditioner)
    if out_dir is None:
        return _trials(config, runner, None, 0, progress, keep_last, on_log)
    results = ResultsDirectory(out_dir)
    with writer(out_dir):
        done = results.start(config, resume, origin, accept_changed)
        if done and (theta := results.initial_weights(done)) is not None:
            if np.shape(theta) != np.shape(runner.weights()):  # e.g. another version's
                raise ResultsError(
                    f"--resume: the saved weights hold {np.size(theta)} values, this "
                    f"config's compensator {np.size(runner.weights())}"
                )
            results.check_weights(done, theta)
            runner.set_weights(theta)
        rows = _trials(config, runner, results, done, progress, keep_last, on_log)
        if config.tasks.held_out:  # every trial is on disk: the held-out tasks' reference
            write_transfer(out_dir, config, read_trials_csv(results.csv))
        return rows


def results_root(out_dir):
    """The folder an isolated law started for a run into `out_dir` is not shown: a sweep's or a
    bench's whole OUT for one of its tasks (OUT/tasks/NAME), else out_dir; None without one."""
    if out_dir is None:
        return None
    path = pathlib.Path(out_dir).resolve()
    return path.parent.parent if path.parent.name == "tasks" else path


def _trials(config, runner, results, done, progress, keep_last, on_log) -> list[dict]:
    """run_trials' trials from trial done + 1 (recorded in `results`, when given)."""
    keep = set(config.keep_logs) | ({config.trials} if keep_last else set())
    rows = []
    for trial in range(done + 1, config.trials + 1):
        start_weights = runner.weights()
        started = time.perf_counter()
        try:
            log = runner.run_trial(trial)
        except TrialDiverged as error:
            if results:
                error.log_path = _keep_diverged_log(results, runner, error)
            raise
        wall = time.perf_counter() - started
        theta = runner.weights()
        row = {
            "trial": trial,
            **log.metrics(),
            "weight_norm": float(np.linalg.norm(theta)) if theta is not None else 0.0,
            "max_weight_change": (
                float(np.abs(theta - start_weights).max())
                if theta is not None and theta.size
                else 0.0
            ),
            "wall_time": wall,
        }
        if results:
            results.record(row, theta, log.arrays() if trial in keep else None)
        rows.append(row)
        if on_log:
            on_log(trial, log)
        if progress:
            progress(row, config.trials)
    return rows


def diverged_log_path(results: ResultsDirectory, trial: int):
    """logs/diverged_trial_NNNN.npz: a diverged trial's log up to the stop (not a kept log:
    mm_drake.experiment.results reads only logs/trial_NNNN.npz, the finished trials)."""
    return results.root / "logs" / f"diverged_trial_{trial:04d}.npz"


def _keep_diverged_log(results: ResultsDirectory, runner: TrialRunner, error: TrialDiverged):
    """Writes the diverging trial's log up to the stop (with stop_time and reason); returns
    its path, None when nothing was logged."""
    log = runner.collect()
    if log.times.size == 0:
        return None
    arrays = {**log.arrays(), "stop_time": np.array(error.time), "reason": np.array(error.reason)}
    path = diverged_log_path(results, error.trial)
    atomic_save(path, lambda f: np.savez_compressed(f, **arrays), results.root)
    return path
