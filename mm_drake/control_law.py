"""The modified computed-torque law of eq. (6) and the control error of eq. (7), pure math.

x = (qbar1 - Omega(qbar2), qbar2), q = Q(x), T = dQ/dx = [[I3, dOmega], [0, I2]]. The
controller's model (M~, h~) is evaluated on the constraint manifold q~ = (Omega(q2), q2),
qdot~ = T xdot with x1 = 0, so it reads only q2 and q2dot of the measured state, as the paper's
reduction (x1 = 0) implies. With M~ = T^T M T and h~ = T^T (M Tdot xdot + h) (eq. 3):

    eq. (6):  T^T tau = M~ a + h~ + E1^T Kf E1 T^T (f^d - f) + T^T f^d,
              a = xddot^d + E2^T Kv E2 (xdot^d - xdot) + E2^T Kp E2 (x^d - x) + v,
    eq. (7):  Delta_v = e_x'' + Kv e_x' + Kp e_x + M~^-1 (Kf_bar + T^T)(f^d - f),

with f = J^T lambda and T^T J^T = [J1^T; 0]. Written as tau = tau_ff - G lambda, so that the
plant can close the force loop exactly.
"""
from __future__ import annotations

import dataclasses as dc

from . import constrained, kinematics
from .dynamics import bias_entries, mass_entries


@dc.dataclass(frozen=True)
class Gains:
    """Kp, Kv (2 each, 1/s^2 and 1/s) on x2 = q2; Kf (3, dimensionless) on the force error."""
    kp: tuple
    kv: tuple
    kf: tuple


# In scalar code (tuples of Python floats, no numpy): the controller evaluates them at every
# derivative evaluation. With T = [[I, D], [0, I]] (D = dOmega) and M = diag(M1, M2), the reduced
# quantities fold into the blocks: T^-T (M~ a + h~ + [F; 0]) = [M1 (a1 + D a2) + g + F;
# M2 a2 + h2 - D^T F] with g = M1 Tdot_xdot[:3] + h1, and M~^-1 [f; 0] = [M1^-1 f +
# D M2^-1 D^T f; -M2^-1 D^T f]. tests/oracle.py has the matrix forms the tests compare them to.

def gain_constants(gains: Gains) -> tuple:
    """(kp, kv, kf) as tuples of floats."""
    return (tuple(float(x) for x in gains.kp), tuple(float(x) for x in gains.kv),
            tuple(float(x) for x in gains.kf))


def reduced_terms(q2, q2dot, k: tuple) -> tuple:
    """The reduced model at (q2, q2dot) for k = dynamics.parameter_constants(params), as
    (J1 (9, row-major), D = dOmega (6, row-major 3x2), M (9 entries, dynamics.mass_entries),
    M^-1 (9, constrained.inverse_mass), g (3), h2 (2)). Raises PoseError as reduced_model."""
    q21, q22 = q2[0], q2[1]
    e1, e2 = q2dot[0], q2dot[1]
    q11, q12, q13 = kinematics.omega_angles(q21, q22)
    q = (q11, q12, q13, q21, q22)
    links = kinematics.link_vectors(q)
    (a1, a2, a3, b1, b2), (c1, c2, c3, d1, d2) = kinematics.jacobian_rows(links)
    # J1 = [[a1, a2, a3], [c1, c2, c3], [1, 1, 1]]: its inverse by cofactors
    k11 = c2 - c3
    k12 = c3 - c1
    k13 = c1 - c2
    inv = 1.0 / (a1 * k11 + a2 * k12 + a3 * k13)
    k21 = a3 - a2
    k22 = a1 - a3
    k23 = a2 - a1
    k31 = a2 * c3 - a3 * c2
    k32 = a3 * c1 - a1 * c3
    k33 = a1 * c2 - a2 * c1
    # J1^-1 rows (r1, r2, r3): J1^-1[i][j] = k_ji * inv
    r11, r12, r13 = k11 * inv, k21 * inv, k31 * inv
    r21, r22, r23 = k12 * inv, k22 * inv, k32 * inv
    r31, r32, r33 = k13 * inv, k23 * inv, k33 * inv
    # D = -J1^-1 J2, J2 = [[b1, b2], [d1, d2], [-1, -1]]
    D11 = r13 - r11 * b1 - r12 * d1
    D12 = r13 - r11 * b2 - r12 * d2
    D21 = r23 - r21 * b1 - r22 * d1
    D22 = r23 - r21 * b2 - r22 * d2
    D31 = r33 - r31 * b1 - r32 * d1
    D32 = r33 - r31 * b2 - r32 * d2
    qdot = (D11 * e1 + D12 * e2, D21 * e1 + D22 * e2, D31 * e1 + D32 * e2, e1, e2)
    jd1, jd2 = kinematics.jdot_qdot(links, qdot)
    # Tdot xdot = (-J1^-1 Jdot qdot, 0)
    w1 = -(r11 * jd1 + r12 * jd2)
    w2 = -(r21 * jd1 + r22 * jd2)
    w3 = -(r31 * jd1 + r32 * jd2)
    m = mass_entries(q, k)
    m11, m12, m13, m22, m23, m33 = m[:6]
    h = bias_entries(q, qdot, k)
    g = (m11 * w1 + m12 * w2 + m13 * w3 + h[0], m12 * w1 + m22 * w2 + m23 * w3 + h[1],
         m13 * w1 + m23 * w2 + m33 * w3 + h[2])
    return ((a1, a2, a3, c1, c2, c3, 1.0, 1.0, 1.0), (D11, D12, D21, D22, D31, D32), m,
            constrained.inverse_mass(m), g, (h[3], h[4]))


