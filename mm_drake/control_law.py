"""The modified computed-torque law of eq. (6) and the control error of eq. (7), pure math.

x = (qbar1 - Omega(qbar2), qbar2), q = Q(x), T = dQ/dx = [[I3, dOmega], [0, I2]]. The
controller's model (M~, h~) is evaluated on the constraint manifold q~ = (Omega(q2), q2),
qdot~ = T xdot with x1 = 0, so it reads only q2 and q2dot of the measured state, as the paper's
reduction (x1 = 0) implies.
"""
from __future__ import annotations

import dataclasses as dc

import numpy as np

from . import kinematics
from .dynamics import bias_term, mass_matrix
from .parameters import ModelParameters


@dc.dataclass(frozen=True)
class Gains:
    """Kp, Kv (2 each, 1/s^2 and 1/s) on x2 = q2; Kf (3, dimensionless) on the force error."""
    kp: tuple
    kv: tuple
    kf: tuple


@dc.dataclass(frozen=True)
class ReducedModel:
    """The controller's model at (q2, q2dot), eq. (3): M~ = T^T M T, h~ = T^T (M Tdot xdot + h)."""
    dOmega: np.ndarray   # (3, 2)
    J1: np.ndarray       # (3, 3): the columns of J for qbar1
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
    return ReducedModel(dOmega=dOmega, J1=J1, M_reduced=T.T @ M @ T,
                        h_reduced=T.T @ (M @ Tdot_xdot + bias_term(q, qdot, params)))


def _inverse_transpose_T(model: ReducedModel, y):
    """T^-T y: T^-1 = [[I, -dOmega], [0, I]]."""
    tau = np.array(y, dtype=float)
    tau[3:] -= model.dOmega.T @ tau[:3]
    return tau


def commanded_acceleration(model: ReducedModel, gains: Gains, q2, q2dot, q2_d, q2dot_d, q2ddot_d,
                           v):
    """a = xddot^d + E2^T Kv E2 (xdot^d - xdot) + E2^T Kp E2 (x^d - x) + v, (5,)."""
    a = np.array(v, dtype=float)
    a[3:] += (q2ddot_d + np.asarray(gains.kv) * (q2dot_d - q2dot)
              + np.asarray(gains.kp) * (q2_d - q2))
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


def control_error(model: ReducedModel, gains: Gains, q2, q2dot, q2ddot, q2_d, q2dot_d, q2ddot_d,
                  lambda_, lambda_d):
    """Delta_v of eq. (7), from what a controller measures (q2, q2dot, an estimate of q2ddot,
    the force lambda): Delta_v = e_x'' + Kv e_x' + Kp e_x + M~^-1 (Kf_bar + T^T)(f^d - f).
    """
    kf = np.asarray(gains.kf)
    force = np.zeros(5)
    force[:3] = (1.0 + kf) * (model.J1.T @ (np.asarray(lambda_d) - lambda_))
    delta_v = np.linalg.solve(model.M_reduced, force)
    delta_v[3:] += (np.asarray(q2ddot_d) - q2ddot + np.asarray(gains.kv) * (q2dot_d - q2dot)
                    + np.asarray(gains.kp) * (q2_d - q2))
    return delta_v


def model_error(q2, q2dot, q2ddot, nominal: ModelParameters, true: ModelParameters):
    """eta = (M~^-1 Mbar - I) xddot + M~^-1 (hbar - h~) of eq. (7): what v must equal for zero
    control error. Needs the true parameters: for tests and analysis, never the controller."""
    est = reduced_model(q2, q2dot, nominal)
    tru = reduced_model(q2, q2dot, true)
    xddot = np.concatenate([np.zeros(3), q2ddot])
    return (np.linalg.solve(est.M_reduced, tru.M_reduced @ xddot + tru.h_reduced - est.h_reduced)
            - xddot)
