"""Constrained dynamics of the closed chain: joint accelerations and Lagrange multipliers.

    M qddot + h = tau - G lambda - J^T lambda,      (eq. 17, with an optional force law)
    J qddot     = -Jdot qdot - 2 a J qdot - a^2 phi  (Baumgarte drift stabilisation)

solved together as one (5 + 3) KKT system. The term G lambda is an affine force feedback
tau = tau_ff - G lambda that a hybrid controller applies with the force measured at the same
instant; folding it into the KKT matrix ([M, J^T + G; J, 0]) closes that algebraic loop exactly,
as Drake's MultibodyPlant does for its implicit PD actuators.
"""
from __future__ import annotations

from . import kinematics
from .dynamics import bias_entries, mass_entries


# In scalar code (tuples of Python floats, no numpy): the plant solves it at every derivative
# evaluation. tests/oracle.py has the matrix form the tests compare it to.

def solve_3x3(a, r) -> tuple:
    """x with a x = r for a 3x3 matrix a (three row 3-tuples) and r (3), by cofactors; raises
    ZeroDivisionError when a is exactly singular."""
    (a11, a12, a13), (a21, a22, a23), (a31, a32, a33) = a
    r1, r2, r3 = r
    k11 = a22 * a33 - a23 * a32
    k12 = a23 * a31 - a21 * a33
    k13 = a21 * a32 - a22 * a31
    inv = 1.0 / (a11 * k11 + a12 * k12 + a13 * k13)
    k21 = a13 * a32 - a12 * a33
    k22 = a11 * a33 - a13 * a31
    k23 = a12 * a31 - a11 * a32
    k31 = a12 * a23 - a13 * a22
    k32 = a13 * a21 - a11 * a23
    k33 = a11 * a22 - a12 * a21
    return ((k11 * r1 + k21 * r2 + k31 * r3) * inv,
            (k12 * r1 + k22 * r2 + k32 * r3) * inv,
            (k13 * r1 + k23 * r2 + k33 * r3) * inv)


def inverse_mass(m: tuple) -> tuple:
    """The inverse of M = diag(M1, M2) from dynamics.mass_entries' 9 entries, as the same 9
    entries of M1^-1 and M2^-1 (both symmetric)."""
    m11, m12, m13, m22, m23, m33, n11, n12, n22 = m
    k11 = m22 * m33 - m23 * m23
    k12 = m13 * m23 - m12 * m33
    k13 = m12 * m23 - m13 * m22
    inv = 1.0 / (m11 * k11 + m12 * k12 + m13 * k13)
    inv2 = 1.0 / (n11 * n22 - n12 * n12)
    return (k11 * inv, k12 * inv, k13 * inv, (m11 * m33 - m13 * m13) * inv,
            (m12 * m13 - m11 * m23) * inv, (m11 * m22 - m12 * m12) * inv,
            n22 * inv2, -n12 * inv2, n11 * inv2)


