"""Deprecated: mm_drake.diagram moved to mm_drake.experiment.diagram.

This shim re-exports build_diagram for code written before the move.
"""

import warnings

from mm_drake.experiment.diagram import build_diagram

__all__ = ["build_diagram"]

warnings.warn(
    "mm_drake.diagram is deprecated: import build_diagram from mm_drake.experiment.diagram",
    DeprecationWarning,
    stacklevel=2,
)
