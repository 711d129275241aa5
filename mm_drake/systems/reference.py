"""The desired task of section 6 as a Drake system: q2 and lambda on third-order exponentials of
the trial's time, evaluated in C++ (a SymbolicVectorSystem of the same formula as
trajectory.segment_profile). The task is the system's numeric parameter, so that each trial
can run its own (mm_drake.config.tasks): the trial runner sets it at the trial's start."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.symbolic import Variable, exp
from pydrake.symbolic import max as symbolic_max
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import SymbolicVectorSystem

from ..core.trajectory import segment_profile


class ReferenceParameters(NamedTuple):
    """The reference's numeric parameter, laid out in this order: alpha (1/s), q2 at t = 0 (k,
    rad), each segment's start time (s) and its step of q2 (k, rad), lambda^d at t = 0 and its
    step (m each)."""

    alpha: float
    q2_initial: np.ndarray
    starts: np.ndarray  # (segments,)
    steps: np.ndarray  # (segments, k)
    lambda_initial: np.ndarray
    lambda_step: np.ndarray

    def vector(self) -> np.ndarray:
        return np.concatenate(
            [
                [self.alpha],
                self.q2_initial,
                self.starts,
                np.ravel(self.steps),
                self.lambda_initial,
                self.lambda_step,
            ]
        )

    @classmethod
    def of_task(cls, q2_initial, poses, starts, lambda_initial, lambda_final, alpha: float):
        """The parameters of a path from q2_initial through `poses` (the via-points, then the
        goal: rad), segment j starting at starts[j]."""
        points = [np.asarray(q2_initial, float), *(np.asarray(p, float) for p in poses)]
        return cls(
            float(alpha),
            points[0],
            np.asarray(starts, float),
            np.array([b - a for a, b in zip(points[:-1], points[1:])]),
            np.asarray(lambda_initial, float),
            np.asarray(lambda_final, float) - np.asarray(lambda_initial, float),
        )


def make_reference(default: ReferenceParameters):
    """A Diagram with one output port, q2^d (rad) with its first and second derivatives, and
    lambda^d (N, N, N m per grasp), at the context's time (reset to 0 at each trial).

    .. pydrake_system::

        name: reference
        output_ports:
        - reference

    ``reference`` (3 k + m; 9 for the paper's pair): (q2^d, q2dot^d, q2ddot^d, lambda^d), laid
    out as layout.reference_layout. One port, so that the controller reads the whole task with
    one evaluation; a function of time and of the task alone, so it is a C++
    SymbolicVectorSystem and costs no Python call.

    The task is `default` (ReferenceParameters; its segment count is fixed here) plus the
    system's continuous state, of derivative 0: a context's task is `default` until
    `set_task(reference, context, default, task)` changes it (the trial runner, at each
    trial's start). Not a numeric parameter: Drake 1.51's SymbolicVectorSystem gives its
    parameters NaN by default, which would leave a default context without a task.
    """
    segments, k = np.shape(default.steps)
    m = len(default.lambda_initial)
    t = Variable("t")
    names = (
        ["alpha"]
        + [f"q2_initial_{j}" for j in range(k)]
        + [f"start_{i}" for i in range(segments)]
        + [f"step_{i}_{j}" for i in range(segments) for j in range(k)]
        + [f"lambda_initial_{j}" for j in range(m)]
        + [f"lambda_step_{j}" for j in range(m)]
    )
    offsets = [Variable(f"d_{name}") for name in names]
    values = [c + d for c, d in zip(default.vector(), offsets)]
    p = _unpack(np.array(values, dtype=object), segments, k, m)
    q2, q2dot, q2ddot = segment_profile(
        t,
        p.q2_initial,
        list(p.steps),
        list(p.starts),
        p.alpha,
        exp=exp,
        clamp=lambda x: symbolic_max(x, 0.0),
    )
    lam = segment_profile(
        t, p.lambda_initial, [p.lambda_step], (0.0,), p.alpha, exp=exp, clamp=symbolic_max
    )[0]
    builder = DiagramBuilder()
    source = builder.AddNamedSystem(
        "exponentials",
        SymbolicVectorSystem(
            time=t,
            state=offsets,
            dynamics=[0.0 * d for d in offsets],
            output=[*q2, *q2dot, *q2ddot, *lam],
        ),
    )
    builder.ExportOutput(source.get_output_port(), "reference")
    diagram = builder.Build()
    diagram.set_name("reference")
    return diagram


def _unpack(values, segments: int, k: int, m: int) -> ReferenceParameters:
    at = 1 + k + segments
    return ReferenceParameters(
        values[0],
        values[1 : 1 + k],
        values[1 + k : at],
        np.reshape(values[at : at + segments * k], (segments, k)),
        values[at + segments * k : at + segments * k + m],
        values[at + segments * k + m : at + segments * k + 2 * m],
    )


def set_task(reference, context, default: ReferenceParameters, task: ReferenceParameters):
    """Sets the task of the reference Diagram `reference` (built with `default`) in a context
    of it or of a diagram holding it."""
    source = reference.GetSubsystemByName("exponentials")
    values, built = task.vector(), default.vector()
    sub = source.GetMyMutableContextFromRoot(context)
    if len(values) != len(built) or len(built) != sub.num_continuous_states():
        raise ValueError(
            f"set_task: a task of {len(values)} numbers for a reference of "
            f"{sub.num_continuous_states()} (another segment count)"
        )
    sub.SetContinuousState(values - built)
