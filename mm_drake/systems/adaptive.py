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

from ..core.layout import PAPER, STATE
from .compensator import LearningCompensator


def lewis_sizes(hidden: int, inputs: int, outputs: int):
    """(entries of V, entries of W): V is (inputs + 1) x hidden, W (hidden + 1) x outputs (the
    1s carry the biases); inputs Z = (q2, q2dot, q2ddot), outputs v."""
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
    dsig = 1.0 - s * s  # sigma' (diagonal)
    back = dsig * (W[1:] @ r)  # sigma'^T W r (hidden,)
    W_rate = F * (
        np.outer(sbar, r)
        - np.outer(np.concatenate([[0.0], dsig * (V.T @ xbar)]), r)
        - kappa * norm * W
    )
    V_rate = G * (np.outer(xbar, back) - kappa * norm * V)
    return V_rate, W_rate


class AdaptiveCompensator(LearningCompensator):
    """Lewis's adaptive network in the paper's network's place.

    .. pydrake_system::

        name: AdaptiveCompensator
        input_ports:
        - state
        - acceleration
        - delta_v
        output_ports:
        - v
        - weights

    Ports and inputs as LearningCompensator's; the state is (V, W), V Glorot-uniform from
    `seed`, W zero."""

    def __init__(
        self,
        hidden: int,
        F: float,
        G: float,
        kappa: float,
        seed: int,
        centre=None,
        half_range=None,
        sizes=PAPER,
        q2_state=STATE.q2,
        q2dot_state=STATE.q2dot,
    ):
        inputs, outputs = sizes.network_inputs, sizes.joints
        nV, nW = lewis_sizes(hidden, inputs, outputs)
        rng = np.random.default_rng(seed)
        V0 = rng.uniform(-1, 1, nV) * np.sqrt(6.0 / (inputs + 1 + hidden))
        super().__init__(
            np.concatenate([V0, np.zeros(nW)]),
            centre,
            half_range,
            sizes=sizes,
            q2_state=q2_state,
            q2dot_state=q2dot_state,
        )
        self._hidden, self._F, self._G, self._kappa, self._nV = hidden, F, G, kappa, nV
        self._shapes = ((inputs + 1, hidden), (hidden + 1, outputs))

    def _split(self, weights):
        return (
            weights[: self._nV].reshape(self._shapes[0]),
            weights[self._nV :].reshape(self._shapes[1]),
        )

    def forward_pass(self, weights, z):
        return lewis_forward(*self._split(weights), z)

    def weight_rates(self, weights, trace, delta_v):
        V_rate, W_rate = lewis_rates(
            *self._split(weights), trace, delta_v, self._F, self._G, self._kappa
        )
        return np.concatenate([V_rate.reshape(-1), W_rate.reshape(-1)])
