"""The hybrid position/force controller of eq. (6) as a Drake LeafSystem."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from . import control_law
from .constrained import apply_force_gain
from .control_law import Gains
from .dynamics import parameter_constants
from .layout import PAPER, REFERENCE, STATE
from .parameters import ModelParameters


class HybridController(LeafSystem):
    """Modified computed torque on a nominal model, plus the compensating signal v (eq. 6).

    .. pydrake_system::

        name: HybridController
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

    - ``state`` (10): the measured q (rad), qdot (rad/s), laid out as layout.STATE.
    - ``acceleration`` (2): the estimate of q21'', q22'' (rad/s^2).
    - ``lambda`` (3): the measured force (N, N, N m).
    - ``v`` (5, optional): the compensating signal (rad/s^2); zero when unconnected.
    - ``reference`` (9): q2^d, q2dot^d, q2ddot^d, lambda^d, laid out as layout.REFERENCE.
    - ``tau`` (5, N m): with ``implicit_force_loop`` (the default), tau_ff = tau0 + G lambda_d,
      for a plant that applies tau_ff - G lambda with the force of the same instant (connect
      ``force_gain`` to the plant's input of that name); otherwise the whole law
      tau0 + G (lambda_d - lambda) on the measured ``lambda`` (e.g. from a force-sensor model).
    - ``force_gain`` (15): G (5x3, row-major).
    - ``delta_v`` (5, rad/s^2): the control error of eq. (7), from the estimated acceleration
      and the measured force.

    ``params`` is the controller's model (the paper's nominal, Table I "Estimated"); the true
    parameters never reach it. Its reduced model M~, h~ at (q2, q2dot) is computed once per
    context in a cache entry; G depends on that model only. The arithmetic is control_law's
    (reduced_terms, torque_terms, force_gain_terms, control_error_terms).
    """

    def __init__(self, params: ModelParameters, gains: Gains, implicit_force_loop: bool = True):
        super().__init__()
        self._implicit = implicit_force_loop
        self._state = self.DeclareVectorInputPort("state", PAPER.state)
        self._accel = self.DeclareVectorInputPort("acceleration", PAPER.independent)
        self._lambda = self.DeclareVectorInputPort("lambda", PAPER.constraints)
        self._v = self.DeclareVectorInputPort("v", PAPER.joints)
        self._reference = self.DeclareVectorInputPort("reference", PAPER.reference)

        def ticket(port):
            return self.input_port_ticket(port.get_index())
        self._constants = parameter_constants(params)
        self._gain_constants = control_law.gain_constants(gains)
        self._model = self.DeclareCacheEntry(
            "reduced_model",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_model),
            prerequisites_of_calc={ticket(self._state)})
        reference = ticket(self._reference)
        tau_needs = {self._model.ticket(), ticket(self._v), reference}
        if not implicit_force_loop:
            tau_needs.add(ticket(self._lambda))
        self.DeclareVectorOutputPort("tau", PAPER.joints, self._calc_tau, prerequisites_of_calc=tau_needs)
        self.DeclareVectorOutputPort("force_gain", PAPER.force_gain, self._calc_force_gain,
                                     prerequisites_of_calc={self._model.ticket()})
        self.DeclareVectorOutputPort(
            "delta_v", PAPER.joints, self._calc_delta_v,
            prerequisites_of_calc={self._model.ticket(), ticket(self._accel),
                                   ticket(self._lambda), reference})

    def _calc_model(self, context, value) -> None:
        """(q2, q2dot, reduced_terms(q2, q2dot), G)."""
        x = self._state.Eval(context)
        q2, q2dot = x[STATE.q2].tolist(), x[STATE.q2dot].tolist()
        model = control_law.reduced_terms(q2, q2dot, self._constants)
        value.set_value((q2, q2dot, model,
                         control_law.force_gain_terms(model, self._gain_constants)))

    def _calc_tau(self, context, output: BasicVector) -> None:
        q2, q2dot, model, G = self._model.Eval(context)
        port = self._v
        v = port.Eval(context).tolist() if port.HasValue(context) else (0.0,) * PAPER.joints
        r = self._reference.Eval(context).tolist()
        tau = control_law.torque_terms(model, self._gain_constants, q2, q2dot, r[REFERENCE.q2],
                                       r[REFERENCE.q2dot], r[REFERENCE.q2ddot], v,
                                       r[REFERENCE.lambda_])
        if not self._implicit:
            tau = apply_force_gain(tau, G, self._lambda.Eval(context).tolist())
        output.SetFromVector(tau)

    def _calc_force_gain(self, context, output: BasicVector) -> None:
        output.SetFromVector(self._model.Eval(context)[3])

    def _calc_delta_v(self, context, output: BasicVector) -> None:
        q2, q2dot, model, _ = self._model.Eval(context)
        r = self._reference.Eval(context).tolist()
        output.SetFromVector(control_law.control_error_terms(
            model, self._gain_constants, q2, q2dot, self._accel.Eval(context).tolist(),
            r[REFERENCE.q2], r[REFERENCE.q2dot], r[REFERENCE.q2ddot],
            self._lambda.Eval(context).tolist(), r[REFERENCE.lambda_]))
