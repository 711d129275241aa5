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

import dataclasses as dc

import numba
import numpy as np

from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)


@dc.dataclass(frozen=True)
class Gains:
    """Kp, Kv (k each, 1/s^2 and 1/s) on x2 = q2; Kf (m, dimensionless) on the force error."""

    kp: tuple
    kv: tuple
    kf: tuple


@numba.njit(cache=True, error_model="numpy")
def solve(A, b):
    """x with A x = b (b a vector or a matrix of columns), by Gaussian elimination with partial
    pivoting: the small systems here cost less this way than through LAPACK, and an exactly
    singular A gives inf or NaN (which the trial's monitor reports) instead of an exception."""
    n = A.shape[0]
    M = A.copy()
    X = b.copy().reshape((n, -1))
    for col in range(n):
        pivot = col
        for row in range(col + 1, n):
            if abs(M[row, col]) > abs(M[pivot, col]):
                pivot = row
        if pivot != col:
            for c in range(n):
                M[col, c], M[pivot, c] = M[pivot, c], M[col, c]
            for c in range(X.shape[1]):
                X[col, c], X[pivot, c] = X[pivot, c], X[col, c]
        inverse = 1.0 / M[col, col]
        for row in range(col + 1, n):
            factor = M[row, col] * inverse
            if factor != 0.0:
                for c in range(col + 1, n):
                    M[row, c] -= factor * M[col, c]
                for c in range(X.shape[1]):
                    X[row, c] -= factor * X[col, c]
    for col in range(n - 1, -1, -1):
        inverse = 1.0 / M[col, col]
        for c in range(X.shape[1]):
            total = X[col, c]
            for k in range(col + 1, n):
                total -= M[col, k] * X[k, c]
            X[col, c] = total * inverse
    return X.reshape(b.shape)


@numba.njit(cache=True)
def dependent_step(J, phi, dependent):
    """Newton's step delta with J1 delta = phi, J1 = J[:, dependent] (solve): the `solve` of
    team_base.newton_method for the compiled teams."""
    m = dependent.shape[0]
    J1 = np.empty((m, m))
    for r in range(m):
        for c in range(m):
            J1[r, c] = J[r, dependent[c]]
    return solve(J1, phi)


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
    return solve(K, rhs)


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
    D = -solve(J1, J2)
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
    Tdot_xdot[:m] = -solve(J1, jdq)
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
    G_bottom = -(D.T @ G_top)  # T^-T = [[I, 0], [-D^T, I]]
    for r in range(m):
        G[dependent[r]] = G_top[r]
    for r in range(k):
        G[independent[r]] = G_bottom[r]
    return G


@numba.njit(cache=True)
def torque(
    Mr,
    hr,
    D,
    J1,
    dependent,
    independent,
    kp,
    kv,
    kf,
    q2,
    q2dot,
    q2_d,
    q2dot_d,
    q2ddot_d,
    lambda_d,
    v,
):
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
def control_error(
    Mr, J1, m, kp, kv, kf, q2, q2dot, q2ddot, q2_d, q2dot_d, q2ddot_d, lambda_, lambda_d
):
    """Delta_v of eq. (7) in x order, from what a controller measures."""
    n = Mr.shape[0]
    force = np.zeros(n)
    force[:m] = (1.0 + kf) * (J1.T @ (lambda_d - lambda_))
    delta_v = solve(Mr, force)
    delta_v[m:] += motion_terms(q2, q2dot, q2_d, q2dot_d, q2ddot_d, kp, kv) - q2ddot
    return delta_v


# ---------------------------------------------------------------- what the systems evaluate
# One compiled call per evaluation: the blocks of the diagram read their whole input vectors
# (the state (q, qdot), the reference (q2^d, q2dot^d, q2ddot^d, lambda^d)) and split them here.


@numba.njit(cache=True)
def plant_outputs(M, h, J, jdq, phi, x, tau, G, a):
    """The plant's cached solution (layout.solution_layout): qddot, lambda, the applied torque
    tau - G lambda, then the state derivative (qdot, qddot)."""
    n, m = M.shape[0], J.shape[0]
    qdot = x[n:]
    solution = kkt_solution(M, h, J, jdq, phi, qdot, tau, G, a)
    out = np.empty(4 * n + m)
    out[: n + m] = solution
    out[n + m : 2 * n + m] = tau - G @ solution[n:]
    out[2 * n + m : 3 * n + m] = qdot
    out[3 * n + m :] = solution[:n]
    return out


@numba.njit(cache=True)
def _split(x, r, independent, m):
    """(q2, q2dot) from the state and (q2^d, q2dot^d, q2ddot^d, lambda^d) from the reference."""
    k = independent.shape[0]
    n = x.shape[0] // 2
    q2, q2dot = np.empty(k), np.empty(k)
    for c in range(k):
        q2[c] = x[independent[c]]
        q2dot[c] = x[n + independent[c]]
    return q2, q2dot, r[:k], r[k : 2 * k], r[2 * k : 3 * k], r[3 * k : 3 * k + m]


@numba.njit(cache=True)
def controller_outputs(Mr, hr, D, J1, dependent, independent, kp, kv, kf, x, r, v):
    """(tau_ff, G) of eq. (6) at the state x and the reference r."""
    q2, q2dot, q2_d, q2dot_d, q2ddot_d, lambda_d = _split(x, r, independent, dependent.shape[0])
    return (
        torque(
            Mr,
            hr,
            D,
            J1,
            dependent,
            independent,
            kp,
            kv,
            kf,
            q2,
            q2dot,
            q2_d,
            q2dot_d,
            q2ddot_d,
            lambda_d,
            v,
        ),
        force_gain(D, J1, dependent, independent, kf),
    )


@numba.njit(cache=True)
def controller_error(Mr, J1, independent, kp, kv, kf, x, r, q2ddot, lambda_):
    """Delta_v of eq. (7) at the state x, the reference r, the estimated q2'' and the force."""
    m = J1.shape[0]
    q2, q2dot, q2_d, q2dot_d, q2ddot_d, lambda_d = _split(x, r, independent, m)
    return control_error(
        Mr, J1, m, kp, kv, kf, q2, q2dot, q2ddot, q2_d, q2dot_d, q2ddot_d, lambda_, lambda_d
    )
