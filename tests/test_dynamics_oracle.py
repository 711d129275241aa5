"""Independent oracle for mm_drake.dynamics: M(q) and h(q, qdot) against Drake's MultibodyPlant.

The plant is built here from the physical arm set (link lengths, masses, COM offsets and
central inertias), not from c1..c6, as two OPEN planar chains (no closure constraint) turning
about the world z axis with zero gravity. Drake's CalcMassMatrix / CalcBiasTerm then give the
rigid-body M(q) and C(q, v) v, which our hand-written Appendix G (corrected) formulas must match
to machine precision.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (FixedOffsetFrame, RevoluteJoint, RotationalInertia,
                                    SpatialInertia)

from oracle import coriolis_matrix
from mm_drake import dynamics
from mm_drake.parameters import (BASE_POSITIONS, LINK_LENGTHS, PHYSICAL_ARMS, TABLE_I_TRUE)

_ARMS = ("three_link", "two_link")
_TOL = 1e-10


class _Oracle:
    """A finalized open-chain plant, its context and the map from q = (q11..q22) to Drake."""

    def __init__(self):
        plant = MultibodyPlant(time_step=0.0)
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
        joints = []
        for r, arm in enumerate(_ARMS):
            phys = PHYSICAL_ARMS[arm]
            bx, by = BASE_POSITIONS[r]
            parent = plant.AddFrame(FixedOffsetFrame(
                f"base{r + 1}", plant.world_frame(), RigidTransform([bx, by, 0.0])))
            for i, (l, m, lc, izz) in enumerate(
                    zip(LINK_LENGTHS[r], phys["m"], phys["lc"], phys["Izz"])):
                # Ixx, Iyy are irrelevant for rotation about z; chosen to satisfy the
                # triangle inequality with Izz.
                inertia = SpatialInertia.MakeFromCentralInertia(
                    m, [lc, 0.0, 0.0], RotationalInertia(izz, izz, izz))
                body = plant.AddRigidBody(f"link{r + 1}{i + 1}", inertia)
                joints.append(plant.AddJoint(RevoluteJoint(
                    f"q{r + 1}{i + 1}", parent, body.body_frame(), [0.0, 0.0, 1.0])))
                parent = plant.AddFrame(FixedOffsetFrame(
                    f"tip{r + 1}{i + 1}", body.body_frame(), RigidTransform([l, 0.0, 0.0])))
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


@pytest.fixture(scope="module")
def oracle():
    return _Oracle()


def _states(n=60, seed=20240517):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-math.pi, math.pi, 5), rng.uniform(-3.0, 3.0, 5)) for _ in range(n)]


def test_oracle_plant_geometry(oracle):
    """Sanity of the oracle itself: the tip of each arm sits where the kinematics say."""
    from mm_drake.kinematics import tip_positions
    plant, ctx = oracle.plant, oracle.context
    q = np.array([0.3, -1.1, 0.7, 2.0, -0.4])
    oracle._set(q, np.zeros(5))
    tips = [plant.GetFrameByName(n).CalcPoseInWorld(ctx).translation()[:2]
            for n in ("tip13", "tip22")]
    for got, want in zip(tips, tip_positions(q)):
        np.testing.assert_allclose(got, want, atol=1e-12)


def test_mass_matrix_and_bias_match_drake(oracle):
    states = _states()
    assert len(states) >= 50
    dM = dh = 0.0
    for q, qdot in states:
        dM = max(dM, np.max(np.abs(oracle.mass_matrix(q) - dynamics.mass_matrix(q, TABLE_I_TRUE))))
        dh = max(dh, np.max(np.abs(oracle.bias_term(q, qdot)
                                   - dynamics.bias_term(q, qdot, TABLE_I_TRUE))))
    print(f"\nmax |M_drake - M| = {dM:.3e}, max |h_drake - h| = {dh:.3e} over {len(states)} states")
    assert dM < _TOL, dM
    assert dh < _TOL, dh


def test_physical_arms_reproduce_table_i_true():
    (m1, m2, m3), (lc1, lc2, lc3), (I1, I2, I3) = (
        PHYSICAL_ARMS["three_link"][k] for k in ("m", "lc", "Izz"))
    l1, l2, _ = LINK_LENGTHS[0]
    three = (m3 * lc3 ** 2 + I3, m3 * l2 * lc3, m3 * l1 * lc3,
             m2 * lc2 ** 2 + m3 * l2 ** 2 + I2, m2 * l1 * lc2 + m3 * l1 * l2,
             m1 * lc1 ** 2 + m2 * l1 ** 2 + m3 * l1 ** 2 + I1)
    # Robot 2: the same formulas for a 2-link arm (c4, c5, c6 with no third link).
    (n1, n2), (kc1, kc2), (J1, J2) = (PHYSICAL_ARMS["two_link"][k] for k in ("m", "lc", "Izz"))
    k1, _ = LINK_LENGTHS[1]
    two = (n2 * kc2 ** 2 + J2, n2 * k1 * kc2, n1 * kc1 ** 2 + n2 * k1 ** 2 + J1)
    want_three, want_two = TABLE_I_TRUE.as_lists()
    np.testing.assert_allclose(three, want_three, rtol=0, atol=1e-12)
    np.testing.assert_allclose(two, want_two, rtol=0, atol=1e-12)


def test_appendix_g_printed_m11_is_wrong(oracle):
    """Appendix G prints M1[1,1] without the 2 c2 cos q13 term; Drake sides with ours."""
    a = TABLE_I_TRUE.three_link
    q = np.array([0.2, 0.4, 1.3, -0.5, 0.9])  # cos q12 = 0.92, cos q13 = 0.27
    printed = (a.c1 + a.c4 + a.c6 + 2 * (a.c2 + a.c5) * math.cos(q[1])
               + 2 * a.c3 * math.cos(q[1] + q[2]))
    truth = oracle.mass_matrix(q)[0, 0]
    assert abs(dynamics.mass_matrix(q, TABLE_I_TRUE)[0, 0] - truth) < _TOL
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
    assert np.max(np.abs(C @ qdot - truth)) < _TOL
    assert abs((C_printed @ qdot)[0] - truth[0]) > 1.0
