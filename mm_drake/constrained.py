"""Constrained dynamics of the closed chain: joint accelerations and Lagrange multipliers.

    M qddot + h = tau - G lambda - J^T lambda,      (eq. 17, with an optional force law)
    J qddot     = -Jdot qdot - 2 a J qdot - a^2 phi  (Baumgarte drift stabilisation)

solved together as one (5 + 3) KKT system. The term G lambda is an affine force feedback
tau = tau_ff - G lambda that a hybrid controller applies with the force measured at the same
instant; folding it into the KKT matrix ([M, J^T + G; J, 0]) closes that algebraic loop exactly,
as Drake's MultibodyPlant does for its implicit PD actuators.
"""
from __future__ import annotations

import numpy as np

from . import kinematics
from .dynamics import bias_term, mass_matrix
from .parameters import ModelParameters


def constrained_dynamics(q, qdot, tau, params: ModelParameters, force_gain=None,
                         stabilization: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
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
