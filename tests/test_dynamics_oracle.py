"""Independent oracle for mm_drake.paper.dynamics: M(q), h(q, qdot) and C(q, qdot) against Drake's
MultibodyPlant.

The plant is built here from a physical arm set (link lengths, masses, COM offsets and central
inertias), not from c1..c6, as two OPEN planar chains (no closure constraint) turning about the
world z axis with zero gravity. Drake's CalcMassMatrix / CalcBiasTerm then give the rigid-body
M(q) and C(q, v) v, which our hand-written Appendix G (corrected) formulas must match to machine
precision. Two sets (tests/arm_sets.py): the paper's (Table I "True", degenerate: c2 = c3 and
robot 1's c1, c2, c4 equal robot 2's c4, c5, c6) and DISTINCT_ARMS, whose nine lumped constants
all differ, so that every constant and every term is tested where it sits.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
)

from mm_drake.paper import dynamics
from mm_drake.paper.table_i import TABLE_I_TRUE

from arm_sets import DISTINCT_ARMS, PAPER_ARMS, lumped_parameters
from oracle import coriolis_matrix, mass_matrix_rate

_ARMS = ("three_link", "two_link")
# (max |M_drake - M|, max |h_drake - h|) allowed per set: about 10x what was measured over the
# 60 states of _states() (paper 1.07e-14 kg m^2, 5.7e-14 N m; distinct 5.3e-15, 2.1e-14).
_TOL = {"paper": (1e-13, 5e-13), "distinct": (5e-14, 2e-13)}
_TOL_ERRATA = 1e-10  # for the errata tests, where the gaps are of order 1


class _Oracle:
    """A finalized open-chain plant of one arm set, its context and the map from
    q = (q11..q22) to Drake's coordinates."""

    def __init__(self, arms: dict):
        plant = MultibodyPlant(time_step=0.0)
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
        joints = []
        for r, arm in enumerate(_ARMS):
            phys = arms[arm]
            bx, by = arms["bases"][r]
            parent = plant.AddFrame(
                FixedOffsetFrame(f"base{r + 1}", plant.world_frame(), RigidTransform([bx, by, 0.0]))
            )
            for i, (length, m, lc, izz) in enumerate(
                zip(arms["lengths"][r], phys["m"], phys["lc"], phys["Izz"])
            ):
                # Ixx, Iyy are irrelevant for rotation about z; chosen to satisfy the
                # triangle inequality with Izz.
                inertia = SpatialInertia.MakeFromCentralInertia(
                    m, [lc, 0.0, 0.0], RotationalInertia(izz, izz, izz)
                )
                body = plant.AddRigidBody(f"link{r + 1}{i + 1}", inertia)
                joints.append(
                    plant.AddJoint(
                        RevoluteJoint(
                            f"q{r + 1}{i + 1}", parent, body.body_frame(), [0.0, 0.0, 1.0]
                        )
                    )
                )
                parent = plant.AddFrame(
                    FixedOffsetFrame(
                        f"tip{r + 1}{i + 1}", body.body_frame(), RigidTransform([length, 0.0, 0.0])
                    )
                )
        plant.Finalize()
        assert plant.num_positions() == 5 and plant.num_velocities() == 5
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        # Drake index of each of our coordinates q11, q12, q13, q21, q22.
        self.pos_idx = np.array([j.position_start() for j in joints])
        self.vel_idx = np.array([j.velocity_start() for j in joints])
        assert sorted(self.pos_idx) == list(range(5))
        assert sorted(self.vel_idx) == list(range(5))

    def _set(self, q, qdot):
        qd, vd = np.zeros(5), np.zeros(5)
        qd[self.pos_idx] = q
        vd[self.vel_idx] = qdot
        self.plant.SetPositions(self.context, qd)
        self.plant.SetVelocities(self.context, vd)

    def mass_matrix(self, q):
        self._set(q, np.zeros(5))
        M = self.plant.CalcMassMatrix(self.context)
        return M[np.ix_(self.vel_idx, self.vel_idx)]

    def bias_term(self, q, qdot):
        self._set(q, qdot)
        return self.plant.CalcBiasTerm(self.context)[self.vel_idx]

    def mass_matrix_gradient(self, q, eps=1e-5):
        """dM/dq_k by central differences of Drake's M, (5, 5, 5) with k last."""
        q = np.asarray(q, dtype=float)
        return np.stack(
            [
                (self.mass_matrix(q + eps * e) - self.mass_matrix(q - eps * e)) / (2 * eps)
                for e in np.eye(5)
            ],
            axis=-1,
        )


