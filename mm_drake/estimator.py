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

from .layout import PAPER, STATE


def kalman_gain(bandwidth: float) -> np.ndarray:
    """Steady-state gain L (2,) of the per-joint filter (states v_hat, a_hat)."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    C = np.array([[1.0, 0.0]])
    W = np.diag([0.0, bandwidth ** 4])  # process noise on adot, relative to r = 1
    V = np.array([[1.0]])
    return SteadyStateKalmanFilter(A, C, W, V)[:, 0]


def estimator_matrices(bandwidth: float):
    """(A, B, C, D) of the filter for both joints: state (v_hat1, v_hat2, a_hat1, a_hat2),
    input the plant state (10: q, qdot), output (a_hat1, a_hat2)."""
    l1, l2 = kalman_gain(bandwidth)
    k = PAPER.independent
    I = np.eye(k)
    A = np.block([[-l1 * I, I], [-l2 * I, np.zeros((k, k))]])
    select = np.zeros((k, PAPER.state))
    select[:, STATE.q2dot] = I  # q21dot, q22dot
    B = np.vstack([l1 * select, l2 * select])
    C = np.hstack([np.zeros((k, k)), I])
    return A, B, C, np.zeros((k, PAPER.state))


def make_acceleration_estimator(bandwidth: float):
    """A Diagram wrapping the C++ LinearSystem with named ports. Its 4 states start at zero (the
    arms start at rest).

    .. pydrake_system::

        name: estimator
        input_ports:
        - state
        output_ports:
        - acceleration

    ``state`` (10): the measured q, qdot (layout.STATE); ``acceleration`` (2): the estimate of
    q21'', q22'' (rad/s^2)."""
    builder = DiagramBuilder()
    kalman = builder.AddNamedSystem("kalman", LinearSystem(*estimator_matrices(bandwidth)))
    builder.ExportInput(kalman.get_input_port(), "state")
    builder.ExportOutput(kalman.get_output_port(), "acceleration")
    return builder.Build()
