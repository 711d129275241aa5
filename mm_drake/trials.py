"""Deprecated: mm_drake.trials moved to mm_drake.studies.run.

This shim re-exports TrialRunner and run_experiment for code written before the move.
"""

import warnings

from mm_drake.studies.run import TrialRunner, run_experiment

__all__ = ["TrialRunner", "run_experiment"]

warnings.warn(
    "mm_drake.trials is deprecated: import TrialRunner and run_experiment "
    "from mm_drake.studies.run",
    DeprecationWarning,
    stacklevel=2,
)
