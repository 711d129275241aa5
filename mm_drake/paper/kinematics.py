"""Closed-chain kinematics of the two arms (section 6 of the paper).

q = (q11, q12, q13, q21, q22). Robot 1 (links 1, 1, 0.5 m) stands at (0, 0), robot 2 (links 1,
0.5 m) at (1, 0). The tips coincide and the two last links form one common link, so the five
joints obey three constraints phi(q) = 0: tip x, tip y and orientation.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)
from .table_i import BASE_POSITIONS, LINK_LENGTHS

_L1, _L2 = LINK_LENGTHS
_B2X = BASE_POSITIONS[1][0]


def tip_positions(q) -> tuple[np.ndarray, np.ndarray]:
    """The tip (x, y) of robot 1 and of robot 2, in m."""
    x1, x2, x3, y1, y2, y3, v1, v2, z1, z2 = link_vectors(_array(q))
    return np.array([x1 + x2 + x3, y1 + y2 + y3]), np.array([_B2X + v1 + v2, z1 + z2])


def joint_positions(q) -> tuple[np.ndarray, np.ndarray]:
    """Every joint and tip of each arm, (4, 2) for robot 1 and (3, 2) for robot 2, for drawing."""
    angles1 = np.cumsum(q[:3])
    angles2 = np.cumsum(q[3:])
    steps1 = np.c_[np.cos(angles1), np.sin(angles1)] * np.array(_L1)[:, None]
    steps2 = np.c_[np.cos(angles2), np.sin(angles2)] * np.array(_L2)[:, None]
    arm1 = np.vstack([BASE_POSITIONS[0], BASE_POSITIONS[0] + np.cumsum(steps1, axis=0)])
    arm2 = np.vstack([BASE_POSITIONS[1], BASE_POSITIONS[1] + np.cumsum(steps2, axis=0)])
    return arm1, arm2


def constraint(q) -> np.ndarray:
    """phi1..phi3 of section 6: tip x, tip y (m) and orientation (rad) mismatch."""
    return np.array(constraint_values(_array(q)))


def constraint_jacobian(q) -> np.ndarray:
    """J = d phi / dq, (3, 5)."""
    jx, jy = jacobian_rows(link_vectors(_array(q)))
    return np.array([jx, jy, (1.0, 1.0, 1.0, -1.0, -1.0)])


def constraint_bias(q, qdot) -> np.ndarray:
    """Jdot qdot, (3,): the constraint acceleration at zero joint acceleration."""
    return np.array([*jdot_qdot(link_vectors(_array(q)), _array(qdot)), 0.0])


def _array(x) -> np.ndarray:
    return np.asarray(x, dtype=float)


class PoseError(ValueError):
    """q2 is out of the closed chain's reach or at a singular pose of robot 1."""


def omega(q2, singular_margin: float = 1e-6) -> np.ndarray:
    """qbar1 = Omega(qbar2): robot 1's joints that close the chain (analytic IK).

    On the elbow branch of the paper's initial pose (q12 < 0). Raises PoseError when robot 1's
    wrist is out of reach or so close to a fully stretched or folded elbow (|cos q12| > 1 -
    singular_margin) that Omega is not differentiable there.
    """
    return np.array(omega_angles(float(q2[0]), float(q2[1]), singular_margin))


def omega_angles(q21: float, q22: float, singular_margin: float = 1e-6) -> tuple:
    """Omega(q21, q22) as a tuple (q11, q12, q13) of floats; raises PoseError as omega does."""
    status, q11, q12, q13, wx, wy, cos12 = omega_core(q21, q22, singular_margin)
    if status == OMEGA_NOT_FINITE:
        raise PoseError(f"q2 = {q21!r}, {q22!r}: must be finite")
    l1, l2 = _L1[0], _L1[1]
    if status == OMEGA_OUT_OF_REACH:
        raise PoseError(
            f"q2 = ({math.degrees(q21):.3f}, {math.degrees(q22):.3f}) deg is out of reach: "
            f"robot 1's wrist is {math.hypot(wx, wy):.4f} m from its base, reach is "
            f"[{abs(l1 - l2):.1f}, {l1 + l2:.1f}] m"
        )
    if status == OMEGA_SINGULAR:
        raise PoseError(
            f"q2 = ({math.degrees(q21):.3f}, {math.degrees(q22):.3f}) deg is a singular pose of "
            f"robot 1 (elbow q12 within {math.degrees(math.sqrt(2 * singular_margin)):.3f} deg "
            "of 0 or 180 deg)"
        )
    return q11, q12, q13


OMEGA_OK, OMEGA_NOT_FINITE, OMEGA_OUT_OF_REACH, OMEGA_SINGULAR = 0, 1, 2, 3


