"""The paper's pair in Appendix G's closed form as the arrays the closed-chain equations take
(mm_drake.chain.closed_chain), compiled with numba: M and h from dynamics.mass_entries and
bias_entries (corrected), phi, J and Jdot qdot of section 6 from kinematics.constraint_terms.

q = (q11, q12, q13, q21, q22); q1 = (q11, q12, q13) are dependent, q2 = (q21, q22) independent;
the parameters are the lumped constants (c1..c6 of robot 1, c4..c6 of robot 2: 9 floats,
dynamics.parameter_constants), so a scenario can change them in the plant's Context.
"""

from __future__ import annotations

import numba
import numpy as np

from ..chain import closed_chain
from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)
from .dynamics import bias_entries, mass_entries
from .kinematics import constraint_terms, omega_core

DEPENDENT = np.array([0, 1, 2], dtype=np.int64)
INDEPENDENT = np.array([3, 4], dtype=np.int64)


@numba.njit(cache=True)
def terms(q, qdot, c):
    """(M (5 x 5), h = C qdot (5), phi (3), J (3 x 5), Jdot qdot (3)) at (q, qdot) for the
    constants c (9)."""
    k = (c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8])
    m11, m12, m13, m22, m23, m33, n11, n12, n22 = mass_entries(q, k)
    M = np.zeros((5, 5))
    M[0, 0], M[0, 1], M[0, 2] = m11, m12, m13
    M[1, 0], M[1, 1], M[1, 2] = m12, m22, m23
    M[2, 0], M[2, 1], M[2, 2] = m13, m23, m33
    M[3, 3], M[3, 4], M[4, 3], M[4, 4] = n11, n12, n12, n22
    h1, h2, h3, h4, h5 = bias_entries(q, qdot, k)
    jx, jy, phi, jdq = constraint_terms(q, qdot)
    J = np.empty((3, 5))
    for j in range(5):
        J[0, j], J[1, j] = jx[j], jy[j]
    J[2, 0], J[2, 1], J[2, 2], J[2, 3], J[2, 4] = 1.0, 1.0, 1.0, -1.0, -1.0
    return (
        M,
        np.array([h1, h2, h3, h4, h5]),
        np.array([phi[0], phi[1], phi[2]]),
        J,
        np.array([jdq[0], jdq[1], 0.0]),
    )


@numba.njit(cache=True)
def plant_solution(q, qdot, tau, G, c, a):
    """(qddot, lambda) of the closed chain (closed_chain.kkt_solution)."""
    M, h, phi, J, jdq = terms(q, qdot, c)
    return closed_chain.kkt_solution(M, h, J, jdq, phi, qdot, tau, G, a)


@numba.njit(cache=True)
def manifold_model(q, q2dot, c):
    """(M~, h~, D, J1) of eq. (3) at a closed pose q = Q(0, q2) and q2dot."""
    jx, jy, _, _ = constraint_terms(q, q)
    J = np.empty((3, 5))
    for j in range(5):
        J[0, j], J[1, j] = jx[j], jy[j]
    J[2, 0], J[2, 1], J[2, 2], J[2, 3], J[2, 4] = 1.0, 1.0, 1.0, -1.0, -1.0
    qdot, D, J1 = closed_chain.manifold_velocity(J, q2dot, DEPENDENT, INDEPENDENT)
    M, h, _, _, jdq = terms(q, qdot, c)
    Mr, hr = closed_chain.reduced_model(M, h, jdq, D, J1, DEPENDENT, INDEPENDENT)
    return Mr, hr, D, J1


@numba.njit(cache=True)
def plant_outputs(x, tau, G, c, a):
    """The plant's cached solution (closed_chain.plant_outputs) at the state x = (q, qdot)."""
    M, h, phi, J, jdq = terms(x[:5], x[5:], c)
    return closed_chain.plant_outputs(M, h, J, jdq, phi, x, tau, G, a)


@numba.njit(cache=True)
def controller_model(x, r, v, c, kp, kv, kf, singular_margin):
    """(status, tau_ff, G, M~, J1) of eq. (6) at the state x: status kinematics.OMEGA_OK, or why
    Omega(q2) does not exist (then the arrays are empty)."""
    status, q11, q12, q13, _, _, _ = omega_core(x[3], x[4], singular_margin)
    if status != 0:
        empty = np.empty((0, 0))
        return status, np.empty(0), empty, empty, empty
    q = np.array([q11, q12, q13, x[3], x[4]])
    Mr, hr, D, J1 = manifold_model(q, x[8:10], c)
    tau, G = closed_chain.controller_outputs(
        Mr, hr, D, J1, DEPENDENT, INDEPENDENT, kp, kv, kf, x, r, v
    )
    return status, tau, G, Mr, J1