def _motion_error(gains: tuple, q2, q2dot, q2_d, q2dot_d, q2ddot_d):
    """q2ddot^d + Kv (q2dot^d - q2dot) + Kp (q2^d - q2), (2 floats)."""
    kp, kv = gains[0], gains[1]
    return (q2ddot_d[0] + kv[0] * (q2dot_d[0] - q2dot[0]) + kp[0] * (q2_d[0] - q2[0]),
            q2ddot_d[1] + kv[1] * (q2dot_d[1] - q2dot[1]) + kp[1] * (q2_d[1] - q2[1]))


def torque_terms(model: tuple, gains: tuple, q2, q2dot, q2_d, q2dot_d, q2ddot_d, v,
                 lambda_d) -> tuple:
    """tau_ff of torque_and_force_gain(model, commanded_acceleration(...)) as a 5-tuple, for
    model = reduced_terms(...) and gains = gain_constants(...)."""
    J1, (D11, D12, D21, D22, D31, D32), m, _, g, h2 = model
    m11, m12, m13, m22, m23, m33, n11, n12, n22 = m
    kf = gains[2]
    e1, e2 = _motion_error(gains, q2, q2dot, q2_d, q2dot_d, q2ddot_d)
    a4 = v[3] + e1
    a5 = v[4] + e2
    u1 = v[0] + D11 * a4 + D12 * a5
    u2 = v[1] + D21 * a4 + D22 * a5
    u3 = v[2] + D31 * a4 + D32 * a5
    l1, l2, l3 = lambda_d[0], lambda_d[1], lambda_d[2]
    F1 = (1.0 + kf[0]) * (J1[0] * l1 + J1[3] * l2 + l3)
    F2 = (1.0 + kf[1]) * (J1[1] * l1 + J1[4] * l2 + l3)
    F3 = (1.0 + kf[2]) * (J1[2] * l1 + J1[5] * l2 + l3)
    return (m11 * u1 + m12 * u2 + m13 * u3 + g[0] + F1,
            m12 * u1 + m22 * u2 + m23 * u3 + g[1] + F2,
            m13 * u1 + m23 * u2 + m33 * u3 + g[2] + F3,
            n11 * a4 + n12 * a5 + h2[0] - (D11 * F1 + D21 * F2 + D31 * F3),
            n12 * a4 + n22 * a5 + h2[1] - (D12 * F1 + D22 * F2 + D32 * F3))


def force_gain_terms(model: tuple, gains: tuple) -> tuple:
    """G of torque_and_force_gain, row-major (15 floats)."""
    J1, (D11, D12, D21, D22, D31, D32) = model[0], model[1]
    kf1, kf2, kf3 = gains[2]
    # G_top = diag(kf) J1^T
    t11, t12, t13 = kf1 * J1[0], kf1 * J1[3], kf1
    t21, t22, t23 = kf2 * J1[1], kf2 * J1[4], kf2
    t31, t32, t33 = kf3 * J1[2], kf3 * J1[5], kf3
    return (t11, t12, t13, t21, t22, t23, t31, t32, t33,
            -(D11 * t11 + D21 * t21 + D31 * t31), -(D11 * t12 + D21 * t22 + D31 * t32),
            -(D11 * t13 + D21 * t23 + D31 * t33),
            -(D12 * t11 + D22 * t21 + D32 * t31), -(D12 * t12 + D22 * t22 + D32 * t32),
            -(D12 * t13 + D22 * t23 + D32 * t33))


def control_error_terms(model: tuple, gains: tuple, q2, q2dot, q2ddot, q2_d, q2dot_d,
                        q2ddot_d, lambda_, lambda_d) -> tuple:
    """control_error(...) as a 5-tuple, for model = reduced_terms(...)."""
    J1, (D11, D12, D21, D22, D31, D32), _, minv, _, _ = model
    i11, i12, i13, i22, i23, i33, j11, j12, j22 = minv
    kf = gains[2]
    l1 = lambda_d[0] - lambda_[0]
    l2 = lambda_d[1] - lambda_[1]
    l3 = lambda_d[2] - lambda_[2]
    f1 = (1.0 + kf[0]) * (J1[0] * l1 + J1[3] * l2 + l3)
    f2 = (1.0 + kf[1]) * (J1[1] * l1 + J1[4] * l2 + l3)
    f3 = (1.0 + kf[2]) * (J1[2] * l1 + J1[5] * l2 + l3)
    # s = M2^-1 D^T f
    p1 = D11 * f1 + D21 * f2 + D31 * f3
    p2 = D12 * f1 + D22 * f2 + D32 * f3
    s1 = j11 * p1 + j12 * p2
    s2 = j12 * p1 + j22 * p2
    e1, e2 = _motion_error(gains, q2, q2dot, q2_d, q2dot_d, q2ddot_d)
    return (i11 * f1 + i12 * f2 + i13 * f3 + D11 * s1 + D12 * s2,
            i12 * f1 + i22 * f2 + i23 * f3 + D21 * s1 + D22 * s2,
            i13 * f1 + i23 * f2 + i33 * f3 + D31 * s1 + D32 * s2,
            e1 - q2ddot[0] - s1, e2 - q2ddot[1] - s2)
