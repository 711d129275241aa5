"""Teams of arms in 3D from URDF or SDF model files (mm_drake.teams.spatial_description): a
MultibodyPlant that describes them, the grasps' 6 constraints per holding arm, and the paper's
equations of mm_drake.chain.closed_chain, all compiled on the plant's kinematic tree.

The model. One continuous MultibodyPlant, never simulated, holds the arms (each model parsed
with its arm's name as prefix, its root link welded to the world at the base pose), a grasp
frame G on each arm's last link, and the object: a body welded to the carrying arm's last link
(grasp 0's arm, so its mass rides on that arm) with a frame T_i at each other grasp i. When the
team is built, its kinematic tree, joint axes, fixed offsets and frames are read from the plant
once (mm_drake.chain.spatial_kernel.read_tree); every evaluation is then one compiled call on them
(no
MultibodyPlant call): at (q, qdot), with gravity g,

    M (composite-rigid-body algorithm), h = C(q, qdot) qdot - tau_g (recursive Newton-Euler)
    (M qddot + h = tau - J^T lambda; MultibodyPlant's CalcMassMatrix and
     CalcBiasTerm - CalcGravityGeneralizedForces, the oracle in tests/test_spatial_kernel.py,
     where mm_drake.teams.spatial_calculator keeps the team that calls them)

Constraints: holder i's grasp frame G_i must coincide with T_i (6 per holder, position then
orientation),

    phi_p = p_WT - p_WG                         (m, in the world frame)
    phi_o = e(R_GT) = 1/2 vee(R_GT - R_GT^T)    (the skew part of the relative rotation
                                                 R_GT = R_WG^T R_WT, in G: sin(angle) axis)

With w = R_WG^T (omega_T - omega_G), the relative angular velocity in G (R_GT' = [w x] R_GT),

    phi_o' = E w,  E = 1/2 (tr(R_GT) I - R_GT)           (E = I where phi = 0)
    J_p = Jv_T - Jv_G,   J_o = E R_WG^T (Jw_T - Jw_G)
    Jdot v: p: a_T - a_G;   o: E' w + E R_WG^T (alpha_T - alpha_G - omega_G x (omega_T - omega_G)),
            E' = 1/2 (tr(R') I - R'), R' = [w x] R_GT

(Jv, Jw the translational and angular velocity Jacobians of the frames' origins, a and alpha
their bias accelerations: MultibodyPlant's CalcJacobianSpatialVelocity and
CalcBiasSpatialAcceleration, computed by mm_drake.chain.spatial_kernel). So the multipliers are
what the object applies to each holding arm at its grasp: a force (N, world frame) and a
moment (N m, in G) where the constraint holds. Baumgarte's stabilisation drives
phi_o to zero like phi_p (tests/test_spatial.py).

Parameters. The plant's numeric parameter (and the controller's model) is a flat vector of 10
values per body whose inertia matters (each arm's links, then the object): mass (kg), centre of
mass (3, body frame, m), rotational inertia about it (Ixx, Iyy, Izz, Ixy, Ixz, Iyz, body frame,
kg m^2). The nominal model is the true one with the description's per-link mass and inertia
factors; `parameters(payload)` adds a point mass at the object frame's origin. The compiled
calls take the vector as it is; `context(params)` gives a plant Context holding it (energy).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    RotationalInertia,
    SpatialInertia,
    UnitInertia,
)

from ..chain import closed_chain
from ..chain.spatial_kernel import (
    TreeError,
    bias_term,
    frame_bias,
    frame_jacobian,
    frame_pose,
    inertial_values,
    inertias,
    kinematics,
    mass_matrix,
    pack,
    rates,
    read_tree,
    unpack,
)
from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)
from ..core.layout import Sizes, solution_layout
from ..paper.kinematics import PoseError
from .arm_models import add_arms, transform
from .base import NEWTON_ITERATIONS, NEWTON_TOLERANCE, NewtonTeam, newton_method, shown_degrees
from .description import DescriptionError, description_path
from .spatial_description import SpatialDescription, load_spatial_description

INERTIAL_SIZE = 10  # per body: mass, com (3), central inertia (6)
GRASP_ROWS = 6  # per holding arm: position (3), orientation (3)
OBJECT_RGBA = np.array([0.35, 0.35, 0.35, 1.0])
_ZERO = np.zeros(3)


@numba.njit(cache=True)
def orientation_error(R) -> np.ndarray:
    """e(R) = 1/2 vee(R - R^T): sin(angle) axis of the rotation R."""
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


@numba.njit(cache=True)
def orientation_rate_matrix(R) -> np.ndarray:
    """E(R) = 1/2 (tr(R) I - R): d/dt e(R) = E w when R' = [w x] R."""
    E = -0.5 * R
    t = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2])
    for i in range(3):
        E[i, i] += t
    return E


