"""A worked example of a compensator without state: extra PD feedback on the independent
joints, v = (0, kp (q2^d - q2) + kd (q2dot^d - q2dot)) in x order.

It reads two of the inputs the loop provides (``state`` and ``reference``), learns nothing
(weights/ then holds empty arrays, weight_norm is 0) and needs no hook. In the outer loop of eq.
(6) it adds kp and kd to the gains Kp and Kv.

Run it: `mm-drake run --config mm_drake/examples/feedback.yaml --trials 3 --out results/feedback`.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from mm_drake.core.layout import reference_layout

PARAMETERS = {"kp": 25.0, "kd": 5.0}  # 1/s^2, 1/s: the names baseline.parameters may set


class ExtraFeedback(LeafSystem):
    """v = (0, kp (q2^d - q2) + kd (q2dot^d - q2dot)).

    .. pydrake_system::

        name: ExtraFeedback
        input_ports:
        - state
        - reference
        output_ports:
        - v

    ``state`` (2 n): the measured (q, qdot); ``reference`` (3 k + m): q2^d, q2dot^d, q2ddot^d,
    lambda^d (mm_drake.core.layout.reference_layout); ``v`` (n) in x order: the m dependent rows 0,
    then the k independent ones."""

    def __init__(self, sizes, q2_state, q2dot_state, kp: float, kd: float):
        super().__init__()
        self._m, self._kp, self._kd = sizes.constraints, float(kp), float(kd)
        self._q2, self._q2dot = list(q2_state), list(q2dot_state)
        self._layout = reference_layout(sizes)
        self._state = self.DeclareVectorInputPort("state", sizes.state)
        self._reference = self.DeclareVectorInputPort("reference", sizes.reference)
        self.DeclareVectorOutputPort(
            "v",
            sizes.joints,
            self._calc_v,
            prerequisites_of_calc={
                self.input_port_ticket(self._state.get_index()),
                self.input_port_ticket(self._reference.get_index()),
            },
        )

    def _calc_v(self, context, output: BasicVector) -> None:
        x, r = self._state.Eval(context), self._reference.Eval(context)
        v = np.zeros(output.size())
        v[self._m :] = self._kp * (r[self._layout.q2] - x[self._q2]) + self._kd * (
            r[self._layout.q2dot] - x[self._q2dot]
        )
        output.SetFromVector(v)


def make_compensator(config) -> ExtraFeedback:
    """The factory `baseline.factory: mm_drake.examples.feedback:make_compensator` names."""
    parameters = {**PARAMETERS, **config.baseline.parameters}
    unknown = sorted(set(parameters) - set(PARAMETERS))
    if unknown:
        raise ValueError(
            f"baseline.parameters: unknown {unknown}; this law takes {sorted(PARAMETERS)}"
        )
    team = config.team()
    return ExtraFeedback(
        team.sizes, team.q2_state, team.q2dot_state, parameters["kp"], parameters["kd"]
    )
