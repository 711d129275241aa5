"""Joint-space dynamics of the two open arms, Appendix G corrected (eq. 17).

M(q) qddot + C(q, qdot) qdot = tau - J^T lambda, with M = diag(M1, M2), h = C qdot (planar, no
gravity). Appendix G misprints M1[1,1] (it loses 2 c2 cos q13) and C1 (not the Christoffel
matrix of M1); here h = C qdot with C the Christoffel matrix of M (tests/oracle.py writes C and
Mdot out, and the tests check that Mdot - 2C is skew-symmetric and h = C qdot).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)
from .table_i import ModelParameters


def mass_matrix(q, params: ModelParameters) -> np.ndarray:
    """M(q), (5, 5), symmetric; positive definite for a physical parameter set. M1[1,1] =
    c1 + c4 + c6 + 2 c5 cos q12 + 2 c2 cos q13 + 2 c3 cos(q12 + q13) (erratum: the printed one
    loses 2 c2 cos q13); the entries are those of `mass_entries`."""
    m11, m12, m13, m22, m23, m33, n11, n12, n22 = mass_entries(
        np.asarray(q, float), parameter_constants(params)
    )
    return np.array(
        [
            [m11, m12, m13, 0.0, 0.0],
            [m12, m22, m23, 0.0, 0.0],
            [m13, m23, m33, 0.0, 0.0],
            [0.0, 0.0, 0.0, n11, n12],
            [0.0, 0.0, 0.0, n12, n22],
        ]
    )


def bias_term(q, qdot, params: ModelParameters) -> np.ndarray:
    """h = C(q, qdot) qdot, (5,): Coriolis and centrifugal torques (no gravity, no friction),
    from `bias_entries`."""
    return np.array(
        bias_entries(np.asarray(q, float), np.asarray(qdot, float), parameter_constants(params))
    )


def kinetic_energy(q, qdot, params: ModelParameters) -> float:
    """1/2 qdot^T M(q) qdot, in J."""
    qdot = np.asarray(qdot, dtype=float)
    return 0.5 * float(qdot @ mass_matrix(q, params) @ qdot)


# ---------------------------------------------------------------- scalar path
# M and h entry by entry, compiled (numba): the simulation evaluates them thousands of times per
# trial (mm_drake.paper.appendix_g). mass_matrix and bias_term above are these entries as arrays.


def parameter_constants(params: ModelParameters) -> tuple:
    """(c1, ..., c6 of robot 1, c4, c5, c6 of robot 2) as a flat tuple of floats."""
    a, b = params.three_link, params.two_link
    return (a.c1, a.c2, a.c3, a.c4, a.c5, a.c6, b.c4, b.c5, b.c6)


@numba.njit(cache=True)
def mass_entries(q, k: tuple) -> tuple:
    """The independent entries of M(q): (m11, m12, m13, m22, m23, m33) of M1 and
    (n11, n12, n22) of M2; k = parameter_constants(params)."""
    c1, c2, c3, c4, c5, c6, e4, e5, e6 = k
    cb = math.cos(q[4])
    p = c2 * math.cos(q[2])
    r = c3 * math.cos(q[1] + q[2])
    s = c5 * math.cos(q[1])
    m33 = c1
    m23 = c1 + p
    m22 = c1 + c4 + 2.0 * p
    m13 = m23 + r
    m12 = c1 + c4 + s + 2.0 * p + r
    m11 = c1 + c4 + c6 + 2.0 * (s + p + r)
    n12 = e4 + e5 * cb
    return (m11, m12, m13, m22, m23, m33, e4 + e6 + 2.0 * e5 * cb, n12, e4)


@numba.njit(cache=True)
def bias_entries(q, qdot, k: tuple) -> tuple:
    """h = C(q, qdot) qdot as a 5-tuple of floats; k = parameter_constants(params)."""
    c2, c3, c5, e5 = k[1], k[2], k[4], k[7]
    d1, d2, d3, e1, e2 = qdot[0], qdot[1], qdot[2], qdot[3], qdot[4]
    p = c2 * math.sin(q[2])
    r = c3 * math.sin(q[1] + q[2])
    kk = c5 * math.sin(q[1])
    w12 = d1 + d2
    w = w12 + d3
    pr = p + r
    h1 = (-kk * d2 - p * d3 - r * (d2 + d3)) * d1 + (-kk * w12 - p * d3 - r * w) * d2 - pr * w * d3
    h2 = ((kk + r) * d1 - p * d3) * d1 - p * d3 * d2 - p * w * d3
    h3 = (pr * d1 + p * d2) * d1 + p * w12 * d2
    sb = e5 * math.sin(q[4])
    return (h1, h2, h3, -sb * e2 * e1 - sb * (e1 + e2) * e2, sb * e1 * e1)
