"""The plant and the controller of any planar team (mm_drake.team.PlanarTeam) as Drake systems:
the same blocks as TwoArmPlant and HybridController, sized from the team, on the compiled
equations of mm_drake.closed_chain."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (BasicVector, LeafSystem, NumericParameterIndex,
                                       ValueProducer)

from . import closed_chain
from .layout import reference_layout, solution_layout
from .team import PlanarTeam


class ReducedModel(NamedTuple):
    """The controller's cached model at (q2, q2dot): eq. (3) and G of eq. (6)."""
    q2: np.ndarray
    q2dot: np.ndarray
    M_reduced: np.ndarray
    h_reduced: np.ndarray
    D: np.ndarray
    J1: np.ndarray
    G: np.ndarray


class CooperativePlant(LeafSystem):
    """N planar arms rigidly holding one object: n joints, m closure constraints.

    .. pydrake_system::

        name: CooperativePlant
        input_ports:
        - tau
        - force_gain (optional)
        output_ports:
        - state
        - lambda
        - qddot
        - constraint_residual
        - tau_applied

    State (2 n, continuous): q (rad), then qdot (rad/s). Numeric parameter 0: the true arms'
    link-pair coefficients and gravity (planar.pack_parameters), so a scenario changes them in
    the Context. Ports as TwoArmPlant's, sized n (tau, qddot, tau_applied), m (lambda,
    constraint_residual) and n m (force_gain, row-major). qddot and lambda come from one KKT
    solve per context (closed_chain.kkt_solution with the force law folded in), cached; drift is
    stabilised by Baumgarte's method at the rate ``stabilization`` (1/s).
    """

    def __init__(self, team: PlanarTeam, params=None, stabilization: float = 20.0):
        super().__init__()
        self._team = team
        sizes = team.sizes
        n, m = sizes.joints, sizes.constraints
        self._layout = solution_layout(sizes)
        self._stabilization = float(stabilization)
        self._no_gain = np.zeros((n, m))
        self._tau = self.DeclareVectorInputPort("tau", n)
        self._force_gain = self.DeclareVectorInputPort("force_gain", sizes.force_gain)
        params = team.true_parameters if params is None else params
        self._params = NumericParameterIndex(self.DeclareNumericParameter(
            BasicVector(np.asarray(params, float))))
        state = self.DeclareContinuousState(n, n, 0)
        self._solution = self.DeclareCacheEntry(
            "solution",
            ValueProducer(allocate=AbstractValue.Make(np.zeros(self._layout.size)).Clone,
                          calc=self._solve),
            prerequisites_of_calc={self.xc_ticket(),
                                   self.input_port_ticket(self._tau.get_index()),
                                   self.input_port_ticket(self._force_gain.get_index()),
                                   self.numeric_parameter_ticket(self._params)})
        solved = {self._solution.ticket()}
        self.DeclareStateOutputPort("state", state)
        self.DeclareVectorOutputPort("lambda", m, self._output(self._layout.lambda_),
                                     prerequisites_of_calc=solved)
        self.DeclareVectorOutputPort("qddot", n, self._output(self._layout.qddot),
                                     prerequisites_of_calc=solved)
        self.DeclareVectorOutputPort("constraint_residual", m, self._calc_residual,
                                     prerequisites_of_calc={self.xc_ticket()})
        self.DeclareVectorOutputPort("tau_applied", n, self._output(self._layout.tau_applied),
                                     prerequisites_of_calc=solved)

    @property
    def team(self) -> PlanarTeam:
        return self._team

    def parameters(self, context) -> np.ndarray:
        return context.get_numeric_parameter(self._params).CopyToVector()

    def set_parameters(self, context, params) -> None:
        context.get_mutable_numeric_parameter(self._params).SetFromVector(params)

    def SetPose(self, context, q, qdot=None) -> None:
        qdot = np.zeros(self._team.sizes.joints) if qdot is None else qdot
        context.SetContinuousState(np.concatenate([q, qdot]))

    def _solve(self, context, value) -> None:
        n = self._team.sizes.joints
        x = context.get_continuous_state_vector().CopyToVector()
        q, qdot = x[:n], x[n:]
        tau = self._tau.Eval(context)
        port = self._force_gain
        G = (port.Eval(context).reshape(n, -1) if port.HasValue(context) else self._no_gain)
        params = context.get_numeric_parameter(self._params).get_value()
        solution = self._team.plant_solution(q, qdot, tau, G, params, self._stabilization)
        lam = solution[n:]
        value.set_value(np.concatenate([solution[:n], lam, tau - G @ lam, qdot, solution[:n]]))

    def _output(self, part: slice):
        def calc(context, output: BasicVector) -> None:
            output.SetFromVector(self._solution.Eval(context)[part])
        return calc

    def _calc_residual(self, context, output: BasicVector) -> None:
        n = self._team.sizes.joints
        output.SetFromVector(self._team.residual(
            context.get_continuous_state_vector().CopyToVector()[:n]))

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        derivatives.get_mutable_vector().SetFromVector(
            self._solution.Eval(context)[self._layout.derivatives])


