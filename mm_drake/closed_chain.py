"""The paper's equations for any closed chain, given its terms M, h, phi, J and Jdot qdot,
compiled with numba (sections 2-4 for n joints, m constraints and k = n - m independent joints).

Coordinates. q2 = q[independent] (k), q1 = q[dependent] (m); x = (q1 - Omega(q2), q2) in that
order ("x order": dependent joints first), T = dQ/dx = [[I, D], [0, I]] with D = dOmega/dq2 =
-J1^-1 J2 (J1, J2 the columns of J for q1 and q2). v, Delta_v and the rows of eq. (6) are in x
order; tau and G are returned in q order.

    plant:    [M, J^T + G; J, 0] [qddot; lambda] = [tau - h; -Jdot qdot - 2 a J qdot - a^2 phi]
    eq. (3):  M~ = T^T M T, h~ = T^T (M Tdot xdot + h), Tdot xdot = (-J1^-1 Jdot qdot, 0),
              at q = Q(0, q2), qdot = T (0, q2dot)
    eq. (6):  T^T tau = M~ a + h~ + [(I + Kf) J1^T lambda^d - Kf J1^T lambda; 0],
              a = v + (0, q2ddot^d + Kv (q2dot^d - q2dot) + Kp (q2^d - q2)),
              i.e. tau = tau_ff - G lambda, G = T^-T [Kf J1^T; 0]
    eq. (7):  Delta_v = M~^-1 [(I + Kf) J1^T (lambda^d - lambda); 0]
                        + (0, q2ddot^d - q2ddot + Kv (q2dot^d - q2dot) + Kp (q2^d - q2))
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def kkt_solution(M, h, J, jdq, phi, qdot, tau, G, a):
    """(qddot, lambda) of the constrained dynamics with the force law tau_ff - G lambda folded
    in and Baumgarte stabilisation at the rate a (1/s), as one vector (n + m)."""
    n, m = M.shape[0], J.shape[0]
    K = np.zeros((n + m, n + m))
    K[:n, :n] = M
    K[:n, n:] = J.T + G
    K[n:, :n] = J
    rhs = np.empty(n + m)
    rhs[:n] = tau - h
    rhs[n:] = -jdq - 2.0 * a * (J @ qdot) - a * a * phi
    return np.linalg.solve(K, rhs)


@numba.njit(cache=True)
def manifold_velocity(J, qdot_independent, dependent, independent):
    """(qdot = T (0, q2dot) in q order, D = -J1^-1 J2 (m x k), J1 (m x m))."""
    m, k = dependent.shape[0], independent.shape[0]
    n = m + k
    J1 = np.empty((m, m))
    J2 = np.empty((m, k))
    for r in range(m):
        for c in range(m):
            J1[r, c] = J[r, dependent[c]]
        for c in range(k):
            J2[r, c] = J[r, independent[c]]
    D = -np.linalg.solve(J1, J2)
    qdot = np.empty(n)
    w = D @ qdot_independent
    for c in range(m):
        qdot[dependent[c]] = w[c]
    for c in range(k):
        qdot[independent[c]] = qdot_independent[c]
    return qdot, D, J1


@numba.njit(cache=True)
def reduced_model(M, h, jdq, D, J1, dependent, independent):
    """(M~, h~) of eq. (3) in x order, from M, h, Jdot qdot at q = Q(0, q2), qdot = T (0, q2dot)."""
    m, k = dependent.shape[0], independent.shape[0]
    n = m + k
    order = np.empty(n, dtype=np.int64)
    order[:m] = dependent
    order[m:] = independent
    Mx = np.empty((n, n))
    for r in range(n):
        for c in range(n):
            Mx[r, c] = M[order[r], order[c]]
    T = np.eye(n)
    T[:m, m:] = D
    Tdot_xdot = np.zeros(n)
    Tdot_xdot[:m] = -np.linalg.solve(J1, jdq)
    hx = np.empty(n)
    for r in range(n):
        hx[r] = h[order[r]]
    return T.T @ Mx @ T, T.T @ (Mx @ Tdot_xdot + hx)


@numba.njit(cache=True)
def motion_terms(q2, q2dot, q2_d, q2dot_d, q2ddot_d, kp, kv):
    """q2ddot^d + Kv (q2dot^d - q2dot) + Kp (q2^d - q2), (k)."""
    return q2ddot_d + kv * (q2dot_d - q2dot) + kp * (q2_d - q2)


@numba.njit(cache=True)
def force_gain(D, J1, dependent, independent, kf):
    """G of eq. (6) written as tau = tau_ff - G lambda (n x m, q order): T^-T [Kf J1^T; 0]."""
    m, k = dependent.shape[0], independent.shape[0]
    G = np.empty((m + k, m))
    G_top = np.empty((m, m))
    for r in range(m):
        for c in range(m):
            G_top[r, c] = kf[r] * J1[c, r]
    G_bottom = -(D.T @ G_top)   # T^-T = [[I, 0], [-D^T, I]]
    for r in range(m):
        G[dependent[r]] = G_top[r]
    for r in range(k):
        G[independent[r]] = G_bottom[r]
    return G


@numba.njit(cache=True)
def torque(Mr, hr, D, J1, dependent, independent, kp, kv, kf, q2, q2dot, q2_d, q2dot_d,
           q2ddot_d, lambda_d, v):
    """tau_ff of eq. (6) (n, q order): T^-T (M~ a + h~ + [(I + Kf) J1^T lambda^d; 0])."""
    m, k = dependent.shape[0], independent.shape[0]
    a = v.copy()
    a[m:] += motion_terms(q2, q2dot, q2_d, q2dot_d, q2ddot_d, kp, kv)
    y = Mr @ a + hr
    y[:m] += (1.0 + kf) * (J1.T @ lambda_d)
    y[m:] -= D.T @ y[:m]
    tau = np.empty(m + k)
    for r in range(m):
        tau[dependent[r]] = y[r]
    for r in range(k):
        tau[independent[r]] = y[m + r]
    return tau


@numba.njit(cache=True)
def control_error(Mr, J1, m, kp, kv, kf, q2, q2dot, q2ddot, q2_d, q2dot_d, q2ddot_d, lambda_,
                  lambda_d):
    """Delta_v of eq. (7) in x order, from what a controller measures."""
    n = Mr.shape[0]
    force = np.zeros(n)
    force[:m] = (1.0 + kf) * (J1.T @ (lambda_d - lambda_))
    delta_v = np.linalg.solve(Mr, force)
    delta_v[m:] += motion_terms(q2, q2dot, q2_d, q2dot_d, q2ddot_d, kp, kv) - q2ddot
    return delta_v
