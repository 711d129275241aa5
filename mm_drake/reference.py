"""The desired task of section 6: q21, q22 and lambda on third-order exponentials."""
from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


def third_order_exponential(t: float, y0, yf, alpha: float):
    """y(t) = y0 + d - d (1 + a t + a^2 t^2 / 2) exp(-a t), d = yf - y0; returns (y, y', y'').

    Starts at y0 with zero velocity and acceleration and tends to yf at rate alpha (1/s)."""
    y0 = np.asarray(y0, dtype=float)
    delta = np.asarray(yf, dtype=float) - y0
    decay = math.exp(-alpha * t)
    a3 = alpha ** 3
    y = y0 + delta - delta * (1 + alpha * t + 0.5 * alpha * alpha * t * t) * decay
    ydot = delta * (0.5 * a3 * t * t * decay)
    yddot = delta * (a3 * (t - 0.5 * alpha * t * t) * decay)
    return y, ydot, yddot


# The layout of the reference output: where each desired signal sits in its 9 entries.
Q2, Q2DOT, Q2DDOT, LAMBDA = slice(0, 2), slice(2, 4), slice(4, 6), slice(6, 9)


class ReferenceGenerator(LeafSystem):
    """q21^d, q22^d (rad) with first and second derivatives, and lambda^d (N, N, N m), on the
    time within the trial (the context's time, reset to 0 at each trial).

    Output port ``reference`` (9): (q2^d, q2dot^d, q2ddot^d, lambda^d), sliced by the module's
    Q2, Q2DOT, Q2DDOT, LAMBDA. One port, so that the controller reads the whole task with one
    evaluation (a port crossing costs ~2.5 µs of Drake's Python dispatch; scripts/benchmark.py)."""

    def __init__(self, q2_initial, q2_final, lambda_initial, lambda_final, alpha: float):
        super().__init__()
        self._q2 = (np.asarray(q2_initial, float), np.asarray(q2_final, float))
        self._lam = (np.asarray(lambda_initial, float), np.asarray(lambda_final, float))
        self._alpha = float(alpha)
        # the output's scalar fast path: starts and steps as tuples of floats
        self._q2_start = tuple(self._q2[0].tolist())
        self._q2_step = tuple((self._q2[1] - self._q2[0]).tolist())
        self._lam_start = tuple(self._lam[0].tolist())
        self._lam_step = tuple((self._lam[1] - self._lam[0]).tolist())
        self.DeclareVectorOutputPort("reference", 9, self._calc_reference,
                                     prerequisites_of_calc={self.time_ticket()})

    def motion(self, t: float):
        return third_order_exponential(t, *self._q2, self._alpha)

    def force(self, t: float) -> np.ndarray:
        return third_order_exponential(t, *self._lam, self._alpha)[0]

    def _calc_reference(self, context, output: BasicVector) -> None:
        """third_order_exponential's entries with the math module (tests/test_fast_paths.py
        checks them against it)."""
        t, a = context.get_time(), self._alpha
        decay = math.exp(-a * t)
        f = (1 + a * t + 0.5 * a * a * t * t) * decay  # y = y0 + d - d f
        fdot = 0.5 * a ** 3 * t * t * decay
        fddot = a ** 3 * (t - 0.5 * a * t * t) * decay
        (y1, y2), (d1, d2) = self._q2_start, self._q2_step
        (z1, z2, z3), (e1, e2, e3) = self._lam_start, self._lam_step
        output.SetFromVector((y1 + d1 - d1 * f, y2 + d2 - d2 * f, d1 * fdot, d2 * fdot,
                              d1 * fddot, d2 * fddot,
                              z1 + e1 - e1 * f, z2 + e2 - e2 * f, z3 + e3 - e3 * f))