class CooperativeController(LeafSystem):
    """Eq. (6) on the team's nominal model, plus the compensating signal v.

    .. pydrake_system::

        name: CooperativeController
        input_ports:
        - state
        - acceleration
        - lambda
        - v (optional)
        - reference
        output_ports:
        - tau
        - force_gain
        - delta_v

    Ports as HybridController's, sized from the team: ``state`` (2 n), ``acceleration`` (k,
    the estimate of q2''), ``lambda`` (m), ``v`` (n, x order: dependent joints first),
    ``reference`` (3 k + m, layout.reference_layout), ``tau`` (n, N m), ``force_gain`` (n m,
    row-major), ``delta_v`` (n, x order). The reduced model M~, h~ at (q2, q2dot) is computed
    once per context (a cache entry) at the closed pose Q(0, q2), found by Newton's method from
    the last pose it found (reset by `reset_guess` at each trial's start).
    """

    def __init__(self, team: PlanarTeam, gains, params=None, implicit_force_loop: bool = True):
        super().__init__()
        self._team = team
        sizes = team.sizes
        n, m, k = sizes.joints, sizes.constraints, sizes.independent
        self._implicit = implicit_force_loop
        self._params = np.asarray(team.nominal_parameters if params is None else params, float)
        self._kp, self._kv, self._kf = (np.asarray(g, float) for g in (gains.kp, gains.kv,
                                                                        gains.kf))
        self._independent = np.array(team.independent, np.int64)
        self._dependent = np.array(team.dependent, np.int64)
        self._q2 = np.array(team.q2_state)
        self._q2dot = np.array(team.q2dot_state)
        self._reference_layout = reference_layout(sizes)
        self.reset_guess()
        self._state = self.DeclareVectorInputPort("state", sizes.state)
        self._accel = self.DeclareVectorInputPort("acceleration", k)
        self._lambda = self.DeclareVectorInputPort("lambda", m)
        self._v = self.DeclareVectorInputPort("v", n)
        self._reference = self.DeclareVectorInputPort("reference", sizes.reference)
        self._zero_v = np.zeros(n)

        def ticket(port):
            return self.input_port_ticket(port.get_index())
        self._model = self.DeclareCacheEntry(
            "reduced_model",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_model),
            prerequisites_of_calc={ticket(self._state)})
        reference = ticket(self._reference)
        tau_needs = {self._model.ticket(), ticket(self._v), reference}
        if not implicit_force_loop:
            tau_needs.add(ticket(self._lambda))
        self.DeclareVectorOutputPort("tau", n, self._calc_tau, prerequisites_of_calc=tau_needs)
        self.DeclareVectorOutputPort("force_gain", sizes.force_gain, self._calc_force_gain,
                                     prerequisites_of_calc={self._model.ticket()})
        self.DeclareVectorOutputPort(
            "delta_v", n, self._calc_delta_v,
            prerequisites_of_calc={self._model.ticket(), ticket(self._accel),
                                   ticket(self._lambda), reference})

    def reset_guess(self, q=None) -> None:
        """Newton's next first guess: q, or the team's start pose."""
        self._guess = np.array(self._team.start if q is None else q, float)

    def _calc_model(self, context, value) -> None:
        x = self._state.Eval(context)
        q2, q2dot = x[self._q2], x[self._q2dot]
        q = self._team.solve_closure(q2, self._guess)
        self._guess = q
        Mr, hr, D, J1 = self._team.manifold_model(q, q2dot, self._params)
        G = closed_chain.force_gain(D, J1, self._dependent, self._independent, self._kf)
        value.set_value(ReducedModel(q2, q2dot, Mr, hr, D, J1, G))

    def _split_reference(self, context):
        r = self._reference.Eval(context)
        layout = self._reference_layout
        return r[layout.q2], r[layout.q2dot], r[layout.q2ddot], r[layout.lambda_]

    def _calc_tau(self, context, output: BasicVector) -> None:
        q2, q2dot, Mr, hr, D, J1, G = self._model.Eval(context)
        port = self._v
        v = port.Eval(context) if port.HasValue(context) else self._zero_v
        q2_d, q2dot_d, q2ddot_d, lambda_d = self._split_reference(context)
        tau = closed_chain.torque(Mr, hr, D, J1, self._dependent, self._independent, self._kp,
                                  self._kv, self._kf, q2, q2dot, q2_d, q2dot_d, q2ddot_d,
                                  lambda_d, np.asarray(v, float))
        if not self._implicit:
            tau = tau - G @ self._lambda.Eval(context)
        output.SetFromVector(tau)

    def _calc_force_gain(self, context, output: BasicVector) -> None:
        output.SetFromVector(self._model.Eval(context).G.reshape(-1))

    def _calc_delta_v(self, context, output: BasicVector) -> None:
        q2, q2dot, Mr, hr, D, J1, G = self._model.Eval(context)
        q2_d, q2dot_d, q2ddot_d, lambda_d = self._split_reference(context)
        output.SetFromVector(closed_chain.control_error(
            Mr, J1, self._team.sizes.constraints, self._kp, self._kv, self._kf, q2, q2dot,
            self._accel.Eval(context), q2_d, q2dot_d, q2ddot_d, self._lambda.Eval(context),
            lambda_d))
