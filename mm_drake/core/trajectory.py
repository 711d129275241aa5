"""The desired task's time profile (section 6): third-order exponentials."""

from __future__ import annotations

import math

import numpy as np


def exponential_profile(t, alpha: float, exp=math.exp) -> tuple:
    """(f, f', f'') with y(t) = y0 + d - d f(t), d = yf - y0:
    f = (1 + a t + a^2 t^2 / 2) exp(-a t), so that y starts at y0 with zero velocity and
    acceleration and tends to yf at the rate alpha (1/s); y' = d f', y'' = d f'' with these signs
    (f' and f'' are those of 1 - f). t may be a symbolic variable (with exp its exp)."""
    a = alpha
    decay = exp(-a * t)
    f = (1 + a * t + 0.5 * a * a * t * t) * decay
    fdot = 0.5 * a**3 * t * t * decay
    fddot = a**3 * (t - 0.5 * a * t * t) * decay
    return f, fdot, fddot


def third_order_exponential(t: float, y0, yf, alpha: float):
    """(y, y', y'') at time t of the exponential from y0 to yf (arrays of any size)."""
    y0 = np.asarray(y0, dtype=float)
    return segment_profile(t, y0, [np.asarray(yf, dtype=float) - y0], (0.0,), alpha)


def segment_profile(t, start, steps, starts, alpha: float, exp=math.exp, clamp=None):
    """(y, y', y'') at time t of a path through via-points: y = y0 + sum_j d_j (1 - f(t - t_j))
    with f of `exponential_profile`, segment j starting at t_j (starts[0] = 0) with the step
    d_j (steps[j], arrays). Each segment starts with zero velocity and acceleration, so the sum
    is twice continuously differentiable; before t_j a segment adds nothing (t - t_j clamped at
    0, where 1 - f, f' and f'' vanish). One segment is `third_order_exponential`. t may be a
    symbolic variable (with `exp` its exp and `clamp(x)` its max(x, 0))."""
    y = list(start)  # entry by entry: numpy's object arithmetic warns on Drake's Expressions
    ydot = [0.0] * len(y)
    yddot = [0.0] * len(y)
    for index, (step, t_j) in enumerate(zip(steps, starts)):
        if index == 0:
            tau = t  # segment 0 starts at 0: the single-segment formula, unchanged
        else:
            tau = clamp(t - t_j) if clamp else max(t - t_j, 0.0)
        f, fdot, fddot = exponential_profile(tau, alpha, exp=exp)
        y = [a + d - d * f for a, d in zip(y, step)]
        ydot = [a + d * fdot for a, d in zip(ydot, step)]
        yddot = [a + d * fddot for a, d in zip(yddot, step)]
    if clamp:
        return y, ydot, yddot
    return np.array(y, float), np.array(ydot, float), np.array(yddot, float)
