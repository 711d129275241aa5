"""The two-arm closed chain as a Drake LeafSystem (Appendix G dynamics, eq. 17)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (BasicVector, LeafSystem, NumericParameterIndex,
                                       ValueProducer)

from . import kinematics
from .constrained import closed_chain_solution
from .dynamics import parameter_constants
from .layout import PAPER, SOLUTION, STATE
from .parameters import ModelParameters


class TwoArmPlant(LeafSystem):
    """Two planar arms rigidly holding a common link: 5 joints, 3 closure constraints.

    .. pydrake_system::

        name: TwoArmPlant
        input_ports:
        - tau
        - force_gain (optional)
        output_ports:
        - state
        - lambda
        - qddot
        - constraint_residual
        - tau_applied

    State (10, continuous): q = (q11, q12, q13, q21, q22) in rad, then qdot in rad/s
    (layout.STATE). Numeric parameter 0: the lumped constants c1..c6, c4..c6 of the true arms
    (dynamics.parameter_constants, kg m^2), so a scenario changes them in the Context.

    - ``tau`` (5): joint torques tau_ff, N m.
    - ``force_gain`` (15, optional): the 5x3 gain G of an affine force law, row-major. The
      torque applied is then tau = tau_ff - G lambda with lambda at the same instant; a
      controller tau = tau0 + G (lambda_d - lambda) sends tau_ff = tau0 + G lambda_d. The plant
      solves tau and lambda together, [M, J^T + G; J, 0], so the force loop is closed exactly,
      with no delay and no algebraic loop in the diagram. Unconnected: G = 0.
    - ``state`` (10): q, qdot.
    - ``lambda`` (3): the Lagrange multipliers of phi1..phi3 (N, N, N m); f = J^T lambda.
    - ``qddot`` (5): joint accelerations, rad/s^2.
    - ``constraint_residual`` (3): phi(q) (m, m, rad).
    - ``tau_applied`` (5): the torque the joints receive, tau_ff - G lambda, N m.

    qddot and lambda come from one KKT solve per context (constrained.closed_chain_solution),
    cached (layout.SOLUTION) and shared by the outputs and the derivatives. Drift is stabilised
    by Baumgarte's method (``stabilization`` = a, 1/s): the constraint is imposed at acceleration
    level as phi'' + 2 a phi' + a^2 phi = 0. It keeps the 10-state ODE that Drake's explicit
    integrators take as it is and pulls integration drift back at the rate a, so phi stays at
    the level of one step's error; the exact solution, which has phi = 0, is not changed.
    """

    def __init__(self, params: ModelParameters, stabilization: float = 20.0):
        super().__init__()
        self._stabilization = float(stabilization)
        n, m = PAPER.joints, PAPER.constraints
        self._tau = self.DeclareVectorInputPort("tau", n)
        self._force_gain = self.DeclareVectorInputPort("force_gain", PAPER.force_gain)
        self._constants = NumericParameterIndex(self.DeclareNumericParameter(
            BasicVector(np.array(parameter_constants(params)))))
        state = self.DeclareContinuousState(n, n, 0)
        inputs = {self.input_port_ticket(self._tau.get_index()),
                  self.input_port_ticket(self._force_gain.get_index()),
                  self.numeric_parameter_ticket(self._constants)}
        self._solution = self.DeclareCacheEntry(
            "solution",
            ValueProducer(allocate=AbstractValue.Make([0.0] * SOLUTION.size).Clone,
                          calc=self._solve),
            prerequisites_of_calc={self.xc_ticket()} | inputs)
        solved = {self._solution.ticket()}
        self.DeclareStateOutputPort("state", state)
        self.DeclareVectorOutputPort("lambda", m, self._output(SOLUTION.lambda_),
                                     prerequisites_of_calc=solved)
        self.DeclareVectorOutputPort("qddot", n, self._output(SOLUTION.qddot),
                                     prerequisites_of_calc=solved)
        self.DeclareVectorOutputPort(
            "constraint_residual", m, self._calc_residual,
            prerequisites_of_calc={self.xc_ticket()})
        self.DeclareVectorOutputPort("tau_applied", n, self._output(SOLUTION.tau_applied),
                                     prerequisites_of_calc=solved)

    def parameters(self, context) -> ModelParameters:
        """The true parameters in this plant's context."""
        c = context.get_numeric_parameter(self._constants).get_value()
        return ModelParameters.from_lists(c[:6], c[6:])

    def set_parameters(self, context, params: ModelParameters) -> None:
        """Sets the true parameters in this plant's context (e.g. a payload from a trial on)."""
        context.get_mutable_numeric_parameter(self._constants).SetFromVector(
            parameter_constants(params))

    def SetPose(self, context, q, qdot=None) -> None:
        """Sets q (and qdot, zero by default) in this plant's context."""
        qdot = np.zeros(PAPER.joints) if qdot is None else qdot
        context.SetContinuousState(np.concatenate([q, qdot]))

    def _solve(self, context, value) -> None:
        """qddot, lambda, tau_applied, then the state derivative (qdot, qddot): one list of
        floats laid out as layout.SOLUTION."""
        x = context.get_continuous_state_vector().get_value().tolist()
        tau = self._tau.Eval(context).tolist()
        port = self._force_gain
        gain = port.Eval(context).tolist() if port.HasValue(context) else None
        constants = tuple(context.get_numeric_parameter(self._constants).get_value().tolist())
        qdot = x[STATE.qdot]
        solution = closed_chain_solution(x[STATE.q], qdot, tau, gain, constants,
                                         self._stabilization)
        value.set_value(solution + qdot + solution[SOLUTION.qddot])

    def _output(self, part: slice):
        def calc(context, output: BasicVector) -> None:
            output.SetFromVector(self._solution.Eval(context)[part])
        return calc

    def _calc_residual(self, context, output: BasicVector) -> None:
        q = context.get_continuous_state_vector().get_value()[STATE.q].tolist()
        output.SetFromVector(kinematics.constraint_values(q))

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        derivatives.get_mutable_vector().SetFromVector(
            self._solution.Eval(context)[SOLUTION.derivatives])