@numba.njit(cache=True)
def omega_core(q21, q22, singular_margin):
    """(status, q11, q12, q13, wx, wy, cos q12) of Omega(q21, q22), compiled: status OMEGA_OK,
    or why there is no Omega (robot 1's wrist (wx, wy) out of reach, a singular elbow)."""
    # robot 1's wrist = common tip moved back along the common link (robot 1's last link
    # points opposite to robot 2's).
    wx = _B2X + _L2[0] * math.cos(q21) + (_L2[1] + _L1[2]) * math.cos(q21 + q22)
    wy = _L2[0] * math.sin(q21) + (_L2[1] + _L1[2]) * math.sin(q21 + q22)
    if not (math.isfinite(wx) and math.isfinite(wy)):
        return 1, 0.0, 0.0, 0.0, wx, wy, 0.0
    l1, l2 = _L1[0], _L1[1]
    cos12 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if abs(cos12) > 1.0:
        return 2, 0.0, 0.0, 0.0, wx, wy, cos12
    if abs(cos12) > 1.0 - singular_margin:
        return 3, 0.0, 0.0, 0.0, wx, wy, cos12
    q12 = -math.acos(cos12)
    q11 = math.atan2(wy, wx) - math.atan2(l2 * math.sin(q12), l1 + l2 * math.cos(q12))
    q13 = q21 + q22 - math.pi - q11 - q12
    return 0, q11, q12, q13, wx, wy, cos12


def omega_jacobian(q) -> np.ndarray:
    """dOmega/dqbar2 = -J1^-1 J2 at a pose q on the constraint manifold, (3, 2)."""
    J = constraint_jacobian(q)
    return -np.linalg.solve(J[:, :3], J[:, 3:])


def closed_chain_pose(q2) -> np.ndarray:
    """Q(x) at x1 = 0: the full pose (Omega(q2), q2), (5,)."""
    return np.concatenate([omega(q2), np.asarray(q2, dtype=float)])


# ---------------------------------------------------------------- scalar path
# Compiled (numba): the simulation evaluates them thousands of times per trial
# (mm_drake.paper.appendix_g). The array functions above are built on them.


@numba.njit(cache=True)
def link_vectors(q) -> tuple:
    """The links as vectors, (x1, x2, x3, y1, y2, y3) of robot 1 and (v1, v2, z1, z2) of
    robot 2 (x, v: the x components, y, z: the y components), floats."""
    l11, l12, l13 = _L1
    l21, l22 = _L2
    a1 = q[0]
    a2 = a1 + q[1]
    a3 = a2 + q[2]
    b1 = q[3]
    b2 = b1 + q[4]
    return (
        l11 * math.cos(a1),
        l12 * math.cos(a2),
        l13 * math.cos(a3),
        l11 * math.sin(a1),
        l12 * math.sin(a2),
        l13 * math.sin(a3),
        l21 * math.cos(b1),
        l22 * math.cos(b2),
        l21 * math.sin(b1),
        l22 * math.sin(b2),
    )


@numba.njit(cache=True)
def jacobian_rows(links) -> tuple:
    """(jx, jy): the first two rows of J from link_vectors (5-tuples); the third row of J is
    (1, 1, 1, -1, -1)."""
    x1, x2, x3, y1, y2, y3, v1, v2, z1, z2 = links
    c2 = x2 + x3
    s2 = y2 + y3
    return ((-(y1 + s2), -s2, -y3, z1 + z2, z2), (x1 + c2, c2, x3, -(v1 + v2), -v2))


@numba.njit(cache=True)
def jdot_qdot(links, qdot) -> tuple:
    """The first two entries of Jdot qdot = constraint_bias(q, qdot) (the third is 0)."""
    x1, x2, x3, y1, y2, y3, v1, v2, z1, z2 = links
    w1 = qdot[0]
    w2 = w1 + qdot[1]
    w3 = w2 + qdot[2]
    u1 = qdot[3]
    u2 = u1 + qdot[4]
    w1, w2, w3, u1, u2 = w1 * w1, w2 * w2, w3 * w3, u1 * u1, u2 * u2
    return (
        v1 * u1 + v2 * u2 - x1 * w1 - x2 * w2 - x3 * w3,
        z1 * u1 + z2 * u2 - y1 * w1 - y2 * w2 - y3 * w3,
    )


@numba.njit(cache=True)
def constraint_terms(q, qdot) -> tuple:
    """phi, J and Jdot qdot in one pass, as Python floats (no numpy arrays):
    (jx, jy, phi, jdot_qdot) with jx, jy the first two rows of J (5-tuples; the third row is
    (1, 1, 1, -1, -1)), phi = constraint(q) (3) and jdot_qdot = constraint_bias(q, qdot)[:2]
    (its third entry is 0)."""
    links = link_vectors(q)
    jx, jy = jacobian_rows(links)
    return jx, jy, _phi(jx, jy, q), jdot_qdot(links, qdot)


@numba.njit(cache=True)
def _phi(jx, jy, q) -> tuple:
    # tip 1 = (jy[0], -jx[0]); tip 2 = (base x - jy[3], jx[3])
    return (jy[0] + jy[3] - _B2X, -jx[0] - jx[3], q[0] + q[1] + q[2] - q[3] - q[4] + math.pi)


@numba.njit(cache=True)
def constraint_values(q) -> tuple:
    """constraint(q) as a 3-tuple of floats."""
    jx, jy = jacobian_rows(link_vectors(q))
    return _phi(jx, jy, q)