@numba.njit(cache=True, inline="always")
def _relative_rotation(R_WT, R_WG, R_GT, E):
    """Writes R_GT = R_WG^T R_WT and E(R_GT) (loops: numba's @ on 3x3 goes through BLAS)."""
    for r in range(3):
        for c in range(3):
            R_GT[r, c] = R_WG[0, r] * R_WT[0, c] + R_WG[1, r] * R_WT[1, c] + R_WG[2, r] * R_WT[2, c]
    half_trace = 0.5 * (R_GT[0, 0] + R_GT[1, 1] + R_GT[2, 2])
    for r in range(3):
        for c in range(3):
            E[r, c] = (half_trace if r == c else 0.0) - 0.5 * R_GT[r, c]


@numba.njit(cache=True)
def grasp_rows(R_WT, R_WG, p_WT, p_WG, J_T, J_G, phi, J, row):
    """Writes one holder's phi (6) and J (6 x n) into phi[row:], J[row:] from the poses and
    the spatial velocity Jacobians (rows: angular, then translational) of T and G:
    J_p = Jv_T - Jv_G, J_o = E R_WG^T (Jw_T - Jw_G)."""
    R_GT, E, B = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    _relative_rotation(R_WT, R_WG, R_GT, E)
    phi[row + 3] = 0.5 * (R_GT[2, 1] - R_GT[1, 2])  # e(R_GT)
    phi[row + 4] = 0.5 * (R_GT[0, 2] - R_GT[2, 0])
    phi[row + 5] = 0.5 * (R_GT[1, 0] - R_GT[0, 1])
    for r in range(3):
        phi[row + r] = p_WT[r] - p_WG[r]
        for k in range(3):  # B = E R_WG^T
            B[r, k] = E[r, 0] * R_WG[k, 0] + E[r, 1] * R_WG[k, 1] + E[r, 2] * R_WG[k, 2]
    for c in range(J.shape[1]):
        d0, d1, d2 = J_T[0, c] - J_G[0, c], J_T[1, c] - J_G[1, c], J_T[2, c] - J_G[2, c]
        for r in range(3):
            J[row + r, c] = J_T[3 + r, c] - J_G[3 + r, c]
            J[row + 3 + r, c] = B[r, 0] * d0 + B[r, 1] * d1 + B[r, 2] * d2


@numba.njit(cache=True)
def grasp_bias_rows(R_WT, R_WG, J_T, J_G, qdot, a_T, a_G, jdq, row):
    """Writes one holder's Jdot qdot (6) into jdq[row:], from the spatial bias accelerations
    a_T, a_G (angular, then translational) of T and G: p: a_T - a_G; o: E' w + E w', with
    w = R_WG^T (omega_T - omega_G), w' = R_WG^T (alpha_T - alpha_G - omega_G x (omega_T -
    omega_G)), E' = E([w x] R_GT) (the module's docstring)."""
    R_GT, E, Rdot = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    _relative_rotation(R_WT, R_WG, R_GT, E)
    oT0 = oT1 = oT2 = oG0 = oG1 = oG2 = 0.0
    for c in range(qdot.shape[0]):
        oT0 += J_T[0, c] * qdot[c]
        oT1 += J_T[1, c] * qdot[c]
        oT2 += J_T[2, c] * qdot[c]
        oG0 += J_G[0, c] * qdot[c]
        oG1 += J_G[1, c] * qdot[c]
        oG2 += J_G[2, c] * qdot[c]
    r0, r1, r2 = oT0 - oG0, oT1 - oG1, oT2 - oG2  # omega_T - omega_G
    t0 = a_T[0] - a_G[0] - (oG1 * r2 - oG2 * r1)
    t1 = a_T[1] - a_G[1] - (oG2 * r0 - oG0 * r2)
    t2 = a_T[2] - a_G[2] - (oG0 * r1 - oG1 * r0)
    w, w_dot = np.empty(3), np.empty(3)
    for k in range(3):
        w[k] = R_WG[0, k] * r0 + R_WG[1, k] * r1 + R_WG[2, k] * r2
        w_dot[k] = R_WG[0, k] * t0 + R_WG[1, k] * t1 + R_WG[2, k] * t2
    for c in range(3):  # R' = [w x] R_GT
        Rdot[0, c] = w[1] * R_GT[2, c] - w[2] * R_GT[1, c]
        Rdot[1, c] = w[2] * R_GT[0, c] - w[0] * R_GT[2, c]
        Rdot[2, c] = w[0] * R_GT[1, c] - w[1] * R_GT[0, c]
    half_trace = 0.5 * (Rdot[0, 0] + Rdot[1, 1] + Rdot[2, 2])
    for r in range(3):
        total = half_trace * w[r]
        for k in range(3):
            total += -0.5 * Rdot[r, k] * w[k] + E[r, k] * w_dot[k]
        jdq[row + r] = a_T[3 + r] - a_G[3 + r]
        jdq[row + 3 + r] = total


