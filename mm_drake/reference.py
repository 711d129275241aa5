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


class ReferenceGenerator(LeafSystem):
    """q21^d, q22^d (rad) with first and second derivatives, and lambda^d (N, N, N m), on the
    time within the trial (the context's time, reset to 0 at each trial).

    Output ports: ``q2_desired``, ``q2dot_desired``, ``q2ddot_desired`` (2 each),
    ``lambda_desired`` (3)."""

    def __init__(self, q2_initial, q2_final, lambda_initial, lambda_final, alpha: float):
        super().__init__()
        self._q2 = (np.asarray(q2_initial, float), np.asarray(q2_final, float))
        self._lam = (np.asarray(lambda_initial, float), np.asarray(lambda_final, float))
        self._alpha = float(alpha)
        # the outputs' scalar fast path: starts and steps as tuples of floats
        self._q2_start = tuple(self._q2[0].tolist())
        self._q2_step = tuple((self._q2[1] - self._q2[0]).tolist())
        self._lam_start = tuple(self._lam[0].tolist())
        self._lam_step = tuple((self._lam[1] - self._lam[0]).tolist())
        time = {self.time_ticket()}
        for name, calc in (("q2_desired", self._calc_q2), ("q2dot_desired", self._calc_q2dot),
                           ("q2ddot_desired", self._calc_q2ddot)):
            self.DeclareVectorOutputPort(name, 2, calc, prerequisites_of_calc=time)
        self.DeclareVectorOutputPort("lambda_desired", 3, self._force, prerequisites_of_calc=time)

    def motion(self, t: float):
        return third_order_exponential(t, *self._q2, self._alpha)

    def force(self, t: float) -> np.ndarray:
        return third_order_exponential(t, *self._lam, self._alpha)[0]

    # Each output computes its own entries of third_order_exponential with the math module
    # (tests/test_fast_paths.py checks them against it).
    def _position_factor(self, t: float) -> float:
        """(1 + a t + a^2 t^2 / 2) exp(-a t): y = y0 + d - d * factor."""
        a = self._alpha
        return (1 + a * t + 0.5 * a * a * t * t) * math.exp(-a * t)

    def _calc_q2(self, context, output: BasicVector) -> None:
        f = self._position_factor(context.get_time())
        (y1, y2), (d1, d2) = self._q2_start, self._q2_step
        output.SetFromVector((y1 + d1 - d1 * f, y2 + d2 - d2 * f))

    def _calc_q2dot(self, context, output: BasicVector) -> None:
        t, a = context.get_time(), self._alpha
        f = 0.5 * a ** 3 * t * t * math.exp(-a * t)
        d1, d2 = self._q2_step
        output.SetFromVector((d1 * f, d2 * f))

    def _calc_q2ddot(self, context, output: BasicVector) -> None:
        t, a = context.get_time(), self._alpha
        f = a ** 3 * (t - 0.5 * a * t * t) * math.exp(-a * t)
        d1, d2 = self._q2_step
        output.SetFromVector((d1 * f, d2 * f))

    def _force(self, context, output: BasicVector) -> None:
        f = self._position_factor(context.get_time())
        (y1, y2, y3), (d1, d2, d3) = self._lam_start, self._lam_step
        output.SetFromVector((y1 + d1 - d1 * f, y2 + d2 - d2 * f, y3 + d3 - d3 * f))
