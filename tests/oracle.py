"""Readable matrix forms of the package's equations, the references the tests compare the
package's compiled code with: the constrained dynamics as one KKT solve, the Christoffel C and
Mdot, the controller's reduced model, eqs. (6) and (7), and the model error eta. Written the way
the equations read (numpy matrices, np.linalg.solve); nothing in the package calls them."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from mm_drake.chain.closed_chain import Gains
from mm_drake.paper import kinematics
from mm_drake.paper.dynamics import bias_term, mass_matrix
from mm_drake.paper.table_i import ModelParameters

# ---------------------------------------------------------------- dynamics (eq. 17)


def coriolis_matrix(q, qdot, params: ModelParameters) -> np.ndarray:
    """C(q, qdot), (5, 5): the Christoffel-symbol Coriolis/centrifugal matrix (C1 corrected)."""
    a, b = params.three_link, params.two_link
    s2, s3, s23 = math.sin(q[1]), math.sin(q[2]), math.sin(q[1] + q[2])
    d1, d2, d3 = qdot[0], qdot[1], qdot[2]
    p = a.c2 * s3
    r = a.c3 * s23
    k = a.c5 * s2
    C = np.zeros((5, 5))
    C[0] = (
        -k * d2 - p * d3 - r * (d2 + d3),
        -k * (d1 + d2) - p * d3 - r * (d1 + d2 + d3),
        -(p + r) * (d1 + d2 + d3),
        0.0,
        0.0,
    )
    C[1, :3] = ((k + r) * d1 - p * d3, -p * d3, -p * (d1 + d2 + d3))
    C[2, :3] = ((p + r) * d1 + p * d2, p * (d1 + d2), 0.0)
    sb = b.c5 * math.sin(q[4])
    e1, e2 = qdot[3], qdot[4]
    C[3, 3:] = (-sb * e2, -sb * (e1 + e2))
    C[4, 3:] = (sb * e1, 0.0)
    return C


def mass_matrix_rate(q, qdot, params: ModelParameters) -> np.ndarray:
    """Mdot = sum_k dM/dq_k qdot_k, (5, 5); with C it gives the skew-symmetry check."""
    a, b = params.three_link, params.two_link
    s2, s3, s23 = math.sin(q[1]), math.sin(q[2]), math.sin(q[1] + q[2])
    d2, d3 = qdot[1], qdot[2]
    w23 = a.c3 * s23 * (d2 + d3)
    m11 = -2 * (a.c5 * s2 * d2 + a.c2 * s3 * d3 + w23)
    m12 = -(a.c5 * s2 * d2 + 2 * a.c2 * s3 * d3 + w23)
    m13 = -(a.c2 * s3 * d3 + w23)
    m22 = -2 * a.c2 * s3 * d3
    m23 = -a.c2 * s3 * d3
    nb = -b.c5 * math.sin(q[4]) * qdot[4]
    return np.array(
        [
            [m11, m12, m13, 0.0, 0.0],
            [m12, m22, m23, 0.0, 0.0],
            [m13, m23, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 2 * nb, nb],
            [0.0, 0.0, 0.0, nb, 0.0],
        ]
    )


def constrained_dynamics(
    q, qdot, tau, params: ModelParameters, force_gain=None, stabilization: float = 20.0
) -> tuple[np.ndarray, np.ndarray]:
    """(qddot (5,), lambda (3,)) of the closed chain under tau_ff = tau and force law G.

    force_gain: G (5, 3) or None for none; stabilization: the Baumgarte rate a in 1/s
    (critically damped: the constraint error obeys e'' + 2 a e' + a^2 e = 0); 0 turns it off.
    """
    q = np.asarray(q, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    J = kinematics.constraint_jacobian(q)
    K = np.zeros((8, 8))
    K[:5, :5] = mass_matrix(q, params)
    K[:5, 5:] = J.T if force_gain is None else J.T + force_gain
    K[5:, :5] = J
    rhs = np.empty(8)
    rhs[:5] = np.asarray(tau, dtype=float) - bias_term(q, qdot, params)
    rhs[5:] = -kinematics.constraint_bias(q, qdot)
    if stabilization:
        a = stabilization
        rhs[5:] -= 2 * a * (J @ qdot) + a * a * kinematics.constraint(q)
    solution = np.linalg.solve(K, rhs)
    return solution[:5], solution[5:]


# ---------------------------------------------------------------- the controller (eqs. 3, 6, 7)


@dc.dataclass(frozen=True)
class ReducedModel:
    """The controller's model at (q2, q2dot), eq. (3): M~ = T^T M T, h~ = T^T (M Tdot xdot + h)."""

    dOmega: np.ndarray  # (3, 2)
    J1: np.ndarray  # (3, 3): the columns of J for qbar1
    M_reduced: np.ndarray  # M~ (5, 5)
    h_reduced: np.ndarray  # h~ (5,)


def reduced_model(q2, q2dot, params: ModelParameters) -> ReducedModel:
    q2 = np.asarray(q2, dtype=float)
    q2dot = np.asarray(q2dot, dtype=float)
    q = kinematics.closed_chain_pose(q2)
    J = kinematics.constraint_jacobian(q)
    J1 = J[:, :3]
    dOmega = -np.linalg.solve(J1, J[:, 3:])
    qdot = np.concatenate([dOmega @ q2dot, q2dot])  # T xdot with xdot1 = 0
    Tdot_xdot = np.zeros(5)
    Tdot_xdot[:3] = -np.linalg.solve(J1, kinematics.constraint_bias(q, qdot))
    M = mass_matrix(q, params)
    T = np.eye(5)
    T[:3, 3:] = dOmega
    return ReducedModel(
        dOmega=dOmega,
        J1=J1,
        M_reduced=T.T @ M @ T,
        h_reduced=T.T @ (M @ Tdot_xdot + bias_term(q, qdot, params)),
    )


def _inverse_transpose_T(model: ReducedModel, y):
    """T^-T y: T^-1 = [[I, -dOmega], [0, I]]."""
    tau = np.array(y, dtype=float)
    tau[3:] -= model.dOmega.T @ tau[:3]
    return tau


def commanded_acceleration(
    model: ReducedModel, gains: Gains, q2, q2dot, q2_d, q2dot_d, q2ddot_d, v
):
    """a = xddot^d + E2^T Kv E2 (xdot^d - xdot) + E2^T Kp E2 (x^d - x) + v, (5,)."""
    a = np.array(v, dtype=float)
    a[3:] += (
        q2ddot_d + np.asarray(gains.kv) * (q2dot_d - q2dot) + np.asarray(gains.kp) * (q2_d - q2)
    )
    return a


def torque_and_force_gain(model: ReducedModel, gains: Gains, a, lambda_d):
    """Eq. (6) as tau = tau_ff - G lambda: returns (tau_ff (5,), G (5, 3)).

    T^T tau = M~ a + h~ + E1^T Kf E1 T^T (f^d - f) + T^T f^d, with f = J^T lambda and
    T^T J^T = [J1^T; 0], so T^T tau = M~ a + h~ + [(I + Kf) J1^T lambda_d - Kf J1^T lambda; 0].
    """
    kf = np.asarray(gains.kf)
    y = model.M_reduced @ a + model.h_reduced
    y[:3] += (1.0 + kf) * (model.J1.T @ lambda_d)
    G_top = kf[:, None] * model.J1.T
    G = np.vstack([G_top, -model.dOmega.T @ G_top])
    return _inverse_transpose_T(model, y), G


def control_error(
    model: ReducedModel, gains: Gains, q2, q2dot, q2ddot, q2_d, q2dot_d, q2ddot_d, lambda_, lambda_d
):
    """Delta_v of eq. (7), from what a controller measures (q2, q2dot, an estimate of q2ddot,
    the force lambda): Delta_v = e_x'' + Kv e_x' + Kp e_x + M~^-1 (Kf_bar + T^T)(f^d - f).
    """
    kf = np.asarray(gains.kf)
    force = np.zeros(5)
    force[:3] = (1.0 + kf) * (model.J1.T @ (np.asarray(lambda_d) - lambda_))
    delta_v = np.linalg.solve(model.M_reduced, force)
    delta_v[3:] += (
        np.asarray(q2ddot_d)
        - q2ddot
        + np.asarray(gains.kv) * (q2dot_d - q2dot)
        + np.asarray(gains.kp) * (q2_d - q2)
    )
    return delta_v


def model_error(q2, q2dot, q2ddot, nominal: ModelParameters, true: ModelParameters):
    """eta = (M~^-1 Mbar - I) xddot + M~^-1 (hbar - h~) of eq. (7): what v must equal for zero
    control error. Needs the true parameters: for tests and analysis, never the controller."""
    est = reduced_model(q2, q2dot, nominal)
    tru = reduced_model(q2, q2dot, true)
    xddot = np.concatenate([np.zeros(3), q2ddot])
    return (
        np.linalg.solve(est.M_reduced, tru.M_reduced @ xddot + tru.h_reduced - est.h_reduced)
        - xddot
    )