# ---------------------------------------------------------------- compiled on the tree
# The team's evaluations on its mm_drake.chain.spatial_kernel.Tree, one compiled call each. Frames
# 2 i and 2 i + 1 of the tree are holder i's T_i and G_i.


@numba.njit(cache=True)
def _grasps(tree, R, p, S, m):
    """(phi, J, R_WT, R_WG, p_WT, p_WG, J_T, J_G) at the nodes' poses (per holder: 6 rows)."""
    n = S.shape[0]
    holders = m // GRASP_ROWS
    phi, J = np.empty(m), np.empty((m, n))
    R_T, R_G = np.empty((holders, 3, 3)), np.empty((holders, 3, 3))
    p_T, p_G = np.empty((holders, 3)), np.empty((holders, 3))
    J_T, J_G = np.empty((holders, 6, n)), np.empty((holders, 6, n))
    for i in range(holders):
        R_T[i], p_T[i] = frame_pose(tree, R, p, 2 * i)
        R_G[i], p_G[i] = frame_pose(tree, R, p, 2 * i + 1)
        J_T[i] = frame_jacobian(tree, S, p_T[i], 2 * i)
        J_G[i] = frame_jacobian(tree, S, p_G[i], 2 * i + 1)
        grasp_rows(R_T[i], R_G[i], p_T[i], p_G[i], J_T[i], J_G[i], phi, J, GRASP_ROWS * i)
    return phi, J, R_T, R_G, p_T, p_G, J_T, J_G


@numba.njit(cache=True)
def _grasp_bias(tree, v, a, qdot, R_T, R_G, p_T, p_G, J_T, J_G):
    """Jdot qdot (m) from the nodes' velocities and bias accelerations."""
    holders = R_T.shape[0]
    jdq = np.empty(GRASP_ROWS * holders)
    for i in range(holders):
        a_T = frame_bias(tree, v, a, p_T[i], 2 * i)
        a_G = frame_bias(tree, v, a, p_G[i], 2 * i + 1)
        grasp_bias_rows(R_T[i], R_G[i], J_T[i], J_G[i], qdot, a_T, a_G, jdq, GRASP_ROWS * i)
    return jdq


@numba.njit(cache=True)
def _terms(tree, q, qdot, params, m):
    """(M, h, phi, J, Jdot qdot) at (q, qdot)."""
    R, p, S = kinematics(tree, q)
    v, a = rates(tree, S, qdot)
    Y = inertias(tree, R, p, params)
    phi, J, R_T, R_G, p_T, p_G, J_T, J_G = _grasps(tree, R, p, S, m)
    jdq = _grasp_bias(tree, v, a, qdot, R_T, R_G, p_T, p_G, J_T, J_G)
    return mass_matrix(tree, S, Y), bias_term(tree, S, v, a, Y), phi, J, jdq


@numba.njit(cache=True)
def _plant_outputs(packed, x, tau, G, params, a):
    tree = unpack(packed[0], packed[1])
    n = x.shape[0] // 2
    M, h, phi, J, jdq = _terms(tree, x[:n], x[n:], params, G.shape[1])
    return closed_chain.plant_outputs(M, h, J, jdq, phi, x, tau, G, a)


@numba.njit(cache=True)
def _residual_and_jacobian(tree, q, m):
    R, p, S = kinematics(tree, q)
    phi, J, _, _, _, _, _, _ = _grasps(tree, R, p, S, m)
    return phi, J


@numba.njit(cache=True)
def _closure(q, data):
    """(phi, J) at q: Newton's terms (team_base.newton_method); data = (tree, m)."""
    tree, m = data
    return _residual_and_jacobian(tree, q, m)


_spatial_newton = newton_method(_closure, closed_chain.dependent_step)


@numba.njit(cache=True)
def _solve_closure(tree, q2, guess, dependent, independent, tolerance, iterations):
    """(q, largest |phi| where it did not converge, converged) of Newton's method
    (team_base.newton_method) from `guess` (SpatialTeam.solve_closure)."""
    m = dependent.shape[0]
    data = (tree, m)
    q, used = _spatial_newton(q2, guess, dependent, independent, data, tolerance, iterations)
    closed = used >= 0 and np.isfinite(q).all()
    size = 0.0
    if not closed:
        phi, _ = _residual_and_jacobian(tree, q, m)
        size = np.abs(phi).max()
    return q, size, closed


