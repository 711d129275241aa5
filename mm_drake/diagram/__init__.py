"""The assembly of the Drake diagrams: the closed loop that every trial runs (closed_loop:
`build_diagram(config)`, its subsystems named, and `make_simulator`) and the plant alone under
open-loop torques (open_loop). Between the systems below it (mm_drake.systems) and the trials,
sweeps and results above it (mm_drake.experiment)."""

from .closed_loop import build_diagram, make_simulator

__all__ = ["build_diagram", "make_simulator"]
