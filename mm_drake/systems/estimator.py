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


def make_acceleration_estimator(bandwidth: float, q2dot_state=STATE.q2dot, state_size=PAPER.state):
    """A Diagram wrapping the C++ LinearSystem with named ports. Its 2 k states start at zero
    (the arms start at rest).

    .. pydrake_system::

        name: estimator
        input_ports:
        - state
        output_ports:
        - acceleration

    ``state`` (2 n): the measured q, qdot; ``acceleration`` (k): the estimate of q2'' (rad/s^2;
    q21'', q22'' for the paper)."""
    builder = DiagramBuilder()
    kalman = builder.AddNamedSystem(
        "kalman", LinearSystem(*estimator_matrices(bandwidth, q2dot_state, state_size))
    )
    builder.ExportInput(kalman.get_input_port(), "state")
    builder.ExportOutput(kalman.get_output_port(), "acceleration")
    return builder.Build()
