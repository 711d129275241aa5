"""An on-line adaptive neural compensator with Lewis's tuning law and e-modification
(F. L. Lewis, A. Yesildirek, K. Liu, "Multilayer neural-net robot controller with guaranteed
tracking performance", IEEE TNN 1996), a baseline for the paper's network.

v = W^T [1; sigma(V^T [1; z])], sigma = tanh, with the error signal r = Delta_v (the control
error this structure measures; in Lewis's law it is the filtered tracking error):
    W' = F sigma_hat r^T - F sigma_hat' V^T xbar r^T - kappa F |r| W
    V' = G xbar (sigma_hat'^T W r)^T - kappa G |r| V
The e-modification terms (kappa) keep the weights bounded without persistent excitation. The
weights are continuous state and carry over from trial to trial.
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer


def lewis_sizes(hidden: int, inputs: int = 6, outputs: int = 5):
    return (inputs + 1) * hidden, (hidden + 1) * outputs


def lewis_forward(V, W, z):
    xbar = np.concatenate([[1.0], z])
    s = np.tanh(V.T @ xbar)
    sbar = np.concatenate([[1.0], s])
    return W.T @ sbar, (xbar, s, sbar)


def lewis_rates(V, W, trace, r, F: float, G: float, kappa: float):
    """(V', W') of the tuning law."""
    xbar, s, sbar = trace
    norm = np.linalg.norm(r)
    dsig = 1.0 - s * s                           # sigma' (diagonal)
    back = dsig * (W[1:] @ r)                    # sigma'^T W r (hidden,)
    W_rate = F * (np.outer(sbar, r) - np.outer(np.concatenate([[0.0], dsig * (V.T @ xbar)]), r)
                  - kappa * norm * W)
    V_rate = G * (np.outer(xbar, back) - kappa * norm * V)
    return V_rate, W_rate


class AdaptiveCompensator(LeafSystem):
    """Ports as NeuralCompensator: inputs ``state``, ``acceleration``, ``delta_v``; output ``v``
    (not depending on delta_v) and ``weights``."""

    def __init__(self, hidden: int, F: float, G: float, kappa: float, seed: int,
                 centre=None, half_range=None):
        super().__init__()
        self._hidden, self._F, self._G, self._kappa = hidden, F, G, kappa
        nV, nW = lewis_sizes(hidden)
        rng = np.random.default_rng(seed)
        V0 = rng.uniform(-1, 1, nV) * np.sqrt(6.0 / (7 + hidden))  # Glorot; W starts at zero
        self._nV = nV
        self._centre = np.zeros(6) if centre is None else np.asarray(centre, float)
        self._scale = 1.0 / (np.ones(6) if half_range is None else np.asarray(half_range, float))
        self._state = self.DeclareVectorInputPort("state", 10)
        self._accel = self.DeclareVectorInputPort("acceleration", 2)
        self._delta_v = self.DeclareVectorInputPort("delta_v", 5)
        weights = self.DeclareContinuousState(BasicVector(np.concatenate([V0, np.zeros(nW)])))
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

    def _split(self, theta):
        return (theta[:self._nV].reshape(7, self._hidden),
                theta[self._nV:].reshape(self._hidden + 1, 5))

    def _calc_forward(self, context, value) -> None:
        x = self._state.Eval(context)
        z = (np.concatenate([x[3:5], x[8:10], self._accel.Eval(context)]) - self._centre) \
            * self._scale
        V, W = self._split(context.get_continuous_state_vector().CopyToVector())
        value.set_value(lewis_forward(V, W, z))

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        V, W = self._split(context.get_continuous_state_vector().CopyToVector())
        V_rate, W_rate = lewis_rates(V, W, self._forward.Eval(context)[1],
                                     self._delta_v.Eval(context), self._F, self._G, self._kappa)
        derivatives.get_mutable_vector().SetFromVector(
            np.concatenate([V_rate.reshape(-1), W_rate.reshape(-1)]))
