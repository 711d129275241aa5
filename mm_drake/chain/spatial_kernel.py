"""A team's kinematic tree and inertias, read once from its MultibodyPlant, and the rigid-body
algorithms on it compiled with numba: forward kinematics, the frames' spatial velocity Jacobians
and bias accelerations, the mass matrix by the composite-rigid-body algorithm and the bias term
by recursive Newton-Euler (Featherstone, Rigid Body Dynamics Algorithms, 2008, ch. 5-6).

The tree. Bodies joined by welds move as one: each joint with a degree of freedom (revolute or
prismatic) and everything welded outboard of it form one node, in a topological order (parents
first), with its frame at the joint's child frame M. Node i's pose in its parent node's frame
(or in the world for a root) is X_PF(i) X_FM(q_i): X_PF(i) fixed (the joint's parent frame
and the welds between), X_FM a rotation about, or a translation along, the joint's axis (unit,
in F = M at q = 0). Branches, bodies welded anywhere, massless bodies and frames on any body are
all the same to it; bodies welded to the world do not move and do not count. Every array lies in
`Tree`; the compiled calls take it packed into two arrays (`pack`, `unpack`), so that numba
compiles each kernel once, for these types, whatever the team.

Spatial vectors are Plucker coordinates in the world frame about the world origin: a motion
(omega, v_O), a force (n_O, f). A joint's motion subspace S = (a, p x a) (revolute, axis a
through the point p) or (0, a) (prismatic), all in the world frame; body velocities v_i = v_p +
S_i qdot_i, bias accelerations (qddot = 0) a_i = a_p + (v_i x S_i) qdot_i. The results:

    M = CRBA (the composite inertias Ic_i, M_ij = S_j . Ic_i S_i for j an ancestor of i)
    h = RNEA at qddot = 0 with the base accelerated by -g:  C(q, qdot) qdot - tau_g
        (M qddot + h = tau; MultibodyPlant's CalcBiasTerm - CalcGravityGeneralizedForces)
    J_F (6 x n): rows angular (3), then the translational velocity of F's origin (3), world
    a_F (6): F's bias spatial acceleration, angular then the origin's (classical) acceleration

with columns in the team's joint order (`column` of each node). Inertial values are those of
mm_drake.teams.spatial's parameter vector: per body mass, centre of mass (3, body frame), central
rotational inertia (Ixx Iyy Izz Ixy Ixz Iyz, body frame).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.tree import BodyIndex

from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)

REVOLUTE, PRISMATIC = 0, 1
INERTIAL_SIZE = 10


class Tree(NamedTuple):
    """The compiled kernels' view of a team's plant (all arrays; numba takes it as a tuple)."""

    parent: np.ndarray  # (N,) int64: parent node, -1 for the world
    kind: np.ndarray  # (N,) int64: REVOLUTE or PRISMATIC
    column: np.ndarray  # (N,) int64: the node's joint in the team's order
    R_PF: np.ndarray  # (N, 3, 3): the joint's frame F in the parent node's frame
    p_PF: np.ndarray  # (N, 3)
    axis: np.ndarray  # (N, 3): unit, in F (= M)
    body_node: np.ndarray  # (B,) int64: the node each inertial body rides on
    R_NB: np.ndarray  # (B, 3, 3): the body's frame in its node's frame
    p_NB: np.ndarray  # (B, 3)
    fixed: np.ndarray  # (E, 10): inertial values of moving bodies outside the parameters
    frame_node: np.ndarray  # (F,) int64: the node each frame rides on
    R_NF: np.ndarray  # (F, 3, 3): the frame in its node's frame
    p_NF: np.ndarray  # (F, 3)
    gravity: np.ndarray  # (3,): m/s^2, world


class TreeError(ValueError):
    """A plant the kernels cannot represent (a joint type other than revolute, prismatic, weld)."""


def inertial_values(M) -> np.ndarray:
    """(mass, com (3), central Ixx Iyy Izz Ixy Ixz Iyz) of a SpatialInertia about Bo."""
    com = M.get_com()
    central = M.Shift(com).CalcRotationalInertia()
    return np.concatenate([[M.get_mass()], com, central.get_moments(), central.get_products()])


def _pose(X) -> tuple[np.ndarray, np.ndarray]:
    return np.array(X.rotation().matrix(), float), np.array(X.translation(), float)


def read_tree(plant, bodies, frames, columns) -> Tree:
    """The Tree of a finalized MultibodyPlant. bodies: the bodies whose inertial values the
    kernels take (in that order; any other moving body keeps its default inertia, fixed);
    frames: the frames whose poses, Jacobians and bias accelerations they give; columns: the
    team column of each plant position (a dict or array indexed by position)."""
    world = int(plant.world_body().index())
    inboard = {}
    for j in plant.GetJointIndices():
        joint = plant.get_joint(j)
        inboard[int(joint.child_body().index())] = joint
    # each body's node and its pose in the node's frame, parents first
    node_of = {world: -1}
    X_N = {world: RigidTransform()}
    nodes = []  # (joint, parent node, X_parent-node_F)
    pending = [b for b in range(plant.num_bodies()) if b != world]
    while pending:
        progressed = False
        for b in list(pending):
            joint = inboard.get(b)
            if joint is None:
                body = plant.get_body(BodyIndex(b))
                raise TreeError(f"body {body.name()!r} has no joint to the tree")
            p = int(joint.parent_body().index())
            if p not in node_of:
                continue
            X_PF = X_N[p] @ joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_MB = joint.frame_on_child().GetFixedPoseInBodyFrame().inverse()
            kind = joint.type_name()
            if kind == "weld":
                node_of[b] = node_of[p]
                X_N[b] = X_PF @ joint.X_FM() @ X_MB
            elif kind in ("revolute", "prismatic"):
                node_of[b] = len(nodes)
                X_N[b] = X_MB
                nodes.append((joint, node_of[p], X_PF))
            else:
                raise TreeError(
                    f"joint {joint.name()!r} is {kind}; the compiled kernels take revolute, "
                    "prismatic and weld joints"
                )
            pending.remove(b)
            progressed = True
        if not progressed:
            names = [plant.get_body(BodyIndex(b)).name() for b in pending]
            raise TreeError(f"bodies {names} do not hang from the world")
    N = len(nodes)
    parent = np.array([p for _, p, _ in nodes], np.int64)
    kind = np.array(
        [REVOLUTE if j.type_name() == "revolute" else PRISMATIC for j, _, _ in nodes], np.int64
    )
    column = np.array([columns[j.position_start()] for j, _, _ in nodes], np.int64)
    R_PF = np.array([_pose(X)[0] for _, _, X in nodes]).reshape(N, 3, 3)
    p_PF = np.array([_pose(X)[1] for _, _, X in nodes]).reshape(N, 3)
    axis = np.array(
        [j.revolute_axis() if k == REVOLUTE else j.translation_axis() for (j, _, _), k in
         zip(nodes, kind)],
        float,
    ).reshape(N, 3)  # fmt: skip
    axis /= np.linalg.norm(axis, axis=1)[:, None]
    listed = [int(b.index()) for b in bodies]
    extra = [plant.get_body(BodyIndex(b)) for b in node_of if node_of[b] >= 0 and b not in listed]
    inertial = listed + [int(b.index()) for b in extra]
    fixed = np.array([inertial_values(b.default_spatial_inertia()) for b in extra], float)
    frame_body = [int(f.body().index()) for f in frames]
    X_NF = [X_N[b] @ f.GetFixedPoseInBodyFrame() for b, f in zip(frame_body, frames)]
    return Tree(
        parent=parent,
        kind=kind,
        column=column,
        R_PF=np.ascontiguousarray(R_PF),
        p_PF=np.ascontiguousarray(p_PF),
        axis=np.ascontiguousarray(axis),
        body_node=np.array([node_of[b] for b in inertial], np.int64),
        R_NB=np.array([_pose(X_N[b])[0] for b in inertial], float).reshape(-1, 3, 3),
        p_NB=np.array([_pose(X_N[b])[1] for b in inertial], float).reshape(-1, 3),
        fixed=fixed.reshape(-1, INERTIAL_SIZE),
        frame_node=np.array([node_of[b] for b in frame_body], np.int64),
        R_NF=np.array([_pose(X)[0] for X in X_NF], float).reshape(-1, 3, 3),
        p_NF=np.array([_pose(X)[1] for X in X_NF], float).reshape(-1, 3),
        gravity=np.array(plant.gravity_field().gravity_vector(), float),
    )


# ---------------------------------------------------------------- the algorithms
# The compiled calls take a Tree packed into two arrays (`pack`: numba reads the type of each
# argument at every call, ~0.3 µs an array) and unpack it into a tuple of views, indexed by
# these constants. Written as scalar loops into arrays allocated once per call: numba's @ on
# 3x3 arrays goes through BLAS, and small temporary arrays cost more than the arithmetic. A
# node's spatial inertia Y is kept as (mass, h = mass c, I_O) about the world origin:
# Y (omega, v_O) = (I_O omega + h x v_O, mass v_O - h x omega).

_PARENT, _KIND, _COLUMN, _R_PF, _P_PF, _AXIS = 0, 1, 2, 3, 4, 5
_BODY_NODE, _R_NB, _P_NB, _FIXED, _FRAME_NODE, _R_NF, _P_NF, _GRAVITY = 6, 7, 8, 9, 10, 11, 12, 13


def pack(tree: Tree) -> tuple[np.ndarray, np.ndarray]:
    """(ints, floats): the Tree as the compiled calls take it (`unpack`)."""
    N, B, F, E = (len(tree.parent), len(tree.body_node), len(tree.frame_node), len(tree.fixed))
    ints = np.concatenate(
        [[N, B, F, E], tree.parent, tree.kind, tree.column, tree.body_node, tree.frame_node]
    ).astype(np.int64)
    parts = (tree.R_PF, tree.p_PF, tree.axis, tree.R_NB, tree.p_NB, tree.fixed, tree.R_NF,
             tree.p_NF, tree.gravity)  # fmt: skip
    floats = np.concatenate([np.ravel(a) for a in parts]).astype(float)
    return np.ascontiguousarray(ints), np.ascontiguousarray(floats)


@numba.njit(cache=True)
def unpack(ints, floats):
    """The Tree's arrays (a tuple of views into ints and floats, in Tree's order)."""
    N, B, F, E = ints[0], ints[1], ints[2], ints[3]
    i = 4
    parent, kind, column = ints[i : i + N], ints[i + N : i + 2 * N], ints[i + 2 * N : i + 3 * N]
    i += 3 * N
    body_node, frame_node = ints[i : i + B], ints[i + B : i + B + F]
    f = 0
    R_PF = floats[f : f + 9 * N].reshape((N, 3, 3))
    f += 9 * N
    p_PF = floats[f : f + 3 * N].reshape((N, 3))
    f += 3 * N
    axis = floats[f : f + 3 * N].reshape((N, 3))
    f += 3 * N
    R_NB = floats[f : f + 9 * B].reshape((B, 3, 3))
    f += 9 * B
    p_NB = floats[f : f + 3 * B].reshape((B, 3))
    f += 3 * B
    fixed = floats[f : f + INERTIAL_SIZE * E].reshape((E, INERTIAL_SIZE))
    f += INERTIAL_SIZE * E
    R_NF = floats[f : f + 9 * F].reshape((F, 3, 3))
    f += 9 * F
    p_NF = floats[f : f + 3 * F].reshape((F, 3))
    f += 3 * F
    gravity = floats[f : f + 3]
    return (
        parent, kind, column, R_PF, p_PF, axis, body_node, R_NB, p_NB, fixed, frame_node, R_NF,
        p_NF, gravity,
    )  # fmt: skip


@numba.njit(cache=True)
def kinematics(tree, q):
    """(R_WN (N, 3, 3), p_WN (N, 3), S (N, 6)) of every node at q (team order)."""
    parent, kind, column = tree[_PARENT], tree[_KIND], tree[_COLUMN]
    R_PF, p_PF, axis = tree[_R_PF], tree[_P_PF], tree[_AXIS]
    N = parent.shape[0]
    R = np.empty((N, 3, 3))
    p = np.empty((N, 3))
    S = np.zeros((N, 6))
    R_FM = np.empty((3, 3))
    R_PN = np.empty((3, 3))
    p_PN = np.empty(3)
    for i in range(N):
        x = q[column[i]]
        a0, a1, a2 = axis[i, 0], axis[i, 1], axis[i, 2]
        if kind[i] == REVOLUTE:  # Rodrigues: R_FM = I + sin x [a]x + (1 - cos x) [a]x^2
            c, s = np.cos(x), np.sin(x)
            t = 1.0 - c
            R_FM[0, 0], R_FM[0, 1], R_FM[0, 2] = (
                c + a0 * a0 * t,
                a0 * a1 * t - a2 * s,
                a0 * a2 * t + a1 * s,
            )
            R_FM[1, 0], R_FM[1, 1], R_FM[1, 2] = (
                a1 * a0 * t + a2 * s,
                c + a1 * a1 * t,
                a1 * a2 * t - a0 * s,
            )
            R_FM[2, 0], R_FM[2, 1], R_FM[2, 2] = (
                a2 * a0 * t - a1 * s,
                a2 * a1 * t + a0 * s,
                c + a2 * a2 * t,
            )
            for r in range(3):
                p_PN[r] = p_PF[i, r]
                for k in range(3):
                    R_PN[r, k] = (
                        R_PF[i, r, 0] * R_FM[0, k]
                        + R_PF[i, r, 1] * R_FM[1, k]
                        + R_PF[i, r, 2] * R_FM[2, k]
                    )
        else:
            for r in range(3):
                p_PN[r] = (
                    p_PF[i, r] + (R_PF[i, r, 0] * a0 + R_PF[i, r, 1] * a1 + R_PF[i, r, 2] * a2) * x
                )
                for k in range(3):
                    R_PN[r, k] = R_PF[i, r, k]
        j = parent[i]
        if j < 0:
            R[i] = R_PN
            p[i] = p_PN
        else:
            for r in range(3):
                p[i, r] = (
                    p[j, r] + R[j, r, 0] * p_PN[0] + R[j, r, 1] * p_PN[1] + R[j, r, 2] * p_PN[2]
                )
                for k in range(3):
                    R[i, r, k] = (
                        R[j, r, 0] * R_PN[0, k] + R[j, r, 1] * R_PN[1, k] + R[j, r, 2] * R_PN[2, k]
                    )
        w0 = R[i, 0, 0] * a0 + R[i, 0, 1] * a1 + R[i, 0, 2] * a2
        w1 = R[i, 1, 0] * a0 + R[i, 1, 1] * a1 + R[i, 1, 2] * a2
        w2 = R[i, 2, 0] * a0 + R[i, 2, 1] * a1 + R[i, 2, 2] * a2
        if kind[i] == REVOLUTE:  # (a, p x a)
            S[i, 0], S[i, 1], S[i, 2] = w0, w1, w2
            S[i, 3] = p[i, 1] * w2 - p[i, 2] * w1
            S[i, 4] = p[i, 2] * w0 - p[i, 0] * w2
            S[i, 5] = p[i, 0] * w1 - p[i, 1] * w0
        else:
            S[i, 3], S[i, 4], S[i, 5] = w0, w1, w2
    return R, p, S


@numba.njit(cache=True, inline="always")
def _cross_motion_add(v, m, scale, out):
    """out += (v x m) scale, for motion vectors v, m (omega, v_O)."""
    out[0] += (v[1] * m[2] - v[2] * m[1]) * scale
    out[1] += (v[2] * m[0] - v[0] * m[2]) * scale
    out[2] += (v[0] * m[1] - v[1] * m[0]) * scale
    out[3] += (v[1] * m[5] - v[2] * m[4] + v[4] * m[2] - v[5] * m[1]) * scale
    out[4] += (v[2] * m[3] - v[0] * m[5] + v[5] * m[0] - v[3] * m[2]) * scale
    out[5] += (v[0] * m[4] - v[1] * m[3] + v[3] * m[1] - v[4] * m[0]) * scale


@numba.njit(cache=True)
def rates(tree, S, qdot):
    """(v (N, 6), a (N, 6)): each node's spatial velocity and its bias acceleration (qddot = 0,
    no gravity): v_i = v_p + S_i qdot_i, a_i = a_p + (v_i x S_i) qdot_i."""
    parent, column = tree[_PARENT], tree[_COLUMN]
    N = parent.shape[0]
    v = np.zeros((N, 6))
    a = np.zeros((N, 6))
    for i in range(N):
        j = parent[i]
        rate = qdot[column[i]]
        for r in range(6):
            v[i, r] = (v[j, r] if j >= 0 else 0.0) + S[i, r] * rate
            if j >= 0:
                a[i, r] = a[j, r]
        _cross_motion_add(v[i], S[i], rate, a[i])
    return v, a


@numba.njit(cache=True)
def inertias(tree, R, p, params):
    """(mass (N), h (N, 3), I_O (N, 3, 3)): each node's spatial inertia (its bodies', world
    frame, about the origin) for the inertial values `params` (10 per listed body) and the
    fixed ones."""
    N = tree[_PARENT].shape[0]
    body_node, R_NB, p_NB, fixed = tree[_BODY_NODE], tree[_R_NB], tree[_P_NB], tree[_FIXED]
    listed = params.shape[0] // INERTIAL_SIZE
    mass = np.zeros(N)
    h = np.zeros((N, 3))
    I_O = np.zeros((N, 3, 3))
    R_WB = np.empty((3, 3))
    I_B = np.empty((3, 3))
    RI = np.empty((3, 3))
    c = np.empty(3)
    for b in range(body_node.shape[0]):
        node = body_node[b]
        if node < 0:
            continue
        row = (
            params[b * INERTIAL_SIZE : (b + 1) * INERTIAL_SIZE] if b < listed else fixed[b - listed]
        )
        m = row[0]
        I_B[0, 0], I_B[1, 1], I_B[2, 2] = row[4], row[5], row[6]
        I_B[0, 1] = I_B[1, 0] = row[7]
        I_B[0, 2] = I_B[2, 0] = row[8]
        I_B[1, 2] = I_B[2, 1] = row[9]
        for r in range(3):
            for k in range(3):
                R_WB[r, k] = (
                    R[node, r, 0] * R_NB[b, 0, k]
                    + R[node, r, 1] * R_NB[b, 1, k]
                    + R[node, r, 2] * R_NB[b, 2, k]
                )
        for r in range(3):
            c[r] = p[node, r] + (
                R[node, r, 0] * p_NB[b, 0] + R[node, r, 1] * p_NB[b, 1] + R[node, r, 2] * p_NB[b, 2]
            )
            c[r] += R_WB[r, 0] * row[1] + R_WB[r, 1] * row[2] + R_WB[r, 2] * row[3]
            for k in range(3):
                RI[r, k] = R_WB[r, 0] * I_B[0, k] + R_WB[r, 1] * I_B[1, k] + R_WB[r, 2] * I_B[2, k]
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        mass[node] += m
        for r in range(3):
            h[node, r] += m * c[r]
            for k in range(3):  # I_c (world) + m (|c|^2 1 - c c^T)
                I_O[node, r, k] += (
                    RI[r, 0] * R_WB[k, 0] + RI[r, 1] * R_WB[k, 1] + RI[r, 2] * R_WB[k, 2]
                    - m * c[r] * c[k]
                )  # fmt: skip
            I_O[node, r, r] += m * cc
    return mass, h, I_O


@numba.njit(cache=True, inline="always")
def _apply_inertia(mass, h, I_O, v, out):
    """out = Y v for Y = (mass, h, I_O) and a motion vector v (omega, v_O)."""
    for r in range(3):
        out[r] = I_O[r, 0] * v[0] + I_O[r, 1] * v[1] + I_O[r, 2] * v[2]
    out[0] += h[1] * v[5] - h[2] * v[4]
    out[1] += h[2] * v[3] - h[0] * v[5]
    out[2] += h[0] * v[4] - h[1] * v[3]
    out[3] = mass * v[3] - (h[1] * v[2] - h[2] * v[1])
    out[4] = mass * v[4] - (h[2] * v[0] - h[0] * v[2])
    out[5] = mass * v[5] - (h[0] * v[1] - h[1] * v[0])


@numba.njit(cache=True, inline="always")
def _dot6(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]


@numba.njit(cache=True)
def mass_matrix(tree, S, Y):
    """M (n x n, team order) by the composite-rigid-body algorithm."""
    parent, column = tree[_PARENT], tree[_COLUMN]
    N = parent.shape[0]
    mass, h, I_O = Y[0].copy(), Y[1].copy(), Y[2].copy()
    for i in range(N - 1, -1, -1):
        j = parent[i]
        if j >= 0:
            mass[j] += mass[i]
            h[j] += h[i]
            I_O[j] += I_O[i]
    M = np.zeros((N, N))
    F = np.empty(6)
    for i in range(N):
        _apply_inertia(mass[i], h[i], I_O[i], S[i], F)
        M[column[i], column[i]] = _dot6(S[i], F)
        j = parent[i]
        while j >= 0:
            value = _dot6(S[j], F)
            M[column[i], column[j]] = value
            M[column[j], column[i]] = value
            j = parent[j]
    return M


@numba.njit(cache=True)
def bias_term(tree, S, v, a, Y):
    """h = C(q, qdot) qdot - tau_g (n, team order) by recursive Newton-Euler at qddot = 0:
    f_i = Y_i (a_i - g) + v_i x* Y_i v_i, summed from the leaves."""
    parent, column, gravity = tree[_PARENT], tree[_COLUMN], tree[_GRAVITY]
    mass, h_, I_O = Y
    N = parent.shape[0]
    f = np.empty((N, 6))
    lifted = np.empty(6)
    momentum = np.empty(6)
    for i in range(N):
        for r in range(3):
            lifted[r] = a[i, r]
            lifted[3 + r] = a[i, 3 + r] - gravity[r]  # the base accelerated by -g
        _apply_inertia(mass[i], h_[i], I_O[i], lifted, f[i])
        _apply_inertia(mass[i], h_[i], I_O[i], v[i], momentum)
        w0, w1, w2, u0, u1, u2 = v[i, 0], v[i, 1], v[i, 2], v[i, 3], v[i, 4], v[i, 5]
        n0, n1, n2, l0, l1, l2 = (
            momentum[0],
            momentum[1],
            momentum[2],
            momentum[3],
            momentum[4],
            momentum[5],
        )
        f[i, 0] += w1 * n2 - w2 * n1 + u1 * l2 - u2 * l1
        f[i, 1] += w2 * n0 - w0 * n2 + u2 * l0 - u0 * l2
        f[i, 2] += w0 * n1 - w1 * n0 + u0 * l1 - u1 * l0
        f[i, 3] += w1 * l2 - w2 * l1
        f[i, 4] += w2 * l0 - w0 * l2
        f[i, 5] += w0 * l1 - w1 * l0
    tau = np.empty(N)
    for i in range(N - 1, -1, -1):
        tau[column[i]] = _dot6(S[i], f[i])
        j = parent[i]
        if j >= 0:
            for r in range(6):
                f[j, r] += f[i, r]
    return tau


@numba.njit(cache=True)
def frame_pose(tree, R, p, k):
    """(R_WF, p_WF) of frame k."""
    node, R_NF, p_NF = tree[_FRAME_NODE][k], tree[_R_NF], tree[_P_NF]
    if node < 0:
        return R_NF[k].copy(), p_NF[k].copy()
    R_WF = np.empty((3, 3))
    p_WF = np.empty(3)
    for r in range(3):
        p_WF[r] = (
            p[node, r]
            + R[node, r, 0] * p_NF[k, 0]
            + R[node, r, 1] * p_NF[k, 1]
            + R[node, r, 2] * p_NF[k, 2]
        )
        for c in range(3):
            R_WF[r, c] = (
                R[node, r, 0] * R_NF[k, 0, c]
                + R[node, r, 1] * R_NF[k, 1, c]
                + R[node, r, 2] * R_NF[k, 2, c]
            )
    return R_WF, p_WF


@numba.njit(cache=True)
def frame_jacobian(tree, S, p_WF, k):
    """(6 x n): frame k's spatial velocity Jacobian (angular; its origin's velocity), world."""
    parent, column = tree[_PARENT], tree[_COLUMN]
    J = np.zeros((6, parent.shape[0]))
    j = tree[_FRAME_NODE][k]
    while j >= 0:
        c = column[j]
        J[0, c], J[1, c], J[2, c] = S[j, 0], S[j, 1], S[j, 2]
        J[3, c] = S[j, 3] + S[j, 1] * p_WF[2] - S[j, 2] * p_WF[1]
        J[4, c] = S[j, 4] + S[j, 2] * p_WF[0] - S[j, 0] * p_WF[2]
        J[5, c] = S[j, 5] + S[j, 0] * p_WF[1] - S[j, 1] * p_WF[0]
        j = parent[j]
    return J


@numba.njit(cache=True)
def frame_bias(tree, v, a, p_WF, k):
    """(6): frame k's bias spatial acceleration (angular; its origin's acceleration), world:
    (alpha, a_O + alpha x p + omega x v_F), v_F = v_O + omega x p."""
    out = np.zeros(6)
    node = tree[_FRAME_NODE][k]
    if node < 0:
        return out
    w, al, p_ = v[node, :3], a[node, :3], p_WF
    vf0 = v[node, 3] + w[1] * p_[2] - w[2] * p_[1]
    vf1 = v[node, 4] + w[2] * p_[0] - w[0] * p_[2]
    vf2 = v[node, 5] + w[0] * p_[1] - w[1] * p_[0]
    out[0], out[1], out[2] = al[0], al[1], al[2]
    out[3] = a[node, 3] + al[1] * p_[2] - al[2] * p_[1] + w[1] * vf2 - w[2] * vf1
    out[4] = a[node, 4] + al[2] * p_[0] - al[0] * p_[2] + w[2] * vf0 - w[0] * vf2
    out[5] = a[node, 5] + al[0] * p_[1] - al[1] * p_[0] + w[0] * vf1 - w[1] * vf0
    return out