def closed_chain_solution(q, qdot, tau, gain, k: tuple, stabilization: float = 20.0) -> list:
    """constrained_dynamics in scalar code: qddot (5), lambda (3) and the applied torque
    tau - G lambda (5), as one list of 13 floats.

    q, qdot, tau: sequences of 5 floats; gain: G row-major (15 floats) or None; k:
    dynamics.parameter_constants(params). The KKT system [M, J^T + G; J, 0] is solved by its
    Schur complement on the block-diagonal M: S = J M^-1 (J^T + G), S lambda = J M^-1 (tau - h)
    - rhs, qddot = M^-1 (tau - h - (J^T + G) lambda).
    """
    jx, jy, phi, jdq = kinematics.constraint_terms(q, qdot)
    i11, i12, i13, i22, i23, i33, j11, j12, j22 = inverse_mass(mass_entries(q, k))
    h = bias_entries(q, qdot, k)
    b1, b2, b3, b4, b5 = (tau[0] - h[0], tau[1] - h[1], tau[2] - h[2], tau[3] - h[3],
                          tau[4] - h[4])
    # the constraint rows' right-hand side: -Jdot qdot - 2 a J qdot - a^2 phi
    a = stabilization
    d1, d2, d3, d4, d5 = qdot
    jqx = jx[0] * d1 + jx[1] * d2 + jx[2] * d3 + jx[3] * d4 + jx[4] * d5
    jqy = jy[0] * d1 + jy[1] * d2 + jy[2] * d3 + jy[3] * d4 + jy[4] * d5
    jqr = d1 + d2 + d3 - d4 - d5
    c1 = -jdq[0] - 2.0 * a * jqx - a * a * phi[0]
    c2 = -jdq[1] - 2.0 * a * jqy - a * a * phi[1]
    c3 = -2.0 * a * jqr - a * a * phi[2]
    # A = J^T + G (5 x 3): row k is (a_k, b_k, e_k)
    x1, x2, x3, x4, x5 = jx
    z1, z2, z3, z4, z5 = jy
    if gain is None:
        a1, a2, a3, a4, a5 = jx
        b1_, b2_, b3_, b4_, b5_ = jy
        e1 = e2 = e3 = 1.0
        e4 = e5 = -1.0
    else:
        g = gain
        a1, b1_, e1 = x1 + g[0], z1 + g[1], 1.0 + g[2]
        a2, b2_, e2 = x2 + g[3], z2 + g[4], 1.0 + g[5]
        a3, b3_, e3 = x3 + g[6], z3 + g[7], 1.0 + g[8]
        a4, b4_, e4 = x4 + g[9], z4 + g[10], g[11] - 1.0
        a5, b5_, e5 = x5 + g[12], z5 + g[13], g[14] - 1.0
    # Y = M^-1 A (rows Y1..Y5, columns u, v, w) and y = M^-1 b
    u1 = i11 * a1 + i12 * a2 + i13 * a3
    v1 = i11 * b1_ + i12 * b2_ + i13 * b3_
    w1 = i11 * e1 + i12 * e2 + i13 * e3
    u2 = i12 * a1 + i22 * a2 + i23 * a3
    v2 = i12 * b1_ + i22 * b2_ + i23 * b3_
    w2 = i12 * e1 + i22 * e2 + i23 * e3
    u3 = i13 * a1 + i23 * a2 + i33 * a3
    v3 = i13 * b1_ + i23 * b2_ + i33 * b3_
    w3 = i13 * e1 + i23 * e2 + i33 * e3
    u4 = j11 * a4 + j12 * a5
    v4 = j11 * b4_ + j12 * b5_
    w4 = j11 * e4 + j12 * e5
    u5 = j12 * a4 + j22 * a5
    v5 = j12 * b4_ + j22 * b5_
    w5 = j12 * e4 + j22 * e5
    y1 = i11 * b1 + i12 * b2 + i13 * b3
    y2 = i12 * b1 + i22 * b2 + i23 * b3
    y3 = i13 * b1 + i23 * b2 + i33 * b3
    y4 = j11 * b4 + j12 * b5
    y5 = j12 * b4 + j22 * b5
    # S = J Y, S lambda = J y - c
    S = ((x1 * u1 + x2 * u2 + x3 * u3 + x4 * u4 + x5 * u5,
          x1 * v1 + x2 * v2 + x3 * v3 + x4 * v4 + x5 * v5,
          x1 * w1 + x2 * w2 + x3 * w3 + x4 * w4 + x5 * w5),
         (z1 * u1 + z2 * u2 + z3 * u3 + z4 * u4 + z5 * u5,
          z1 * v1 + z2 * v2 + z3 * v3 + z4 * v4 + z5 * v5,
          z1 * w1 + z2 * w2 + z3 * w3 + z4 * w4 + z5 * w5),
         (u1 + u2 + u3 - u4 - u5, v1 + v2 + v3 - v4 - v5, w1 + w2 + w3 - w4 - w5))
    l1, l2, l3 = solve_3x3(S, (x1 * y1 + x2 * y2 + x3 * y3 + x4 * y4 + x5 * y5 - c1,
                               z1 * y1 + z2 * y2 + z3 * y3 + z4 * y4 + z5 * y5 - c2,
                               y1 + y2 + y3 - y4 - y5 - c3))
    out = [y1 - u1 * l1 - v1 * l2 - w1 * l3,
           y2 - u2 * l1 - v2 * l2 - w2 * l3,
           y3 - u3 * l1 - v3 * l2 - w3 * l3,
           y4 - u4 * l1 - v4 * l2 - w4 * l3,
           y5 - u5 * l1 - v5 * l2 - w5 * l3,
           l1, l2, l3]
    out += tau if gain is None else apply_force_gain(tau, gain, (l1, l2, l3))
    return out


def apply_force_gain(tau, gain, lambda_) -> list:
    """The affine force law tau - G lambda (5 floats), G row-major (15 floats)."""
    l1, l2, l3 = lambda_
    return [tau[i] - gain[3 * i] * l1 - gain[3 * i + 1] * l2 - gain[3 * i + 2] * l3
            for i in range(5)]