_SETS = {
    "paper": (PAPER_ARMS, TABLE_I_TRUE),
    "distinct": (DISTINCT_ARMS, lumped_parameters(DISTINCT_ARMS)),
}


@pytest.fixture(scope="module")
def oracles():
    return {name: _Oracle(arms) for name, (arms, _) in _SETS.items()}


@pytest.fixture(scope="module")
def oracle(oracles):
    return oracles["paper"]


def _states(n=60, seed=20240517):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-math.pi, math.pi, 5), rng.uniform(-3.0, 3.0, 5)) for _ in range(n)]


def test_oracle_plant_geometry(oracle):
    """Sanity of the oracle itself: the tip of each arm sits where the kinematics say."""
    from mm_drake.paper.kinematics import tip_positions

    plant, ctx = oracle.plant, oracle.context
    q = np.array([0.3, -1.1, 0.7, 2.0, -0.4])
    oracle._set(q, np.zeros(5))
    tips = [
        plant.GetFrameByName(n).CalcPoseInWorld(ctx).translation()[:2] for n in ("tip13", "tip22")
    ]
    for got, want in zip(tips, tip_positions(q)):
        np.testing.assert_allclose(got, want, atol=1e-12)


def test_distinct_set_is_not_degenerate():
    """l1 != l2, distinct masses, COM offsets and inertias, and no two of the nine lumped
    constants c1..c6, c4'..c6' within 10 % of each other (a swap of any two would show)."""
    arms = DISTINCT_ARMS
    l1, l2, _ = arms["lengths"][0]
    assert abs(l1 - l2) > 0.1
    for key in ("m", "lc", "Izz"):
        values = arms["three_link"][key] + arms["two_link"][key]
        assert len(set(values)) == len(values), key
    k = dynamics.parameter_constants(_SETS["distinct"][1])
    assert len(k) == 9
    gaps = [abs(a - b) / max(abs(a), abs(b)) for a, b in itertools.combinations(k, 2)]
    assert min(gaps) > 0.10, min(gaps)
    # ... while the paper's set repeats four of them (which is why it cannot be the only one)
    paper = dynamics.parameter_constants(TABLE_I_TRUE)
    assert len(set(paper)) == 5


