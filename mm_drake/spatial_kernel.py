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
`Tree` (a tuple: numba compiles each kernel once, for these types).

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
mm_drake.spatial's parameter vector: per body mass, centre of mass (3, body frame), central
rotational inertia (Ixx Iyy Izz Ixy Ixz Iyz, body frame).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.tree import BodyIndex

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


# ---------------------------------------------------------------- small 3-vectors and 3x3s
# (loops: numba's @ on 3x3 arrays goes through BLAS, whose call costs more than the product)


@numba.njit(cache=True, inline="always")
def _mm(A, B):
    C = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            C[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]
    return C


@numba.njit(cache=True, inline="always")
def _mv(A, x):
    return np.array(
        [
            A[0, 0] * x[0] + A[0, 1] * x[1] + A[0, 2] * x[2],
            A[1, 0] * x[0] + A[1, 1] * x[1] + A[1, 2] * x[2],
            A[2, 0] * x[0] + A[2, 1] * x[1] + A[2, 2] * x[2],
        ]
    )


@numba.njit(cache=True, inline="always")
def _cross(a, b):
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@numba.njit(cache=True, inline="always")
def _dot6(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]


@numba.njit(cache=True, inline="always")
def _cross_motion(v, m):
    """v x m of two motion vectors (omega, v_O)."""
    out = np.empty(6)
    out[:3] = _cross(v[:3], m[:3])
    out[3:] = _cross(v[:3], m[3:]) + _cross(v[3:], m[:3])
    return out


@numba.njit(cache=True, inline="always")
def _cross_force(v, f):
    """v x* f of a motion vector (omega, v_O) and a force (n_O, f)."""
    out = np.empty(6)
    out[:3] = _cross(v[:3], f[:3]) + _cross(v[3:], f[3:])
    out[3:] = _cross(v[:3], f[3:])
    return out


@numba.njit(cache=True, inline="always")
def _mv6(A, x):
    out = np.zeros(6)
    for i in range(6):
        total = 0.0
        for j in range(6):
            total += A[i, j] * x[j]
        out[i] = total
    return out


# ---------------------------------------------------------------- the algorithms


@numba.njit(cache=True)
def kinematics(tree, q):
    """(R_WN (N, 3, 3), p_WN (N, 3), S (N, 6)) of every node at q (team order)."""
    parent, kind, column, R_PF, p_PF, axis = (
        tree.parent, tree.kind, tree.column, tree.R_PF, tree.p_PF, tree.axis
    )  # fmt: skip
    N = parent.shape[0]
    R = np.empty((N, 3, 3))
    p = np.empty((N, 3))
    S = np.zeros((N, 6))
    for i in range(N):
        x = q[column[i]]
        a = axis[i]
        if kind[i] == REVOLUTE:  # Rodrigues: R_FM = I + sin x [a]x + (1 - cos x) [a]x^2
            c, s = np.cos(x), np.sin(x)
            t = 1.0 - c
            R_FM = np.array(
                [
                    [c + a[0] * a[0] * t, a[0] * a[1] * t - a[2] * s, a[0] * a[2] * t + a[1] * s],
                    [a[1] * a[0] * t + a[2] * s, c + a[1] * a[1] * t, a[1] * a[2] * t - a[0] * s],
                    [a[2] * a[0] * t - a[1] * s, a[2] * a[1] * t + a[0] * s, c + a[2] * a[2] * t],
                ]
            )
            R_PN = _mm(R_PF[i], R_FM)
            p_PN = p_PF[i].copy()
        else:
            R_PN = R_PF[i].copy()
            p_PN = p_PF[i] + _mv(R_PF[i], a * x)
        k = parent[i]
        if k < 0:
            R[i] = R_PN
            p[i] = p_PN
        else:
            R[i] = _mm(R[k], R_PN)
            p[i] = p[k] + _mv(R[k], p_PN)
        a_W = _mv(R[i], a)
        if kind[i] == REVOLUTE:
            S[i, :3] = a_W
            S[i, 3:] = _cross(p[i], a_W)
        else:
            S[i, 3:] = a_W
    return R, p, S


