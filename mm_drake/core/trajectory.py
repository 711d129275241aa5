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
    delta = np.asarray(yf, dtype=float) - y0
    f, fdot, fddot = exponential_profile(t, alpha)
    return y0 + delta - delta * f, delta * fdot, delta * fddot