@numba.njit(cache=True)
def _manifold_model(tree, q, q2dot, params, dependent, independent):
    """(M~, h~, D, J1) of eq. (3) at a closed pose q."""
    R, p, S = kinematics(tree, q)
    _, J, R_T, R_G, p_T, p_G, J_T, J_G = _grasps(tree, R, p, S, dependent.shape[0])
    qdot, D, J1 = closed_chain.manifold_velocity(J, q2dot, dependent, independent)
    v, a = rates(tree, S, qdot)
    Y = inertias(tree, R, p, params)
    jdq = _grasp_bias(tree, v, a, qdot, R_T, R_G, p_T, p_G, J_T, J_G)
    Mr, hr = closed_chain.reduced_model(
        mass_matrix(tree, S, Y), bias_term(tree, S, v, a, Y), jdq, D, J1, dependent, independent
    )
    return Mr, hr, D, J1


@numba.njit(cache=True)
def _controller_model(
    packed, x, r, v, guess, params, kp, kv, kf, dependent, independent, tolerance, iterations
):
    """(q, tau_ff, G, M~, J1, largest |phi|, converged) of SpatialTeam.controller_model."""
    tree = unpack(packed[0], packed[1])
    n, m = x.shape[0] // 2, dependent.shape[0]
    q2, q2dot = x[independent], x[n + independent]
    q, size, closed = _solve_closure(tree, q2, guess, dependent, independent, tolerance, iterations)
    if not closed:
        return q, np.zeros(n), np.zeros((n, m)), np.zeros((n, n)), np.zeros((m, m)), size, False
    Mr, hr, D, J1 = _manifold_model(tree, q, q2dot, params, dependent, independent)
    tau, G = closed_chain.controller_outputs(
        Mr, hr, D, J1, dependent, independent, kp, kv, kf, x, r, v
    )
    return q, tau, G, Mr, J1, size, True


def _vector(a) -> np.ndarray:
    """a as the compiled calls take it (float64, C order, writeable: one specialisation; numba
    types a read-only array, e.g. a Drake context's state, apart)."""
    a = np.ascontiguousarray(a, dtype=float)
    return a if a.flags.writeable else a.copy()


_matrix = _vector


@numba.njit(cache=True)
def _call_terms(packed, q, qdot, params, m):
    return _terms(unpack(packed[0], packed[1]), q, qdot, params, m)


@numba.njit(cache=True)
def _call_residual_and_jacobian(packed, q, m):
    return _residual_and_jacobian(unpack(packed[0], packed[1]), q, m)


@numba.njit(cache=True)
def _call_solve_closure(packed, q2, guess, dependent, independent, tolerance, iterations):
    tree = unpack(packed[0], packed[1])
    return _solve_closure(tree, q2, guess, dependent, independent, tolerance, iterations)


@numba.njit(cache=True)
def _call_manifold_model(packed, q, q2dot, params, dependent, independent):
    return _manifold_model(unpack(packed[0], packed[1]), q, q2dot, params, dependent, independent)


# ---------------------------------------------------------------- the plant


class TeamModel(NamedTuple):
    """A team's MultibodyPlant (finalized) and where the team's pieces are in it."""

    plant: MultibodyPlant
    arms: tuple  # ArmModel per arm
    object_body: object
    targets: tuple  # T_i on the object, one per holding arm
    carrier: int
    holders: tuple  # the arm of each of grasps 1 .. N-1
    bodies: tuple  # the bodies of the parameter vector, in order
    q_index: np.ndarray  # the plant position of each team joint


