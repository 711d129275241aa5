"""The desired task of section 6 as a Drake system: q2 and lambda on third-order exponentials of
the trial's time, evaluated in C++ (a SymbolicVectorSystem of the same formula as
trajectory.exponential_profile)."""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import Variable, exp
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import SymbolicVectorSystem

from ..core.trajectory import exponential_profile


def make_reference(q2_initial, q2_final, lambda_initial, lambda_final, alpha: float):
    """A Diagram with one output port, q2^d (rad) with its first and second derivatives, and
    lambda^d (N, N, N m per grasp), at the context's time (reset to 0 at each trial).

    .. pydrake_system::

        name: reference
        output_ports:
        - reference

    ``reference`` (3 k + m; 9 for the paper's pair): (q2^d, q2dot^d, q2ddot^d, lambda^d), laid
    out as layout.reference_layout. One port, so that the controller reads the whole task with
    one evaluation; a function of time alone, so it is a C++ SymbolicVectorSystem and costs no
    Python call.
    """
    t = Variable("t")
    f, fdot, fddot = exponential_profile(t, float(alpha), exp=exp)
    start, step = (
        np.asarray(q2_initial, float),
        np.asarray(q2_final, float) - np.asarray(q2_initial, float),
    )
    lam, lam_step = (
        np.asarray(lambda_initial, float),
        np.asarray(lambda_final, float) - np.asarray(lambda_initial, float),
    )
    output = (
        [y + d - d * f for y, d in zip(start, step)]
        + [d * fdot for d in step]
        + [d * fddot for d in step]
        + [z + e - e * f for z, e in zip(lam, lam_step)]
    )
    builder = DiagramBuilder()
    # one idle state (derivative 0): Drake 1.51's SymbolicVectorSystem fails when a diagram asks
    # a stateless one for its time derivatives
    idle = Variable("idle")
    source = builder.AddNamedSystem(
        "exponentials",
        SymbolicVectorSystem(time=t, state=[idle], dynamics=[0.0 * idle], output=output),
    )
    builder.ExportOutput(source.get_output_port(), "reference")
    diagram = builder.Build()
    diagram.set_name("reference")
    return diagram