def test_physical_arms_reproduce_table_i_true():
    want_three, want_two = TABLE_I_TRUE.as_lists()
    three, two = lumped_parameters(PAPER_ARMS).as_lists()
    np.testing.assert_allclose(three, want_three, rtol=0, atol=1e-12)
    np.testing.assert_allclose(two, want_two, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", list(_SETS))
def test_mass_matrix_and_bias_match_drake(oracles, name):
    oracle, params = oracles[name], _SETS[name][1]
    states = _states()
    assert len(states) >= 50
    dM = dh = 0.0
    for q, qdot in states:
        dM = max(dM, np.max(np.abs(oracle.mass_matrix(q) - dynamics.mass_matrix(q, params))))
        dh = max(
            dh, np.max(np.abs(oracle.bias_term(q, qdot) - dynamics.bias_term(q, qdot, params)))
        )
    print(
        f"\n{name}: max |M_drake - M| = {dM:.3e}, max |h_drake - h| = {dh:.3e} over "
        f"{len(states)} states"
    )
    tol_M, tol_h = _TOL[name]
    assert dM < tol_M, dM
    assert dh < tol_h, dh


@pytest.mark.parametrize("name", list(_SETS))
def test_the_plants_compiled_terms_match_drake(oracles, name):
    """appendix_g.terms, what the plant and the controller run (the constants packed into the
    compiled kernel), gives Drake's M and h too."""
    from mm_drake.paper import appendix_g

    oracle, params = oracles[name], _SETS[name][1]
    c = np.array(dynamics.parameter_constants(params))
    tol_M, tol_h = _TOL[name]
    for q, qdot in _states():
        M, h, _, _, _ = appendix_g.terms(q, qdot, c)
        assert np.max(np.abs(oracle.mass_matrix(q) - M)) < tol_M
        assert np.max(np.abs(oracle.bias_term(q, qdot) - h)) < tol_h


def test_christoffel_structure_matches_drake(oracles):
    """On the distinct set: C is the Christoffel matrix of Drake's M (C_ij = sum_k Gamma_ijk
    qdot_k, Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2, dM/dq by central
    differences), Mdot = sum_k dM/dq_k qdot_k, Mdot - 2C is skew-symmetric and h = C qdot is
    Drake's bias term."""
    oracle, params = oracles["distinct"], _SETS["distinct"][1]
    dC = dMdot = skew = dh = 0.0
    for q, qdot in _states(20, seed=7):
        dMdq = oracle.mass_matrix_gradient(q)
        gamma = 0.5 * (dMdq + dMdq.transpose(0, 2, 1) - dMdq.transpose(2, 0, 1))
        C = coriolis_matrix(q, qdot, params)
        Mdot = mass_matrix_rate(q, qdot, params)
        dC = max(dC, np.abs(C - gamma @ qdot).max())
        dMdot = max(dMdot, np.abs(Mdot - dMdq @ qdot).max())
        S = Mdot - 2 * C
        skew = max(skew, np.abs(S + S.T).max())
        dh = max(dh, np.abs(C @ qdot - oracle.bias_term(q, qdot)).max())
    print(
        f"\nmax |C - C_drake| {dC:.2e}, |Mdot - Mdot_drake| {dMdot:.2e}, "
        f"|S + S^T| {skew:.2e}, |C qdot - h_drake| {dh:.2e}"
    )
    # Measured: C 3.2e-10 and Mdot 6.3e-10 (the rounding error of central differences at
    # eps = 1e-5), S + S^T 5.3e-15, C qdot 1.8e-14 N m; the bounds are about 10x those.
    assert dC < 3e-9, dC
    assert dMdot < 6e-9, dMdot
    assert skew < 5e-14, skew
    assert dh < 2e-13, dh


def test_appendix_g_printed_m11_is_wrong(oracle):
    """Appendix G prints M1[1,1] without the 2 c2 cos q13 term; Drake sides with ours."""
    a = TABLE_I_TRUE.three_link
    q = np.array([0.2, 0.4, 1.3, -0.5, 0.9])  # cos q12 = 0.92, cos q13 = 0.27
    printed = (
        a.c1 + a.c4 + a.c6 + 2 * (a.c2 + a.c5) * math.cos(q[1]) + 2 * a.c3 * math.cos(q[1] + q[2])
    )
    truth = oracle.mass_matrix(q)[0, 0]
    assert abs(dynamics.mass_matrix(q, TABLE_I_TRUE)[0, 0] - truth) < _TOL_ERRATA
    # The gap is 2 c2 (cos q12 - cos q13) = 0.81 kg m^2.
    assert abs(printed - truth) > 0.5


def test_appendix_g_printed_c1_is_wrong(oracle):
    """Appendix G's printed C1[1,1] = -c3 (qd12 + qd13) is not the Christoffel entry."""
    a = TABLE_I_TRUE.three_link
    q = np.array([0.2, 0.4, 1.3, -0.5, 0.9])
    qdot = np.array([1.5, -2.0, 2.5, 0.7, -1.2])
    C = coriolis_matrix(q, qdot, TABLE_I_TRUE)
    printed = -a.c3 * (qdot[1] + qdot[2])
    assert abs(printed - C[0, 0]) > 0.5
    # Substituting it into our C moves h1 by |printed - C11| qd11, far from the oracle.
    C_printed = C.copy()
    C_printed[0, 0] = printed
    truth = oracle.bias_term(q, qdot)
    assert np.max(np.abs(C @ qdot - truth)) < _TOL_ERRATA
    assert abs((C_printed @ qdot)[0] - truth[0]) > 1.0