def build_model(
    d: SpatialDescription, time_step: float = 0.0, scene_graph=None, weld_grasps: bool = False
) -> TeamModel:
    """The team's MultibodyPlant: calculator (time_step 0), drawing (with a SceneGraph: the
    models' visual geometry and the object as a box) or, with weld_grasps and a time step, a
    discrete plant (SAP) whose weld constraints hold the grasps (the tests' reference)."""
    plant = MultibodyPlant(time_step)
    if time_step > 0:
        plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    if scene_graph is not None:
        plant.RegisterAsSourceForSceneGraph(scene_graph)
    arms = add_arms(plant, scene_graph, d)
    for joint in (j for arm in arms for j in arm.joints):
        # the team's equations have no joint damping (a file's <dynamics damping> is not
        # modelled) and no limit forces (the path check keeps a task within the limits): the
        # discrete reference plant gets neither
        joint.set_default_damping(0.0)
        if weld_grasps:
            joint.set_position_limits([-np.inf], [np.inf])
    o = d.object
    names = [a.name for a in d.arms]
    carrier = names.index(o.grasps[0].arm)
    holders = tuple(names.index(g.arm) for g in o.grasps[1:])
    instance = plant.AddModelInstance(o.name)
    try:
        inertia = object_inertia(o)
    except RuntimeError as error:  # Drake's own check of a spatial inertia
        raise DescriptionError(
            f"object.inertia: {list(o.inertia)} kg m^2 is not a physical inertia "
            f"({' '.join(str(error).split())[:160]}); the principal moments must be >= 0 and "
            "obey the triangle inequality"
        ) from None
    body = plant.AddRigidBody(o.name, instance, inertia)
    plant.WeldFrames(arms[carrier].grasp, body.body_frame(), transform(o.grasps[0]).inverse())
    targets = tuple(
        plant.AddFrame(FixedOffsetFrame(f"{o.name}_grasp{i}", body.body_frame(), transform(g)))
        for i, g in enumerate(o.grasps)
        if i > 0
    )
    if weld_grasps:
        for g, h in zip(o.grasps[1:], holders):
            G = arms[h].grasp
            plant.AddWeldConstraint(body, transform(g), G.body(), G.GetFixedPoseInBodyFrame())
    if scene_graph is not None:
        plant.RegisterVisualGeometry(body, RigidTransform(), Box(*o.size), o.name, OBJECT_RGBA)
    plant.mutable_gravity_field().set_gravity_vector(np.asarray(d.gravity, float))
    plant.Finalize()
    q_index = np.array([j.position_start() for arm in arms for j in arm.joints], np.int64)
    if plant.num_positions() != len(q_index) or plant.num_velocities() != len(q_index):
        raise DescriptionError(
            f"arms: the plant has {plant.num_positions()} positions, the "
            f"arms' revolute joints {len(q_index)}"
        )
    check_inertias(d, arms)
    bodies = tuple(b for arm in arms for b, _ in massive(arm.links)) + (body,)
    return TeamModel(plant, tuple(arms), body, targets, carrier, holders, bodies, q_index)


def massive(links) -> list:
    """The (body, link index) of `links` with mass: the bodies of the parameter vector
    (massless frames welded to a link add nothing to the dynamics)."""
    return [(b, k) for b, k in links if b.default_mass() > 0]


def check_inertias(d: SpatialDescription, arms) -> None:
    """Every moving link's mass >= 0 and inertia physically valid; no joint that moves only
    massless links (its row of the mass matrix would be zero). The object's mass rides on the
    carrying arm."""
    for index, arm in enumerate(arms):
        for body, _ in arm.links:
            M = body.default_spatial_inertia()
            if not M.get_mass() >= 0 or (M.get_mass() > 0 and not M.IsPhysicallyValid()):
                raise DescriptionError(
                    f"arms[{index}].model: link {body.name()!r} has mass {M.get_mass():g} kg "
                    f"and rotational inertia {_inertia_text(M)} about its origin: not a "
                    "physical body (a mass >= 0 and an inertia whose principal moments are "
                    ">= 0 and obey the triangle inequality)"
                )
        carried = d.object.mass if d.arms[index].name == d.object.grasps[0].arm else 0.0
        for k, joint in enumerate(arm.joints):
            outboard = carried + sum(b.default_mass() for b, link in arm.links if link >= k)
            if outboard <= 0:
                raise DescriptionError(
                    f"arms[{index}].model: joint {joint.name()!r} moves only massless links "
                    f"({', '.join(b.name() for b, link in arm.links if link >= k)}); a joint "
                    "must move some mass (give its links their inertial values)"
                )


def _inertia_text(M: SpatialInertia) -> str:
    inertia = M.CalcRotationalInertia()
    values = (*inertia.get_moments(), *inertia.get_products())
    return "(" + ", ".join(f"{x:g}" for x in values) + ") kg m^2"


def object_inertia(o) -> SpatialInertia:
    """The object's spatial inertia about its frame's origin: the solid box's central inertia
    unless given."""
    if o.inertia:
        central = RotationalInertia(*o.inertia)
    else:
        central = UnitInertia.SolidBox(*o.size) * o.mass
    return SpatialInertia.MakeFromCentralInertia(o.mass, np.asarray(o.com, float), central)


def spatial_inertia(values) -> SpatialInertia:
    mass, com, moments, products = values[0], values[1:4], values[4:7], values[7:10]
    return SpatialInertia.MakeFromCentralInertia(
        float(mass), np.asarray(com, float), RotationalInertia(*moments, *products)
    )


# ---------------------------------------------------------------- the team


