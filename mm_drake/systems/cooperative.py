"""The plant and the controller of a cooperative system (mm_drake.teams.planar: the paper's pair in
Appendix G's closed form, or a planar team from a description) as Drake systems, sized from the
team, on the compiled equations of mm_drake.chain.closed_chain."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex, ValueProducer

from ..chain import closed_chain
from ..core.layout import solution_layout
from ..teams.planar import Team


class Control(NamedTuple):
    """The controller's cached evaluation at the state x: eq. (6) as tau_ff and G, and what
    eq. (7) needs of the reduced model (M~, J1)."""

    tau: np.ndarray
    G: np.ndarray
    M_reduced: np.ndarray
    J1: np.ndarray
    x: np.ndarray
    r: np.ndarray  # the reference it was evaluated at (eq. 7 reads it too)


class CooperativePlant(LeafSystem):
    """Arms rigidly holding one object: n joints, m closure constraints (the paper's pair: 5 and
    3).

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

    State (2 n, continuous): q (rad), then qdot (rad/s); in the default context `start` (the
    team's start pose when not given: mm_drake.diagram.build_diagram gives the task's) at
    rest. Numeric parameter 0: the true
    parameters (the paper's lumped constants c1..c6, c4..c6; a team's link-pair coefficients
    and gravity, planar.pack_parameters), so a scenario changes them in the Context.

    - ``tau`` (n): joint torques tau_ff, N m.
    - ``force_gain`` (n m, optional): the gain G of an affine force law, row-major. The torque
      applied is then tau = tau_ff - G lambda with lambda at the same instant; a controller
      tau = tau0 + G (lambda_d - lambda) sends tau_ff = tau0 + G lambda_d. The plant solves tau
      and lambda together, [M, J^T + G; J, 0], so the force loop is closed exactly, with no
      delay and no algebraic loop in the diagram (as MultibodyPlant does for implicit PD
      actuators). Unconnected: G = 0.
    - ``state`` (2 n): q, qdot.
    - ``lambda`` (m): the Lagrange multipliers of phi (N, N, N m per grasp); f = J^T lambda.
    - ``qddot`` (n): joint accelerations, rad/s^2.
    - ``constraint_residual`` (m): phi(q) (m, m, rad per grasp).
    - ``tau_applied`` (n): the torque the joints receive, tau_ff - G lambda, N m.

    qddot and lambda come from one KKT solve per context (closed_chain.kkt_solution), cached and
    shared by the outputs and the derivatives. Drift is stabilised by Baumgarte's method
    (``stabilization`` = a, 1/s): the constraint is imposed at acceleration level as
    phi'' + 2 a phi' + a^2 phi = 0. It keeps the ODE that Drake's explicit integrators take and
    pulls integration drift back at the rate a; the exact solution, which has phi = 0, is not
    changed.
    """

    def __init__(self, team: Team, params=None, stabilization: float = 20.0, start=None):
        super().__init__()
        self._team = team
        sizes = team.sizes
        n, m = sizes.joints, sizes.constraints
        self._layout = solution_layout(sizes)
        self._stabilization = float(stabilization)
        self._no_gain = np.zeros((n, m))
        self._gain_connected = False
        self._tau = self.DeclareVectorInputPort("tau", n)
        self._force_gain = self.DeclareVectorInputPort("force_gain", sizes.force_gain)
        params = team.true_parameters if params is None else params
        self._params = NumericParameterIndex(
            self.DeclareNumericParameter(BasicVector(np.asarray(params, float)))
        )
        start = np.asarray(team.start if start is None else start, float).reshape(n)
        state = self.DeclareContinuousState(
            BasicVector(np.concatenate([start, np.zeros(n)])), n, n, 0
        )
        self._solution = self.DeclareCacheEntry(
            "solution",
            ValueProducer(
                allocate=AbstractValue.Make(np.zeros(self._layout.size)).Clone, calc=self._solve
            ),
            prerequisites_of_calc={
                self.xc_ticket(),
                self.input_port_ticket(self._tau.get_index()),
                self.input_port_ticket(self._force_gain.get_index()),
                self.numeric_parameter_ticket(self._params),
            },
        )
        solved = {self._solution.ticket()}
        self.DeclareStateOutputPort("state", state)
        self.DeclareVectorOutputPort(
            "lambda", m, self._output(self._layout.lambda_), prerequisites_of_calc=solved
        )
        self.DeclareVectorOutputPort(
            "qddot", n, self._output(self._layout.qddot), prerequisites_of_calc=solved
        )
        self.DeclareVectorOutputPort(
            "constraint_residual", m, self._calc_residual, prerequisites_of_calc={self.xc_ticket()}
        )
        self.DeclareVectorOutputPort(
            "tau_applied", n, self._output(self._layout.tau_applied), prerequisites_of_calc=solved
        )

    @property
    def team(self) -> Team:
        return self._team

    def parameters(self, context) -> np.ndarray:
        return context.get_numeric_parameter(self._params).CopyToVector()

    def set_parameters(self, context, params) -> None:
        context.get_mutable_numeric_parameter(self._params).SetFromVector(params)

    def SetPose(self, context, q, qdot=None) -> None:
        qdot = np.zeros(self._team.sizes.joints) if qdot is None else qdot
        context.SetContinuousState(np.concatenate([q, qdot]))

    def _solve(self, context, value) -> None:
        x = context.get_continuous_state_vector().get_value()
        port = self._force_gain
        G = (
            port.Eval(context).reshape(self._no_gain.shape)
            if self._gain_connected or port.HasValue(context)
            else self._no_gain
        )
        value.set_value(
            self._team.plant_outputs(
                x,
                self._tau.Eval(context),
                G,
                context.get_numeric_parameter(self._params).get_value(),
                self._stabilization,
            )
        )

    def set_connections(self, force_gain: bool) -> None:
        """Says whether the diagram connects ``force_gain`` (saves a check per evaluation)."""
        self._gain_connected = force_gain

    def _output(self, part: slice):
        def calc(context, output: BasicVector) -> None:
            output.SetFromVector(self._solution.Eval(context)[part])

        return calc

    def _calc_residual(self, context, output: BasicVector) -> None:
        n = self._team.sizes.joints
        output.SetFromVector(
            self._team.residual(context.get_continuous_state_vector().CopyToVector()[:n])
        )

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        derivatives.get_mutable_vector().SetFromVector(
            self._solution.Eval(context)[self._layout.derivatives]
        )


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

    - ``state`` (2 n): the measured q (rad), qdot (rad/s).
    - ``acceleration`` (k): the estimate of q2'' (rad/s^2).
    - ``lambda`` (m): the measured force.
    - ``v`` (n, optional): the compensating signal (rad/s^2, x order: dependent joints first);
      zero when unconnected.
    - ``reference`` (3 k + m): q2^d, q2dot^d, q2ddot^d, lambda^d (layout.reference_layout).
    - ``tau`` (n, N m): with ``implicit_force_loop`` (the default) tau_ff = tau0 + G lambda^d,
      for a plant that applies tau_ff - G lambda with the force of the same instant (connect
      ``force_gain`` to the plant's input of that name); otherwise the whole law
      tau0 + G (lambda^d - lambda) on the measured ``lambda`` (e.g. from a force sensor).
    - ``force_gain`` (n m): G, row-major.
    - ``delta_v`` (n, x order): the control error of eq. (7), from the estimated acceleration
      and the measured force.

    ``params`` is the controller's model (the nominal one: Table I "Estimated" for the paper);
    the true parameters never reach it. The reduced model M~, h~ at (q2, q2dot) is computed once
    per context (a cache entry) at the closed pose Q(0, q2): the paper's analytic inverse
    kinematics, or Newton's method from the last pose found (reset by `reset_guess` at each
    trial's start) for a team; G depends on that model only.
    """

    def __init__(self, team: Team, gains, params=None, implicit_force_loop: bool = True):
        super().__init__()
        self._team = team
        sizes = team.sizes
        n, m, k = sizes.joints, sizes.constraints, sizes.independent
        self._implicit = implicit_force_loop
        self._params = np.asarray(team.nominal_parameters if params is None else params, float)
        self._kp, self._kv, self._kf = (
            np.asarray(g, float) for g in (gains.kp, gains.kv, gains.kf)
        )
        self._gains = (self._kp, self._kv, self._kf)
        self._independent = np.array(team.independent, np.int64)
        self.reset_guess()
        self._state = self.DeclareVectorInputPort("state", sizes.state)
        self._accel = self.DeclareVectorInputPort("acceleration", k)
        self._lambda = self.DeclareVectorInputPort("lambda", m)
        self._v = self.DeclareVectorInputPort("v", n)
        self._reference = self.DeclareVectorInputPort("reference", sizes.reference)
        self._zero_v = np.zeros(n)
        self._v_connected = False

        def ticket(port):
            return self.input_port_ticket(port.get_index())

        self._control = self.DeclareCacheEntry(
            "control",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_control),
            prerequisites_of_calc={ticket(self._state), ticket(self._reference), ticket(self._v)},
        )
        control = self._control.ticket()
        tau_needs = {control} | (set() if implicit_force_loop else {ticket(self._lambda)})
        self.DeclareVectorOutputPort("tau", n, self._calc_tau, prerequisites_of_calc=tau_needs)
        self.DeclareVectorOutputPort(
            "force_gain", sizes.force_gain, self._calc_force_gain, prerequisites_of_calc={control}
        )
        self.DeclareVectorOutputPort(
            "delta_v",
            n,
            self._calc_delta_v,
            prerequisites_of_calc={control, ticket(self._accel), ticket(self._lambda)},
        )

    def reset_guess(self, q=None) -> None:
        """Newton's next first guess: q, or the team's start pose."""
        self._guess = np.array(self._team.start if q is None else q, float)

    def set_connections(self, v: bool) -> None:
        """Says whether the diagram connects ``v`` (saves a check per evaluation)."""
        self._v_connected = v

    def _calc_control(self, context, value) -> None:
        port = self._v
        v = port.Eval(context) if self._v_connected or port.HasValue(context) else self._zero_v
        x, r = self._state.Eval(context), self._reference.Eval(context)
        q, tau, G, Mr, J1 = self._team.controller_model(
            x, r, v, self._guess, self._params, self._gains
        )
        if q is not None:
            self._guess = q
        value.set_value(Control(tau, G, Mr, J1, x, r))

    def _calc_tau(self, context, output: BasicVector) -> None:
        control = self._control.Eval(context)
        if self._implicit:
            output.SetFromVector(control.tau)
        else:
            output.SetFromVector(control.tau - control.G @ self._lambda.Eval(context))

    def _calc_force_gain(self, context, output: BasicVector) -> None:
        output.SetFromVector(self._control.Eval(context).G.reshape(-1))

    def _calc_delta_v(self, context, output: BasicVector) -> None:
        control = self._control.Eval(context)
        output.SetFromVector(
            closed_chain.controller_error(
                control.M_reduced,
                control.J1,
                self._independent,
                self._kp,
                self._kv,
                self._kf,
                control.x,
                control.r,
                self._accel.Eval(context),
                self._lambda.Eval(context),
            )
        )
