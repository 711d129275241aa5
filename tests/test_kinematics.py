import math

import numpy as np
import pytest

from mm_drake.paper import kinematics
from mm_drake.paper.kinematics import PoseError

from conftest import FINAL_Q2, INITIAL_Q2


def random_q2(rng, n):
    """Poses on and around the paper's straight joint path, all reachable by robot 1."""
    s = rng.uniform(0, 1, size=(n, 1))
    return INITIAL_Q2 + s * (FINAL_Q2 - INITIAL_Q2) + rng.uniform(-0.05, 0.05, size=(n, 2))


def test_omega_closes_the_chain(rng):
    for q2 in random_q2(rng, 50):
        assert np.abs(kinematics.constraint(kinematics.closed_chain_pose(q2))).max() < 1e-14


def test_omega_at_the_papers_poses():
    np.testing.assert_allclose(
        np.degrees(kinematics.omega(INITIAL_Q2)), [90, -30, -120], atol=1e-12
    )
    np.testing.assert_allclose(
        np.degrees(kinematics.omega(FINAL_Q2)), [90.53, -45.63, -94.89], atol=5e-3
    )


def test_omega_derivative_matches_finite_differences(rng):
    eps = 1e-6
    for q2 in random_q2(rng, 10):
        analytic = kinematics.omega_jacobian(kinematics.closed_chain_pose(q2))
        numeric = np.column_stack(
            [
                (kinematics.omega(q2 + eps * e) - kinematics.omega(q2 - eps * e)) / (2 * eps)
                for e in np.eye(2)
            ]
        )
        np.testing.assert_allclose(analytic, numeric, atol=1e-8)


@pytest.mark.parametrize("q2_deg", [(0.0, 0.0), (0.0, 90.0), (-90.0, 0.0), (math.nan, 0.0)])
def test_omega_rejects_unreachable(q2_deg):
    with pytest.raises(PoseError, match="q2"):
        kinematics.omega(np.radians(q2_deg))


def test_omega_rejects_singular_pose():
    # robot 1's wrist 1e-8 m short of its 2 m reach: the elbow is all but stretched (q12 ~ 0)
    q21 = math.radians(90.0)

    # wrist = (1 + cos q21 + cos(q21+q22), sin q21 + sin(q21+q22)); pick q22 so |wrist| = 2
    def wrist_norm(q22):
        return math.hypot(
            1 + math.cos(q21) + math.cos(q21 + q22), math.sin(q21) + math.sin(q21 + q22)
        )

    lo, hi = 0.0, math.radians(30.0)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if wrist_norm(mid) > 2.0 - 1e-8 else (lo, mid)
    with pytest.raises(PoseError, match="singular"):
        kinematics.omega([q21, 0.5 * (lo + hi)])


def test_jacobian_and_bias_against_finite_differences(rng):
    eps = 1e-6
    for _ in range(20):
        q, qdot = rng.uniform(-3, 3, 5), rng.uniform(-2, 2, 5)
        J = kinematics.constraint_jacobian(q)
        J_fd = np.column_stack(
            [
                (kinematics.constraint(q + eps * e) - kinematics.constraint(q - eps * e))
                / (2 * eps)
                for e in np.eye(5)
            ]
        )
        np.testing.assert_allclose(J, J_fd, atol=1e-8)
        Jdot = (
            kinematics.constraint_jacobian(q + eps * qdot)
            - kinematics.constraint_jacobian(q - eps * qdot)
        ) / (2 * eps)
        np.testing.assert_allclose(kinematics.constraint_bias(q, qdot), Jdot @ qdot, atol=1e-7)


def test_tips_coincide_on_the_manifold(initial_pose):
    tip1, tip2 = kinematics.tip_positions(initial_pose)
    np.testing.assert_allclose(tip1, tip2, atol=1e-14)
    arm1, arm2 = kinematics.joint_positions(initial_pose)
    np.testing.assert_allclose(arm1[-1], tip1, atol=1e-14)
    np.testing.assert_allclose(arm2[-1], tip2, atol=1e-14)