@numba.njit(cache=True)
def rates(tree, S, qdot):
    """(v (N, 6), a (N, 6)): each node's spatial velocity and its bias acceleration (qddot = 0,
    no gravity)."""
    parent, column = tree.parent, tree.column
    N = parent.shape[0]
    v = np.zeros((N, 6))
    a = np.zeros((N, 6))
    for i in range(N):
        k = parent[i]
        rate = qdot[column[i]]
        if k >= 0:
            v[i] = v[k]
            a[i] = a[k]
        v[i] += S[i] * rate
        a[i] += _cross_motion(v[i], S[i]) * rate
    return v, a


@numba.njit(cache=True)
def inertias(tree, R, p, params):
    """Y (N, 6, 6): each node's spatial inertia (its bodies', world frame, about the origin) for
    the inertial values `params` (10 per listed body) and the fixed ones."""
    N = tree.parent.shape[0]
    values = np.concatenate((params.reshape((-1, INERTIAL_SIZE)), tree.fixed))
    Y = np.zeros((N, 6, 6))
    for b in range(values.shape[0]):
        node = tree.body_node[b]
        if node < 0:
            continue
        row = values[b]
        mass = row[0]
        R_WB = _mm(R[node], tree.R_NB[b])
        c = p[node] + _mv(R[node], tree.p_NB[b]) + _mv(R_WB, row[1:4])
        I_B = np.array(
            [[row[4], row[7], row[8]], [row[7], row[5], row[9]], [row[8], row[9], row[6]]]
        )
        I_W = _mm(_mm(R_WB, I_B), R_WB.T)
        C = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
        CCt = _mm(C, C.T)
        for r in range(3):
            for s in range(3):
                Y[node, r, s] += I_W[r, s] + mass * CCt[r, s]
                Y[node, r, 3 + s] += mass * C[r, s]
                Y[node, 3 + r, s] += mass * C[s, r]
            Y[node, 3 + r, 3 + r] += mass
    return Y


@numba.njit(cache=True)
def mass_matrix(tree, S, Y):
    """M (n x n, team order) by the composite-rigid-body algorithm."""
    parent, column = tree.parent, tree.column
    N = parent.shape[0]
    composite = Y.copy()
    for i in range(N - 1, -1, -1):
        if parent[i] >= 0:
            composite[parent[i]] += composite[i]
    M = np.zeros((N, N))
    for i in range(N):
        F = _mv6(composite[i], S[i])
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
    """h = C(q, qdot) qdot - tau_g (n, team order) by recursive Newton-Euler at qddot = 0."""
    parent, column = tree.parent, tree.column
    N = parent.shape[0]
    lift = np.zeros(6)
    lift[3:] = -tree.gravity  # the base accelerated upwards stands for gravity
    f = np.empty((N, 6))
    for i in range(N):
        f[i] = _mv6(Y[i], a[i] + lift) + _cross_force(v[i], _mv6(Y[i], v[i]))
    h = np.empty(N)
    for i in range(N - 1, -1, -1):
        h[column[i]] = _dot6(S[i], f[i])
        if parent[i] >= 0:
            f[parent[i]] += f[i]
    return h


@numba.njit(cache=True)
def frame_pose(tree, R, p, k):
    """(R_WF, p_WF) of frame k."""
    node = tree.frame_node[k]
    if node < 0:
        return tree.R_NF[k].copy(), tree.p_NF[k].copy()
    return _mm(R[node], tree.R_NF[k]), p[node] + _mv(R[node], tree.p_NF[k])


@numba.njit(cache=True)
def frame_jacobian(tree, S, p_WF, k):
    """(6 x n): frame k's spatial velocity Jacobian (angular; its origin's velocity), world."""
    N = tree.parent.shape[0]
    J = np.zeros((6, N))
    j = tree.frame_node[k]
    while j >= 0:
        c = tree.column[j]
        J[:3, c] = S[j, :3]
        J[3:, c] = S[j, 3:] + _cross(S[j, :3], p_WF)
        j = tree.parent[j]
    return J


@numba.njit(cache=True)
def frame_bias(tree, v, a, p_WF, k):
    """(6): frame k's bias spatial acceleration (angular; its origin's acceleration), world."""
    out = np.zeros(6)
    node = tree.frame_node[k]
    if node < 0:
        return out
    omega, alpha = v[node, :3], a[node, :3]
    v_F = v[node, 3:] + _cross(omega, p_WF)
    out[:3] = alpha
    out[3:] = a[node, 3:] + _cross(alpha, p_WF) + _cross(omega, v_F)
    return out
