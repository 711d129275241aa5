"""A spatial team whose terms come from its MultibodyPlant, called from Python at each
evaluation: `CalculatorTeam`, SpatialTeam as it was before its math was compiled on the tree
(mm_drake.chain.spatial_kernel). It is the oracle of tests/test_spatial_kernel.py and the "before"
of
`scripts/benchmark.py --spatial`, and is not used by the trials.

At (q, qdot) on one plant Context per inertial parameter vector (SpatialTeam.context):

    M = CalcMassMatrix,  h = CalcBiasTerm - CalcGravityGeneralizedForces
    J_T, J_G = CalcJacobianSpatialVelocity (kV, the frame, its origin, world, world)
    a_T, a_G = CalcBiasSpatialAcceleration (the same)

and the grasp rows of mm_drake.teams.spatial (grasp_rows, grasp_bias_rows) on them; Newton's Omega
in Python on the same residual.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from ..chain import closed_chain
from .base import NEWTON_ITERATIONS, NEWTON_TOLERANCE
from .spatial import GRASP_ROWS, SpatialTeam, grasp_bias_rows, grasp_rows
from .spatial_description import load_spatial_description

_KV = JacobianWrtVariable.kV
_ZERO = np.zeros(3)


def _array(a) -> np.ndarray:
    """A copy as the compiled path passes its arrays (float64, C order, writeable): the grasp
    rows it shares with that path then compile once."""
    return np.array(a, dtype=float, order="C")


class CalculatorTeam(SpatialTeam):
    """SpatialTeam with M, h, the grasp frames' poses, Jacobians and bias accelerations from
    MultibodyPlant at every evaluation (see the module's docstring)."""

    def _columns(self, A):
        return _array(A if self._identity else A[..., self._order])

    def _grasp_kinematics(self, context):
        """(phi (m), J (m x n, team order), per holder (R_WT, R_WG, J_T, J_G))."""
        plant, world = self._plant, self._plant.world_frame()
        m, n = self.sizes.constraints, self.sizes.joints
        phi, J, parts = np.empty(m), np.empty((m, n)), []
        for i, (T, G) in enumerate(zip(self.model.targets, self._grasps)):
            X_WT, X_WG = T.CalcPoseInWorld(context), G.CalcPoseInWorld(context)
            R_WT, R_WG = _array(X_WT.rotation().matrix()), _array(X_WG.rotation().matrix())
            J_T = self._columns(
                plant.CalcJacobianSpatialVelocity(context, _KV, T, _ZERO, world, world)
            )
            J_G = self._columns(
                plant.CalcJacobianSpatialVelocity(context, _KV, G, _ZERO, world, world)
            )
            p_WT, p_WG = _array(X_WT.translation()), _array(X_WG.translation())
            grasp_rows(R_WT, R_WG, p_WT, p_WG, J_T, J_G, phi, J, GRASP_ROWS * i)
            parts.append((R_WT, R_WG, J_T, J_G))
        return phi, J, parts

    def _grasp_bias(self, context, qdot, parts) -> np.ndarray:
        """Jdot qdot (m) at the context's state."""
        plant, world = self._plant, self._plant.world_frame()
        jdq = np.empty(self.sizes.constraints)
        for i, (T, G, (R_WT, R_WG, J_T, J_G)) in enumerate(
            zip(self.model.targets, self._grasps, parts)
        ):
            a_T = plant.CalcBiasSpatialAcceleration(context, _KV, T, _ZERO, world, world)
            a_G = plant.CalcBiasSpatialAcceleration(context, _KV, G, _ZERO, world, world)
            a_T, a_G = _array(a_T.get_coeffs()), _array(a_G.get_coeffs())
            grasp_bias_rows(R_WT, R_WG, J_T, J_G, _array(qdot), a_T, a_G, jdq, GRASP_ROWS * i)
        return jdq

    def _dynamics(self, context):
        """(M, h) in team order at the context's state."""
        plant = self._plant
        M = np.ascontiguousarray(plant.CalcMassMatrix(context))
        h = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
        if self._identity:
            return M, h
        return M[np.ix_(self._order, self._order)], h[self._order]

    def terms(self, q, qdot, params):
        context = self.context(params)
        qdot = np.asarray(qdot, float)
        self._set(context, q, qdot)
        phi, J, parts = self._grasp_kinematics(context)
        M, h = self._dynamics(context)
        return M, h, phi, J, self._grasp_bias(context, qdot, parts)

    def plant_outputs(self, x, tau, G, params, stabilization: float) -> np.ndarray:
        n = self.sizes.joints
        x, tau, G = (np.asarray(a, float) for a in (x, tau, G))
        M, h, phi, J, jdq = self.terms(x[:n], x[n:], params)
        return closed_chain.plant_outputs(M, h, J, jdq, phi, x, tau, G, float(stabilization))

    def controller_model(self, x, r, v, guess, params, gains):
        n = self.sizes.joints
        kp, kv, kf = (np.asarray(g, float) for g in gains)
        x, r = np.asarray(x, float), np.asarray(r, float)
        q2, q2dot = x[self._independent], x[n + self._independent]
        q = self.solve_closure(q2, guess)
        Mr, hr, D, J1 = self.manifold_model(q, q2dot, params)
        tau, G = closed_chain.controller_outputs(
            Mr, hr, D, J1, self._dependent, self._independent, kp, kv, kf, x, r,
            np.asarray(v, float),
        )  # fmt: skip
        return q, tau, G, Mr, J1

    def residual_and_jacobian(self, q):
        context = self._kinematic_context
        self._set(context, q)
        phi, J, _ = self._grasp_kinematics(context)
        return phi, J

    def manifold_model(self, q, q2dot, params):
        context = self.context(params)
        self._set(context, q)
        _, J, parts = self._grasp_kinematics(context)
        qdot, D, J1 = closed_chain.manifold_velocity(
            J, np.asarray(q2dot, float), self._dependent, self._independent
        )
        self._set(context, q, qdot)
        M, h = self._dynamics(context)
        jdq = self._grasp_bias(context, qdot, parts)
        Mr, hr = closed_chain.reduced_model(M, h, jdq, D, J1, self._dependent, self._independent)
        return Mr, hr, D, J1

    def solve_closure(self, q2, guess) -> np.ndarray:
        q = np.array(guess, float)
        q[self._independent] = q2
        dependent = self._dependent
        phi, J = self.residual_and_jacobian(q)
        size = np.abs(phi).max()
        for _ in range(NEWTON_ITERATIONS):
            if size <= NEWTON_TOLERANCE:
                return q
            delta = np.linalg.solve(J[:, dependent], phi)
            scale = 1.0
            for _ in range(30):
                trial = q.copy()
                trial[dependent] -= scale * delta
                phi_t, J_t = self.residual_and_jacobian(trial)
                size_t = np.abs(phi_t).max()
                if size_t < size or size_t <= NEWTON_TOLERANCE:
                    break
                scale *= 0.5
            q, phi, J, size = trial, phi_t, J_t, size_t
        if size <= NEWTON_TOLERANCE and np.isfinite(q).all():
            return q
        raise self.not_closed(q2, size)


def load_calculator_team(name_or_path: str) -> CalculatorTeam:
    """A CalculatorTeam of a spatial description (a new one per call)."""
    return CalculatorTeam(load_spatial_description(name_or_path))
