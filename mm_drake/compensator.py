"""The on-line learning compensator: the network with its weights as continuous state (eq. 16)."""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from . import network
from .network import NetworkSpec


class NeuralCompensator(LeafSystem):
    """v = g(Z, Theta) with Z = (q21, q22, q21', q22', q21'', q22''), normalised as
    (Z - centre) / half_range, and Theta_dot = lambda_n (dv/dTheta)^T Delta_v (eq. 16).

    Input ports: ``state`` (10, the measured q, qdot), ``acceleration`` (2), ``delta_v`` (5).
    Output ports: ``v`` (5; depends on the weights, q2, q2dot and the acceleration, not on
    delta_v) and ``weights`` (Theta, the state). The forward pass is computed once per context
    in a cache entry shared by ``v`` and the weight derivatives.
    """

    def __init__(self, spec: NetworkSpec, theta0, learning_rate: float,
                 centre=None, half_range=None):
        super().__init__()
        self._spec = spec
        self._rate = float(learning_rate)
        self._centre = np.zeros(6) if centre is None else np.asarray(centre, dtype=float)
        self._scale = 1.0 / (np.ones(6) if half_range is None else np.asarray(half_range, float))
        self._state = self.DeclareVectorInputPort("state", 10)
        self._accel = self.DeclareVectorInputPort("acceleration", 2)
        self._delta_v = self.DeclareVectorInputPort("delta_v", 5)
        weights = self.DeclareContinuousState(BasicVector(np.asarray(theta0, dtype=float)))
        self._forward = self.DeclareCacheEntry(
            "forward",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_forward),
            prerequisites_of_calc={self.xc_ticket(),
                                   self.input_port_ticket(self._state.get_index()),
                                   self.input_port_ticket(self._accel.get_index())})
        self.DeclareVectorOutputPort(
            "v", 5, lambda c, out: out.SetFromVector(self._forward.Eval(c)[0]),
            prerequisites_of_calc={self._forward.ticket()})
        self.DeclareStateOutputPort("weights", weights)

    @property
    def spec(self) -> NetworkSpec:
        return self._spec

    def inputs(self, context) -> np.ndarray:
        x = self._state.Eval(context)
        z = np.concatenate([x[3:5], x[8:10], self._accel.Eval(context)])
        return (z - self._centre) * self._scale

    def _calc_forward(self, context, value) -> None:
        theta = context.get_continuous_state_vector().CopyToVector()
        value.set_value(network.forward(self._spec, theta, self.inputs(context)))

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        theta = context.get_continuous_state_vector().CopyToVector()
        trace = self._forward.Eval(context)[1]
        derivatives.get_mutable_vector().SetFromVector(network.weight_rate(
            self._spec, theta, trace, self._delta_v.Eval(context), self._rate))
