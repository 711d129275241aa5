"""Deprecated: mm_drake.team moved to mm_drake.teams.planar.

This shim re-exports PAPER_TEAM and load_team for code written before the move.
"""

import warnings

from mm_drake.teams.planar import PAPER_TEAM, load_team

__all__ = ["PAPER_TEAM", "load_team"]

warnings.warn(
    "mm_drake.team is deprecated: import PAPER_TEAM and load_team from mm_drake.teams.planar",
    DeprecationWarning,
    stacklevel=2,
)
