"""Robustness scenarios: what changes in the true plant and the sensors, never in the controller.

- Measurement noise: white Gaussian noise, held for one sample period, on the measured q, qdot
  (what the controller, estimator and compensator read) and on the measured lambda (it then goes
  through the first-order force sensor). Drawn afresh every trial from (noise_seed, trial).
- Wear and tear: joint friction, viscous and Coulomb, tau_f = -(b qdot + c tanh(qdot / eps)),
  in the true plant only, with coefficients growing by `friction_growth` per trial.
- A payload: a point mass at the common tip, shared by the two last links, from a given trial.
- A different starting pose: the plant starts at q2(0) + offset while the reference does not.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex

from ..paper.table_i import with_payload  # noqa: F401 (re-exported)

FRICTION_SMOOTHING = 0.01  # rad/s: tanh replaces sign(qdot) below this speed


def friction_torque(qdot, viscous, coulomb, smoothing: float = FRICTION_SMOOTHING):
    """tau_f = -(b qdot + c tanh(qdot / eps)), (5,)."""
    qdot = np.asarray(qdot, dtype=float)
    return -(np.asarray(viscous) * qdot + np.asarray(coulomb) * np.tanh(qdot / smoothing))


def friction_scale(trial: int, growth: float) -> float:
    """Friction coefficients at trial p are (1 + growth (p - 1)) times those of trial 1."""
    return 1.0 + growth * (trial - 1)


class JointFriction(LeafSystem):
    """Joint friction of the true arms (wear and tear).

    .. pydrake_system::

        name: JointFriction
        input_ports:
        - state
        output_ports:
        - tau_friction

    ``state`` (2 n): q, qdot; ``tau_friction`` (n, N m): friction_torque of qdot. The
    coefficients (b, c) are numeric parameter 0 of the context (2 n: b then c), so the trial
    runner can let them grow between trials."""

    def __init__(self, viscous, coulomb):
        super().__init__()
        n = self._n = len(viscous)
        self._state = self.DeclareVectorInputPort("state", 2 * n)
        self.DeclareNumericParameter(BasicVector(np.concatenate([viscous, coulomb])))
        self.DeclareVectorOutputPort(
            "tau_friction",
            n,
            self._calc,
            prerequisites_of_calc={
                self.input_port_ticket(self._state.get_index()),
                self.numeric_parameter_ticket(NumericParameterIndex(0)),
            },
        )

    def set_coefficients(self, context, viscous, coulomb) -> None:
        context.get_mutable_numeric_parameter(0).SetFromVector(np.concatenate([viscous, coulomb]))

    def _calc(self, context, output: BasicVector) -> None:
        bc = context.get_numeric_parameter(0).get_value()
        n = self._n
        output.SetFromVector(friction_torque(self._state.Eval(context)[n:], bc[:n], bc[n:]))
