"""The two-arm closed chain as a Drake LeafSystem (Appendix G dynamics, eq. 17)."""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from . import kinematics
from .constrained import closed_chain_solution
from .dynamics import parameter_constants
from .parameters import ModelParameters


class TwoArmPlant(LeafSystem):
    """Two planar arms rigidly holding a common link: 5 joints, 3 closure constraints.

    State (10, continuous): q = (q11, q12, q13, q21, q22) in rad, then qdot in rad/s.

    Input ports:
      - ``tau`` (5): joint torques tau_ff, N m.
      - ``force_gain`` (15, optional): the 5x3 gain G of an affine force law, row-major. The
        torque applied is then tau = tau_ff - G lambda with lambda at the same instant; a
        controller tau = tau0 + G (lambda_d - lambda) sends tau_ff = tau0 + G lambda_d. The
        plant solves tau and lambda together, [M, J^T + G; J, 0], so the force loop is closed
        exactly, with no delay and no algebraic loop in the diagram. Unconnected: G = 0.

    Output ports:
      - ``state`` (10): q, qdot.
      - ``lambda`` (3): the Lagrange multipliers of phi1..phi3 (N, N, N m); f = J^T lambda.
      - ``qddot`` (5): joint accelerations, rad/s^2.
      - ``constraint_residual`` (3): phi(q) (m, m, rad).
      - ``tau_applied`` (5): the torque the joints receive, tau_ff - G lambda.

    qddot and lambda come from one KKT solve per context (constrained.closed_chain_solution,
    the solve of constrained.constrained_dynamics in scalar code), cached and shared by the
    outputs and the derivatives. Drift is stabilised by Baumgarte's method (``stabilization`` =
    a, 1/s): the constraint is imposed at acceleration level as phi'' + 2 a phi' + a^2 phi = 0.
    It keeps the 10-state ODE that Drake's explicit integrators take as it is, costs nothing,
    and pulls integration drift back at a rate a, so phi stays at the level of one step's
    error; the exact solution, which has phi = 0, is not changed.
    """

    def __init__(self, params: ModelParameters, stabilization: float = 20.0):
        super().__init__()
        self._params = params
        self._constants = parameter_constants(params)
        self._stabilization = float(stabilization)
        self._tau = self.DeclareVectorInputPort("tau", 5)
        self._force_gain = self.DeclareVectorInputPort("force_gain", 15)
        state = self.DeclareContinuousState(5, 5, 0)
        inputs = {self.input_port_ticket(self._tau.get_index()),
                  self.input_port_ticket(self._force_gain.get_index())}
        self._solution = self.DeclareCacheEntry(
            "qddot_lambda_tau",
            ValueProducer(allocate=AbstractValue.Make([0.0] * 23).Clone, calc=self._solve),
            prerequisites_of_calc={self.xc_ticket()} | inputs)
        solved = {self._solution.ticket()}
        self.DeclareStateOutputPort("state", state)
        self.DeclareVectorOutputPort("lambda", 3, self._output(5, 8), prerequisites_of_calc=solved)
        self.DeclareVectorOutputPort("qddot", 5, self._output(0, 5), prerequisites_of_calc=solved)
        self.DeclareVectorOutputPort(
            "constraint_residual", 3, self._calc_residual,
            prerequisites_of_calc={self.xc_ticket()})
        self.DeclareVectorOutputPort(
            "tau_applied", 5, self._output(8, 13), prerequisites_of_calc=solved)

    @property
    def params(self) -> ModelParameters:
        return self._params

    def set_parameters(self, params: ModelParameters) -> None:
        """Changes the true parameters between trials (a payload scenario). Not during a
        simulation: the cached solution would not know."""
        self._params = params
        self._constants = parameter_constants(params)

    def SetPose(self, context, q, qdot=None) -> None:
        """Sets q (and qdot, zero by default) in this plant's context."""
        qdot = np.zeros(5) if qdot is None else qdot
        context.SetContinuousState(np.concatenate([q, qdot]))

    def _solve(self, context, value) -> None:
        """qddot (5), lambda (3), tau_applied (5), then the state derivative (qdot, qddot),
        as one list of 23 floats."""
        x = context.get_continuous_state_vector().get_value().tolist()
        tau = self._tau.Eval(context).tolist()
        port = self._force_gain
        gain = port.Eval(context).tolist() if port.HasValue(context) else None
        qdot = x[5:]
        solution = closed_chain_solution(x[:5], qdot, tau, gain, self._constants,
                                         self._stabilization)
        value.set_value(solution + qdot + solution[:5])

    def _output(self, start: int, stop: int):
        def calc(context, output: BasicVector) -> None:
            output.SetFromVector(self._solution.Eval(context)[start:stop])
        return calc

    def _calc_residual(self, context, output: BasicVector) -> None:
        q = context.get_continuous_state_vector().get_value()[:5].tolist()
        output.SetFromVector(kinematics.constraint_values(q))

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        derivatives.get_mutable_vector().SetFromVector(self._solution.Eval(context)[13:])
