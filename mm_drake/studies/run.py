"""Runs of repeated trials into a results directory, as `mm-drake run` makes them:
`run_experiment` writes each trial as it finishes (mm_drake.experiment.trial_loop.run_trials: a run
that
stops keeps every finished trial and can resume; a trial that diverges leaves its log up to the
stop in logs/diverged_trial_NNNN.npz), then claims.md (mm_drake.report.claims) and, when asked, the
figures (mm_drake.report.figures). It takes `compensator=` (a system or a callable of the config) to
put
your own in the compensator's place (mm_drake.systems.custom). The runner of the trials is
mm_drake.experiment.trial_runner.TrialRunner (docs/PYTHON_API.md)."""

from __future__ import annotations

import pathlib
from typing import NamedTuple

from ..config.schema import Config
from ..experiment.results import atomic_save, writer
from ..experiment.trial_loop import diverged_log_path, run_trials
from ..experiment.trial_runner import TrialDiverged, TrialLog, TrialRunner

__all__ = [
    "Report",
    "Rows",
    "TrialDiverged",
    "TrialLog",
    "TrialRunner",
    "diverged_log_path",
    "run_experiment",
    "write_report",
]


class Report(NamedTuple):
    """What a run writes after its trials: claims.md's text (None when no trial finished) and
    the figure files written (empty without figures)."""

    claims: str | None
    figures: list[pathlib.Path]


class Rows(list):
    """The rows (dicts of trials.csv's columns) of the trials run now; `.report` is what was
    written after them (a Report; None without a results directory)."""

    report: Report | None = None


def write_report(
    out_dir, figures: bool = False, animation: bool = False, claims: bool = True
) -> Report:
    """What `mm-drake run` writes once its trials are on disk: claims.md (the claims measured,
    mm_drake.report.claims.report; `claims` false where no trial finished) and, with `figures`, the
    figures into out_dir/figures/ (mm_drake.report.figures.make_figures; `animation` adds the GIFs
    and
    the Meshcat recordings)."""
    from ..report.claims import report

    root = pathlib.Path(out_dir)
    with writer(root):  # the directory's lock (re-entrant: `mm-drake run` holds it too)
        text = report(root) if claims else None
        if text is not None:
            atomic_save(root / "claims.md", lambda f: f.write((text + "\n").encode()), root)
        if not figures:
            return Report(text, [])
        from ..report.figures import make_figures  # matplotlib: only when drawing

        return Report(text, make_figures(root, animate=animation))


def run_experiment(
    config: Config,
    out_dir=None,
    resume: bool = False,
    progress=None,
    keep_last: bool = True,
    on_log=None,
    compensator=None,
    preconditioner=None,
    figures: bool = False,
    animation: bool = False,
    origin: str = "",
    accept_changed: bool = False,
) -> Rows:
    """mm_drake.experiment.trial_loop.run_trials (its arguments, up to `accept_changed`, are the
    same: the trials, on disk one by one, the lock, the provenance), then what `mm-drake run`
    writes after them (`write_report`): claims.md and, with `figures`, the figures (`animation`:
    the GIFs and the Meshcat recordings too). Returns the rows of the trials run now (a list;
    `.report` says what was written). A trial that diverges raises TrialDiverged after the
    report of the trials before it is written (error.report)."""
    try:
        rows = Rows(
            run_trials(
                config,
                out_dir,
                resume=resume,
                progress=progress,
                keep_last=keep_last,
                on_log=on_log,
                compensator=compensator,
                preconditioner=preconditioner,
                origin=origin,
                accept_changed=accept_changed,
            )
        )
    except TrialDiverged as error:  # trials 1 .. error.trial - 1 are on disk
        if out_dir is not None:
            error.report = write_report(out_dir, figures, animation, claims=error.trial > 1)
        raise
    if out_dir is not None:
        rows.report = write_report(out_dir, figures, animation)
    return rows
