"""Deprecated: mm_drake.team_systems moved to mm_drake.systems.cooperative.

This shim re-exports CooperativePlant for code written before the move.
"""

import warnings

from mm_drake.systems.cooperative import CooperativePlant

__all__ = ["CooperativePlant"]

warnings.warn(
    "mm_drake.team_systems is deprecated: import CooperativePlant "
    "from mm_drake.systems.cooperative",
    DeprecationWarning,
    stacklevel=2,
)
