"""The hybrid position/force controller of eq. (6) as a Drake LeafSystem."""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from . import control_law
from .control_law import Gains
from .parameters import ModelParameters


class HybridController(LeafSystem):
    """Modified computed torque on a nominal model, plus the compensating signal v (eq. 6).

    Input ports: ``state`` (10, the measured q, qdot), ``acceleration`` (2, the estimate of
    q21'', q22''), ``lambda`` (3, the measured force), ``v`` (5, optional: zero when
    unconnected), and the reference ``q2_desired``, ``q2dot_desired``, ``q2ddot_desired`` (2 each),
    ``lambda_desired`` (3).

    Output ports:
      - ``tau`` (5): with ``implicit_force_loop`` (the default), tau_ff = tau0 + G lambda_d, for a
        plant that applies tau_ff - G lambda with the force of the same instant (connect
        ``force_gain`` to the plant's input of that name); otherwise the whole law
        tau0 + G (lambda_d - lambda) on the measured ``lambda`` (e.g. from a force-sensor model).
      - ``force_gain`` (15): G (5x3, row-major).
      - ``delta_v`` (5): the control error of eq. (7), from the estimated acceleration and the
        measured force.

    ``params`` is the controller's model (the paper's nominal, Table I "Estimated"); the true
    parameters never reach it. Its reduced model M~, h~ at (q2, q2dot) is computed once per
    context in a cache entry.
    """

    def __init__(self, params: ModelParameters, gains: Gains, implicit_force_loop: bool = True):
        super().__init__()
        self._params, self._gains = params, gains
        self._implicit = implicit_force_loop
        self._state = self.DeclareVectorInputPort("state", 10)
        self._accel = self.DeclareVectorInputPort("acceleration", 2)
        self._lambda = self.DeclareVectorInputPort("lambda", 3)
        self._v = self.DeclareVectorInputPort("v", 5)
        self._q2_d = self.DeclareVectorInputPort("q2_desired", 2)
        self._q2dot_d = self.DeclareVectorInputPort("q2dot_desired", 2)
        self._q2ddot_d = self.DeclareVectorInputPort("q2ddot_desired", 2)
        self._lambda_d = self.DeclareVectorInputPort("lambda_desired", 3)

        def ticket(port):
            return self.input_port_ticket(port.get_index())
        self._model = self.DeclareCacheEntry(
            "reduced_model",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_model),
            prerequisites_of_calc={ticket(self._state)})
        reference = {ticket(p) for p in (self._q2_d, self._q2dot_d, self._q2ddot_d)}
        command_needs = {self._model.ticket(), ticket(self._v), ticket(self._lambda_d)} | reference
        if not implicit_force_loop:
            command_needs.add(ticket(self._lambda))
        self._command = self.DeclareCacheEntry(
            "command",
            ValueProducer(allocate=AbstractValue.Make(np.zeros(20)).Clone,
                          calc=self._calc_command),
            prerequisites_of_calc=command_needs)
        self.DeclareVectorOutputPort(
            "tau", 5, lambda c, out: out.SetFromVector(self._command.Eval(c)[:5]),
            prerequisites_of_calc={self._command.ticket()})
        self.DeclareVectorOutputPort(
            "force_gain", 15, lambda c, out: out.SetFromVector(self._command.Eval(c)[5:]),
            prerequisites_of_calc={self._command.ticket()})
        self.DeclareVectorOutputPort(
            "delta_v", 5, self._calc_delta_v,
            prerequisites_of_calc={self._model.ticket(), ticket(self._accel),
                                   ticket(self._lambda), ticket(self._lambda_d)} | reference)

    def _q2(self, context):
        x = self._state.Eval(context)
        return x[3:5], x[8:10]

    def _calc_model(self, context, value) -> None:
        value.set_value(control_law.reduced_model(*self._q2(context), self._params))

    def _calc_command(self, context, value) -> None:
        model = self._model.Eval(context)
        q2, q2dot = self._q2(context)
        v = self._v.Eval(context) if self._v.HasValue(context) else np.zeros(5)
        a = control_law.commanded_acceleration(
            model, self._gains, q2, q2dot, self._q2_d.Eval(context), self._q2dot_d.Eval(context),
            self._q2ddot_d.Eval(context), v)
        lambda_d = self._lambda_d.Eval(context)
        tau, G = control_law.torque_and_force_gain(model, self._gains, a, lambda_d)
        if not self._implicit:
            tau = tau - G @ self._lambda.Eval(context)
        value.set_value(np.concatenate([tau, G.reshape(-1)]))

    def _calc_delta_v(self, context, output: BasicVector) -> None:
        q2, q2dot = self._q2(context)
        output.SetFromVector(control_law.control_error(
            self._model.Eval(context), self._gains, q2, q2dot, self._accel.Eval(context),
            self._q2_d.Eval(context), self._q2dot_d.Eval(context), self._q2ddot_d.Eval(context),
            self._lambda.Eval(context), self._lambda_d.Eval(context)))