class SpatialTeam(NewtonTeam):
    """A team of arms in 3D from model files: the methods PlanarTeam offers the systems
    (mm_drake.systems.cooperative), on a MultibodyPlant calculator (see the module's docstring)."""

    dimension = 3
    object_label = "box"

    def __init__(self, description: SpatialDescription):
        d = description
        self.description = d
        self.name = d.name
        self.model = model = build_model(d)
        self._plant = model.plant
        self._world = model.plant.world_frame()
        joints = [len(arm.joints) for arm in model.arms]
        self._check_arms(d, joints)
        self.joint_names = tuple(
            f"{a.name}.{j}" for a, count in zip(d.arms, joints) for j in range(count)
        )
        n = len(self.joint_names)
        m = GRASP_ROWS * len(model.holders)
        self.independent = tuple(self.joint_names.index(name) for name in d.independent)
        self.dependent = tuple(j for j in range(n) if j not in set(self.independent))
        if len(self.dependent) != m:
            raise DescriptionError(
                f"independent: the {m} grasp constraints need {m} dependent joints (a square "
                f"dependent block of J), so {n - m} independent of the {n} joints; got "
                f"{len(self.independent)}"
            )
        self.sizes = Sizes(joints=n, constraints=m, independent=len(self.independent))
        self.solution_layout = solution_layout(self.sizes)
        self._independent = np.array(self.independent, np.int64)
        self._dependent = np.array(self.dependent, np.int64)
        self._order = model.q_index
        self._identity = bool(np.array_equal(model.q_index, np.arange(n)))
        self._grasps = tuple(model.arms[h].grasp for h in model.holders)
        columns = {int(position): j for j, position in enumerate(model.q_index)}
        frames = [f for pair in zip(model.targets, self._grasps) for f in pair]
        try:
            self._tree = pack(read_tree(model.plant, model.bodies, frames, columns))
        except TreeError as error:
            raise DescriptionError(f"arms: {error}") from None
        self._tolerance, self._iterations = float(NEWTON_TOLERANCE), int(NEWTON_ITERATIONS)
        self.start = np.radians(np.concatenate([a.start_deg for a in d.arms]))
        self._lower = model.plant.GetPositionLowerLimits()[self._order]
        self._upper = model.plant.GetPositionUpperLimits()[self._order]
        self._kinematic_context = model.plant.CreateDefaultContext()
        self._contexts: dict = {}
        self.default_parameters = np.concatenate(
            [inertial_values(b.default_spatial_inertia()) for b in model.bodies]
        )
        self.true_parameters = self.default_parameters.copy()
        self.nominal_parameters = self._nominal_parameters()
        self._check_parameters()

    @staticmethod
    def _check_arms(d: SpatialDescription, joints) -> None:
        for index, (arm, count) in enumerate(zip(d.arms, joints)):
            field = f"arms[{index}]"
            if len(arm.start_deg) != count:
                raise DescriptionError(
                    f"{field}.start_deg: must have {count} values (the "
                    f"model's revolute joints), got {len(arm.start_deg)}"
                )
            if arm.nominal.links and len(arm.nominal.links) != count:
                raise DescriptionError(
                    f"{field}.nominal.links: must have {count} entries "
                    f"(one per joint's child link) or none, got "
                    f"{len(arm.nominal.links)}"
                )
        names = [f"{a.name}.{j}" for a, count in zip(d.arms, joints) for j in range(count)]
        for index, name in enumerate(d.independent):
            if name not in names:
                raise DescriptionError(
                    f"independent[{index}]: unknown joint {name!r}; joints are {', '.join(names)}"
                )

    # ---- parameters
    def _nominal_parameters(self) -> np.ndarray:
        d, values = self.description, self.true_parameters.reshape(-1, INERTIAL_SIZE).copy()
        factors = []
        for arm, arm_model in zip(d.arms, self.model.arms):
            for _, link in massive(arm_model.links):
                f = arm.nominal.links[link] if arm.nominal.links else arm.nominal
                factors.append((f.mass_factor, f.inertia_factor))
        factors.append((d.object.nominal.mass_factor, d.object.nominal.inertia_factor))
        for row, (mass, inertia) in zip(values, factors):
            row[0] *= mass
            row[4:] *= inertia
        return values.ravel()

    def _check_parameters(self) -> None:
        """The true and the nominal model's every body physical (SpatialInertia's
        IsPhysicallyValid, mass > 0)."""
        names = [b.name() for b in self.model.bodies]
        for which, params in (("true", self.true_parameters), ("nominal", self.nominal_parameters)):
            for name, values in zip(names, params.reshape(-1, INERTIAL_SIZE)):
                try:
                    valid = values[0] > 0 and spatial_inertia(values).IsPhysicallyValid()
                except RuntimeError:
                    valid = False
                if not valid:
                    shown = ", ".join(f"{x:.4g}" for x in values)
                    raise DescriptionError(
                        f"{'object' if name == self.model.object_body.name() else 'arms'}: "
                        f"the {which} model's body {name!r} is not physical (mass, com, "
                        f"central inertia: {shown}); a mass > 0 and an inertia whose principal "
                        "moments are >= 0 and obey the triangle inequality"
                    )

    def parameters(self, payload: float = 0.0) -> np.ndarray:
        """The true parameters with a point mass `payload` (kg) at the object frame's origin."""
        values = self.true_parameters.reshape(-1, INERTIAL_SIZE).copy()
        if payload:
            M = spatial_inertia(values[-1])
            M += SpatialInertia(float(payload), _ZERO, UnitInertia(0.0, 0.0, 0.0))  # a point
            values[-1] = inertial_values(M)
        return values.ravel()

    def scaled_parameters(self, scale: float, payload: float = 0.0) -> np.ndarray:
        """parameters(payload) with each body's mass and central inertia times `scale` (its
        centre of mass kept) before the payload is added."""
        values = self.true_parameters.reshape(-1, INERTIAL_SIZE).copy()
        values[:, 0] *= scale
        values[:, 4:10] *= scale
        if payload:
            M = spatial_inertia(values[-1])
            M += SpatialInertia(float(payload), _ZERO, UnitInertia(0.0, 0.0, 0.0))
            values[-1] = inertial_values(M)
        return values.ravel()

    def _apply(self, context, params) -> None:
        for body, values in zip(self.model.bodies, np.reshape(params, (-1, INERTIAL_SIZE))):
            body.SetSpatialInertiaInBodyFrame(context, spatial_inertia(values))

    def context(self, params):
        """The calculator Context holding the inertial values `params` (one per vector)."""
        params = np.asarray(params, float)
        key = params.tobytes()
        context = self._contexts.get(key)
        if context is None:
            if len(self._contexts) >= 8:
                self._contexts.pop(next(iter(self._contexts)))
            context = self._plant.CreateDefaultContext()
            self._apply(context, params)
            self._contexts[key] = context
        return context

    # ---- plant states in team order
    def _set(self, context, q, qdot=None) -> None:
        order = slice(None) if self._identity else np.argsort(self._order)
        q = np.asarray(q, float)[order]
        if qdot is None:
            self._plant.SetPositions(context, q)
        else:
            self._plant.SetPositionsAndVelocities(
                context, np.concatenate([q, np.asarray(qdot, float)[order]])
            )

    # ---- what the systems evaluate
    def terms(self, q, qdot, params):
        """(M, h, phi, J, Jdot qdot) at (q, qdot)."""
        return _call_terms(
            self._tree, _vector(q), _vector(qdot), _vector(params), self.sizes.constraints
        )

    def plant_solution(self, q, qdot, tau, G, params, stabilization: float) -> np.ndarray:
        """(qddot, lambda) of the constrained dynamics (closed_chain.kkt_solution)."""
        M, h, phi, J, jdq = self.terms(q, qdot, params)
        return closed_chain.kkt_solution(
            M,
            h,
            J,
            jdq,
            phi,
            np.asarray(qdot, float),
            np.asarray(tau, float),
            np.asarray(G, float),
            float(stabilization),
        )

    def plant_outputs(self, x, tau, G, params, stabilization: float) -> np.ndarray:
        """The plant's cached solution at the state x (layout.solution_layout): qddot, lambda,
        the applied torque tau - G lambda, then the state derivative (qdot, qddot)."""
        return _plant_outputs(
            self._tree, _vector(x), _vector(tau), _matrix(G), _vector(params), float(stabilization)
        )

    def controller_model(self, x, r, v, guess, params, gains):
        """(q = Q(0, q2), tau_ff, G, M~, J1) of eq. (6) at the state x and the reference r
        (layout.reference_layout), by Newton from `guess`; PoseError when the chain cannot
        close. gains: (kp, kv, kf)."""
        kp, kv, kf = (_vector(g) for g in gains)
        x = _vector(x)
        q, tau, G, Mr, J1, size, closed = _controller_model(
            self._tree, x, _vector(r), _vector(v), _vector(guess), _vector(params), kp, kv, kf,
            self._dependent, self._independent, self._tolerance, self._iterations,
        )  # fmt: skip
        if not closed:
            raise self.not_closed(x[self._independent], size)
        return q, tau, G, Mr, J1

    def residual_and_jacobian(self, q):
        """(phi, J) at q."""
        return _call_residual_and_jacobian(self._tree, _vector(q), self.sizes.constraints)

    def residual(self, q) -> np.ndarray:
        return self.residual_and_jacobian(q)[0]

    def manifold_model(self, q, q2dot, params):
        """(M~, h~, D, J1) of eq. (3) at a closed pose q (closed_chain.reduced_model)."""
        return _call_manifold_model(
            self._tree, _vector(q), _vector(q2dot), _vector(params), self._dependent,
            self._independent,
        )  # fmt: skip

    # ---- energy (the tests' balance)
    def energy(self, q, qdot, params=None) -> tuple[float, float]:
        """(kinetic, potential) energy in J at (q, qdot)."""
        context = self.context(self.true_parameters if params is None else params)
        self._set(context, q, qdot)
        return (self._plant.CalcKineticEnergy(context), self._plant.CalcPotentialEnergy(context))

    # ---- closing the chain
    def solve_closure(self, q2, guess=None) -> np.ndarray:
        """Q(0, q2) by Newton's method (team_base.newton_method, compiled on the tree) from
        `guess` (n; default the start pose), each step halved until |phi| falls; PoseError when
        it does not converge (naming a singular dependent block J1 where the start has one)."""
        guess = self.start if guess is None else guess
        q, size, closed = _call_solve_closure(
            self._tree, _vector(q2), _vector(guess), self._dependent, self._independent,
            self._tolerance, self._iterations,
        )  # fmt: skip
        if closed:
            return q
        start = np.array(guess, float)
        start[self._independent] = q2
        _, J = self.residual_and_jacobian(start)
        J1 = J[:, self._dependent]
        if not np.isfinite(J1).all() or np.linalg.matrix_rank(J1) < J1.shape[0]:
            raise self.singular(q2, start)
        raise self.not_closed(q2, size)

    def singular(self, q2, q) -> PoseError:
        """The error of a pose whose dependent block J1 is singular (e.g. all-zero angles of a
        straight arm, zero-length links)."""
        return PoseError(
            f"q2 = ({shown_degrees(q2)}) deg: the dependent joints' block J1 of the constraint "
            f"Jacobian is singular at q = ({shown_degrees(q)}) deg (a straight or degenerate "
            "pose): Newton's method cannot close the chain from there; start elsewhere "
            "(mm-drake pose finds a start)"
        )

    def check_pose(self, q2, guess=None) -> np.ndarray:
        """Q(0, q2) within the models' joint limits and away from singular poses."""
        q = self.solve_closure(q2, self.start if guess is None else guess)
        shown = shown_degrees(q2)
        outside = np.flatnonzero((q < self._lower) | (q > self._upper))
        if outside.size:
            j = outside[0]
            raise PoseError(
                f"q2 = ({shown}) deg needs joint {self.joint_names[j]} at "
                f"{math.degrees(q[j]):.2f} deg, outside its limits "
                f"[{math.degrees(self._lower[j]):.1f}, "
                f"{math.degrees(self._upper[j]):.1f}] deg"
            )
        self.check_not_singular(q, q2)
        return q

    # ---- what is drawn and logged
    def force_units(self) -> tuple:
        """Per holding arm: the force (N, world x y z), the moment (N m, in its grasp frame)."""
        return ("N", "N", "N", "N m", "N m", "N m") * len(self.model.holders)

    def object_point(self, q) -> np.ndarray:
        """The object frame's origin (x, y, z) in m."""
        context = self._kinematic_context
        self._set(context, q)
        return self.model.object_body.body_frame().CalcPoseInWorld(context).translation().copy()

    def arm_points(self, q) -> list[np.ndarray]:
        """Per arm, (joints + 2, 3): the base, each joint's origin and the grasp frame's."""
        context = self._kinematic_context
        self._set(context, q)
        points = []
        for arm, model in zip(self.description.arms, self.model.arms):
            frames = [j.frame_on_child() for j in model.joints] + [model.grasp]
            points.append(
                np.array(
                    [transform(arm.base).translation()]
                    + [f.CalcPoseInWorld(context).translation() for f in frames]
                )
            )
        return points

    def grasp_point(self, q) -> np.ndarray:
        """The grasp frame's origin of the first holding arm (x, y, z) in m."""
        context = self._kinematic_context
        self._set(context, q)
        grasp = self.model.arms[self.model.holders[0]].grasp
        return grasp.CalcPoseInWorld(context).translation().copy()

    def scene_model(self) -> SpatialDescription:
        """The description: the viewer parses its model files again, with their geometry."""
        return self.description

    def drawing(self, q):
        """Each arm's joint points, then the grasp points through the object (3D)."""
        arms = self.arm_points(q)
        grasps = np.array([points[-1] for points in arms])
        return [(points, index) for index, points in enumerate(arms)] + [(grasps, None)]

    @property
    def arm_labels(self) -> tuple:
        return tuple(
            f"{a.name} ({len(m.joints)} joints, {a.model.rsplit('/', 1)[-1]})"
            for a, m in zip(self.description.arms, self.model.arms)
        )

    @property
    def bases(self) -> tuple:
        return tuple(tuple(a.base.xyz) for a in self.description.arms)


# ---------------------------------------------------------------- loading

_TEAMS: dict = {}  # id of a (cached) description -> (description, its SpatialTeam)


def load_spatial_team(name_or_path: str) -> SpatialTeam:
    """The SpatialTeam of a spatial description (one per description)."""
    description = load_spatial_description(name_or_path)
    key = id(description)
    if key not in _TEAMS:
        try:
            _TEAMS[key] = (description, SpatialTeam(description))
        except DescriptionError as error:
            name = description_path(name_or_path).name
            raise DescriptionError(f"system {name}: {error}") from None
    return _TEAMS[key][1]
