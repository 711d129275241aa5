"""A planar team of serial arms holding one rigid object: closure constraints and joint-space
dynamics from general planar-chain formulas, compiled with numba.

Joints: q concatenates the arms' joints, arm after arm. Link a of an arm (0-based) has the
absolute angle theta_a = base angle + q_0 + ... + q_a; its frame has its origin at joint a and
its x axis along the link, so the arm's tip frame is (l_last, 0) in its last link's frame.

Kinematics. The object is held rigidly: grasp 0's arm (the carrying arm, A) holds it at its tip
frame, and every other grasp i puts arm i's tip frame at the object's grasp i, so that with
r_i = (grasp 0)^-1 (grasp i), the relative pose of grasp i seen from grasp 0,

    phi_i = (p_A + R(theta_A) r_i.position - p_i,  theta_A + r_i.angle - theta_i)    (3 per grasp)

For the paper's pair (robot 1 carrying, robot 2's grasp turned by pi) these are phi1..phi3 of
section 6, so the multipliers are the paper's lambda.

Dynamics. With the link-pair coefficients of an arm, A (symmetric), B (antisymmetric) and the
first moments Gamma_a (2-vectors in link a's frame), the kinetic and potential energies are

    T = 1/2 sum_ab N_ab(theta) theta_a' theta_b',  N_ab = A_ab cos(theta_a - theta_b)
                                                         + B_ab sin(theta_a - theta_b),
    V = -g . sum_a R(theta_a) Gamma_a,

so that, with S the map theta' = S q' (ones below the diagonal, per arm),

    M = S^T N S,   h = S^T (h_theta - tau_g_theta),
    h_theta_a = sum_b (A_ab sin(theta_a - theta_b) - B_ab cos(theta_a - theta_b)) theta_b'^2,
    tau_g_theta_a = g . R(theta_a) (-Gamma_ay, Gamma_ax)

(M qddot + h = tau - J^T lambda; h holds C qdot and minus gravity). A physical arm gives
A_aa = J_a + l_a^2 m_(>a), Gamma_a = (l_a m_(>a) + m_a c_ax, m_a c_ay), A_ab = l_a Gamma_bx and
B_ab = l_a Gamma_by for a < b (J_a the inertia about joint a, m_(>a) the mass beyond link a,
c_a the centre of mass in link a's frame). The paper's c1..c6 are robot 1's A (c6, c5, c3;
c4, c2; c1): A and B may also be given directly, as Table I's "Estimated" set, which no
physical arm with the paper's link lengths reproduces (c2 != c3 while l1 = l2).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)

# The dynamic parameters of a team, flattened (the plant's numeric parameter): A (n x n, block
# diagonal), B (n x n), Gamma (n x 2), then gravity g (2).


class TeamKinematics(NamedTuple):
    """The geometry of a planar team as arrays (the compiled functions' input)."""

    lengths: np.ndarray  # (n,) link length of each joint's link, m
    arm: np.ndarray  # (n,) int: the arm of each joint
    first: np.ndarray  # (N,) int: first joint of each arm
    last: np.ndarray  # (N,) int: last joint of each arm
    base: np.ndarray  # (N, 3): base x, y (m) and angle (rad) of each arm
    carrier: int  # the arm of grasp 0, which carries the object
    holders: np.ndarray  # (G - 1,) int: the arms of grasps 1 .. G-1
    relative: np.ndarray  # (G - 1, 3): r_i = (grasp 0)^-1 (grasp i): x, y, angle

    @property
    def joints(self) -> int:
        return len(self.lengths)

    @property
    def constraints(self) -> int:
        return 3 * len(self.holders)


def parameter_count(n: int) -> int:
    return 2 * n * n + 2 * n + 2


def pack_parameters(A, B, Gamma, gravity) -> np.ndarray:
    return np.concatenate([np.ravel(A), np.ravel(B), np.ravel(Gamma), np.ravel(gravity)])


@numba.njit(cache=True)
def unpack_parameters(params, n):
    """(A, B, Gamma, g) views of a flat parameter vector."""
    A = params[: n * n].reshape((n, n))
    B = params[n * n : 2 * n * n].reshape((n, n))
    Gamma = params[2 * n * n : 2 * n * n + 2 * n].reshape((n, 2))
    g = params[2 * n * n + 2 * n : 2 * n * n + 2 * n + 2]
    return A, B, Gamma, g


# ---------------------------------------------------------------- compiled kernels


@numba.njit(cache=True)
def absolute_angles(q, arm, first, base):
    """theta (n,): each link's angle, the base angle plus the arm's joint angles so far."""
    n = q.shape[0]
    theta = np.empty(n)
    for j in range(n):
        a = arm[j]
        theta[j] = (base[a, 2] if j == first[a] else theta[j - 1]) + q[j]
    return theta


@numba.njit(cache=True)
def tip_poses(q, kin):
    """(N, 3): each arm's tip x, y and angle; kin: the team's TeamKinematics."""
    lengths, arm, first, last, base = kin.lengths, kin.arm, kin.first, kin.last, kin.base
    theta = absolute_angles(q, arm, first, base)
    count = first.shape[0]
    tips = np.empty((count, 3))
    for a in range(count):
        x, y = base[a, 0], base[a, 1]
        for j in range(first[a], last[a] + 1):
            x += lengths[j] * math.cos(theta[j])
            y += lengths[j] * math.sin(theta[j])
        tips[a, 0], tips[a, 1], tips[a, 2] = x, y, theta[last[a]]
    return tips


@numba.njit(cache=True)
def closure_terms(q, qdot, kin):
    """phi (m), J = dphi/dq (m x n) and Jdot qdot (m) of the rigid grasps."""
    lengths, arm, first, last, base = kin.lengths, kin.arm, kin.first, kin.last, kin.base
    carrier, holders, relative = kin.carrier, kin.holders, kin.relative
    n = q.shape[0]
    theta = absolute_angles(q, arm, first, base)
    omega = absolute_angles(qdot, arm, first, np.zeros_like(base))
    tips = tip_poses(q, kin)
    m = 3 * holders.shape[0]
    phi = np.zeros(m)
    J = np.zeros((m, n))
    jdq = np.zeros(m)
    A = carrier
    thA = tips[A, 2]
    wA = omega[last[A]]
    for i in range(holders.shape[0]):
        H = holders[i]
        rx, ry, ra = relative[i, 0], relative[i, 1], relative[i, 2]
        c, s = math.cos(thA), math.sin(thA)
        ox, oy = c * rx - s * ry, s * rx + c * ry  # R(theta_A) r
        row = 3 * i
        phi[row] = tips[A, 0] + ox - tips[H, 0]
        phi[row + 1] = tips[A, 1] + oy - tips[H, 1]
        phi[row + 2] = thA + ra - tips[H, 2]
        jdq[row] = -ox * wA * wA
        jdq[row + 1] = -oy * wA * wA
        for sign, arm_index in ((1.0, A), (-1.0, H)):
            # d(tip)/dq_j = sum over links a >= j of the arm of l_a e_perp(theta_a)
            sx, sy = 0.0, 0.0
            for j in range(last[arm_index], first[arm_index] - 1, -1):
                sx -= lengths[j] * math.sin(theta[j])
                sy += lengths[j] * math.cos(theta[j])
                J[row, j] += sign * sx
                J[row + 1, j] += sign * sy
                J[row + 2, j] += sign
                w = omega[j]
                jdq[row] -= sign * lengths[j] * math.cos(theta[j]) * w * w
                jdq[row + 1] -= sign * lengths[j] * math.sin(theta[j]) * w * w
            if sign > 0:  # R(theta_A) r moves with theta_A
                for j in range(first[A], last[A] + 1):
                    J[row, j] -= oy
                    J[row + 1, j] += ox
    return phi, J, jdq


@numba.njit(cache=True)
def joint_dynamics(q, qdot, params, kin):
    """M (n x n) and h = C qdot - tau_g (n) from the link-pair coefficients in params."""
    arm, first, last, base = kin.arm, kin.first, kin.last, kin.base
    n = q.shape[0]
    A, B, Gamma, g = unpack_parameters(params, n)
    theta = absolute_angles(q, arm, first, base)
    omega = absolute_angles(qdot, arm, first, np.zeros_like(base))
    M = np.zeros((n, n))
    h = np.zeros(n)
    for a_index in range(first.shape[0]):
        f, e = first[a_index], last[a_index] + 1
        # N and h_theta - tau_g_theta of this arm's links
        size = e - f
        N = np.empty((size, size))
        ht = np.zeros(size)
        for a in range(size):
            ja = f + a
            for b in range(size):
                jb = f + b
                d = theta[ja] - theta[jb]
                cd, sd = math.cos(d), math.sin(d)
                N[a, b] = A[ja, jb] * cd + B[ja, jb] * sd
                ht[a] += (A[ja, jb] * sd - B[ja, jb] * cd) * omega[jb] * omega[jb]
            c, s = math.cos(theta[ja]), math.sin(theta[ja])
            gx, gy = -Gamma[ja, 1], Gamma[ja, 0]  # (-Gamma_y, Gamma_x)
            ht[a] -= g[0] * (c * gx - s * gy) + g[1] * (s * gx + c * gy)
        # M = S^T N S and h = S^T h_theta: suffix sums over the links at and beyond each joint
        for a in range(size - 2, -1, -1):
            ht[a] += ht[a + 1]
        for a in range(size):
            for b in range(size - 2, -1, -1):
                N[a, b] += N[a, b + 1]
        for a in range(size - 2, -1, -1):
            for b in range(size):
                N[a, b] += N[a + 1, b]
        for a in range(size):
            h[f + a] = ht[a]
            for b in range(size):
                M[f + a, f + b] = N[a, b]
    return M, h


# ---------------------------------------------------------------- from physical values


def arm_coefficients(lengths, masses, coms, inertias):
    """(A, B, Gamma) of one arm from its links' lengths (m), masses (kg), centres of mass
    (x, y in the link frame, m) and inertias about the centre of mass (kg m^2)."""
    lengths = np.asarray(lengths, float)
    masses = np.asarray(masses, float)
    coms = np.asarray(coms, float).reshape(-1, 2)
    inertias = np.asarray(inertias, float)
    n = len(lengths)
    beyond = np.array([masses[a + 1 :].sum() for a in range(n)])
    first_moment = masses[:, None] * coms
    Gamma = np.column_stack([lengths * beyond + first_moment[:, 0], first_moment[:, 1]])
    A = np.zeros((n, n))
    B = np.zeros((n, n))
    for a in range(n):
        A[a, a] = inertias[a] + masses[a] * (coms[a] @ coms[a]) + lengths[a] ** 2 * beyond[a]
        for b in range(a + 1, n):
            A[a, b] = A[b, a] = lengths[a] * Gamma[b, 0]
            B[a, b] = lengths[a] * Gamma[b, 1]
            B[b, a] = -B[a, b]
    return A, B, Gamma
