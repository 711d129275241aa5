"""The acceleration estimator: a steady-state Kalman filter on the velocities of q21, q22.

Noise model, per joint: the velocity v is measured with white noise of intensity r, and the
acceleration a is a random walk driven by white noise of intensity q (vdot = a, adot = w).
With q / r = bandwidth^4 the steady-state Kalman gain is (sqrt(2) w, w^2): the estimator's poles
are a Butterworth pair of radius w, so ``bandwidth`` (rad/s) is the one tuning knob. Larger is
faster and less lagged but passes more sensor noise; with RK3 at 5 ms it must stay below about
500 rad/s (it diverges at 600).
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.estimators import SteadyStateKalmanFilter
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LinearSystem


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
    I2 = np.eye(2)
    A = np.block([[-l1 * I2, I2], [-l2 * I2, np.zeros((2, 2))]])
    select = np.zeros((2, 10))
    select[:, 8:10] = I2  # q21dot, q22dot
    B = np.vstack([l1 * select, l2 * select])
    C = np.hstack([np.zeros((2, 2)), I2])
    return A, B, C, np.zeros((2, 10))


def make_acceleration_estimator(bandwidth: float):
    """A Diagram wrapping the C++ LinearSystem with named ports: input ``state`` (10), output
    ``acceleration`` (2), rad/s^2. Its 4 states start at zero (the arms start at rest)."""
    builder = DiagramBuilder()
    kalman = builder.AddNamedSystem("kalman", LinearSystem(*estimator_matrices(bandwidth)))
    builder.ExportInput(kalman.get_input_port(), "state")
    builder.ExportOutput(kalman.get_output_port(), "acceleration")
    return builder.Build()
