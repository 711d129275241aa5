"""The acceleration estimator: a steady-state Kalman filter on the velocities of q21, q22.

Noise model, per joint: the velocity v is measured with white noise of intensity r, and the
acceleration a is a random walk driven by white noise of intensity q (vdot = a, adot = w).
With q / r = bandwidth^4 the steady-state Kalman gain is (sqrt(2) w, w^2): the estimator's poles
are a Butterworth pair of radius w, so ``bandwidth`` (rad/s) is the one tuning knob. Larger is
faster and less lagged but passes more sensor noise, and the poles w (-1 +- j) / sqrt(2) must
lie in the explicit integrator's stability region at the step.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.estimators import SteadyStateKalmanFilter
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LinearSystem

from ..core.layout import PAPER, STATE


def kalman_gain(bandwidth: float) -> np.ndarray:
    """Steady-state gain L (2,) of the per-joint filter (states v_hat, a_hat)."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    C = np.array([[1.0, 0.0]])
    W = np.diag([0.0, bandwidth**4])  # process noise on adot, relative to r = 1
    V = np.array([[1.0]])
    return SteadyStateKalmanFilter(A, C, W, V)[:, 0]


def estimator_matrices(bandwidth: float, q2dot_state=STATE.q2dot, state_size=PAPER.state):
    """(A, B, C, D) of the filter for the k independent joints: state (v_hat, a_hat), input the
    plant state (q, qdot), output a_hat (k); q2dot_state: where q2dot sits in the state."""
    l1, l2 = kalman_gain(bandwidth)
    select = np.eye(state_size)[
        np.arange(state_size)[q2dot_state if isinstance(q2dot_state, slice) else list(q2dot_state)]
    ]  # q2dot (q21dot, q22dot for the paper)
    k = select.shape[0]
    eye = np.eye(k)
    A = np.block([[-l1 * eye, eye], [-l2 * eye, np.zeros((k, k))]])
    B = np.vstack([l1 * select, l2 * select])
    C = np.hstack([np.zeros((k, k)), eye])
    return A, B, C, np.zeros((k, state_size))


def discretize(A, B, period: float, terms: int = 30):
    """(Ad, Bd) of x' = A x + B u with u held over each `period` (zero-order hold): Ad =
    exp(A T), Bd = (integral_0^T exp(A s) ds) B, by their Taylor series after scaling A T below
    1/2 and squaring back (Ad_2T = Ad_T^2, Bd_2T = (Ad_T + I) Bd_T)."""
    A, B = np.asarray(A, float), np.asarray(B, float)
    n = A.shape[0]
    halvings = max(0, int(np.ceil(np.log2(max(np.abs(A).sum(axis=1).max() * period, 1e-300) * 2))))
    T = period / 2**halvings
    term, Ad, S = np.eye(n), np.eye(n), np.eye(n) * T  # S: integral of exp(A s), 0..T
    for k in range(1, terms):
        term = term @ A * (T / k)
        Ad = Ad + term
        S = S + term * (T / (k + 1))
    for _ in range(halvings):
        S = S + Ad @ S
        Ad = Ad @ Ad
    return Ad, S @ B


def make_acceleration_estimator(
    bandwidth: float, q2dot_state=STATE.q2dot, state_size=PAPER.state, sample_period: float = 0.0
):
    """A Diagram wrapping the C++ LinearSystem with named ports. Its 2 k states start at zero
    (the arms start at rest).

    sample_period > 0 (a sampled loop: the estimator is part of the digital controller): the
    filter discretized with its input held over each period (discretize), updated at each
    sample t_k from the measurement of t_k; its output is the estimate that includes that
    measurement (C Ad x_k + C Bd u_k), as the continuous filter's output at t_k is.

    .. pydrake_system::

        name: estimator
        input_ports:
        - state
        output_ports:
        - acceleration

    ``state`` (2 n): the measured q, qdot; ``acceleration`` (k): the estimate of q2'' (rad/s^2;
    q21'', q22'' for the paper)."""
    builder = DiagramBuilder()
    A, B, C, D = estimator_matrices(bandwidth, q2dot_state, state_size)
    if sample_period > 0:
        Ad, Bd = discretize(A, B, sample_period)
        system = LinearSystem(Ad, Bd, C @ Ad, C @ Bd, time_period=sample_period)
    else:
        system = LinearSystem(A, B, C, D)
    kalman = builder.AddNamedSystem("kalman", system)
    builder.ExportInput(kalman.get_input_port(), "state")
    builder.ExportOutput(kalman.get_output_port(), "acceleration")
    return builder.Build()
