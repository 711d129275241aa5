"""Teams of arms in 3D from URDF or SDF model files (mm_drake.spatial_description): a
MultibodyPlant used as a calculator, the grasps' 6 constraints per holding arm, and the paper's
equations of mm_drake.closed_chain on the arrays it gives.

The calculator. One continuous MultibodyPlant, never simulated, holds the arms (each model
parsed with its arm's name as prefix, its root link welded to the world at the base pose), a
grasp frame G on each arm's last link, and the object: a body welded to the carrying arm's last
link (grasp 0's arm, so its mass rides on that arm) with a frame T_i at each other grasp i. At
(q, qdot), with gravity g:

    M = CalcMassMatrix,  h = CalcBiasTerm - CalcGravityGeneralizedForces
    (M qddot + h = tau - J^T lambda)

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
their bias accelerations: CalcJacobianSpatialVelocity, CalcBiasSpatialAcceleration). So the
multipliers are what the object applies to each holding arm at its grasp: a force (N, world
frame) and a moment (N m, in G) where the constraint holds. Baumgarte's stabilisation drives
phi_o to zero like phi_p (tests/test_spatial.py).

Parameters. The plant's numeric parameter (and the controller's model) is a flat vector of 10
values per body whose inertia matters (each arm's links, then the object): mass (kg), centre of
mass (3, body frame, m), rotational inertia about it (Ixx, Iyy, Izz, Ixy, Ixz, Iyz, body frame,
kg m^2). The nominal model is the true one with the description's per-link mass and inertia
factors; `parameters(payload)` adds a point mass at the object frame's origin. The team applies
a vector with SetSpatialInertiaInBodyFrame on one calculator Context per distinct vector.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JacobianWrtVariable,
    RotationalInertia,
    SpatialInertia,
    UnitInertia,
)

from . import closed_chain
from .description import DescriptionError, description_path
from .kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)
from .kinematics import PoseError
from .layout import Sizes, solution_layout
from .spatial_description import (
    MAX_JOINTS,
    SpatialDescription,
    load_spatial_description,
)
from .team_base import NEWTON_ITERATIONS, NEWTON_TOLERANCE, NewtonTeam, shown_degrees

INERTIAL_SIZE = 10  # per body: mass, com (3), central inertia (6)
GRASP_ROWS = 6  # per holding arm: position (3), orientation (3)
OBJECT_RGBA = np.array([0.35, 0.35, 0.35, 1.0])
_KV = JacobianWrtVariable.kV
_ZERO = np.zeros(3)


def transform(pose) -> RigidTransform:
    """A description's pose (xyz in m, rpy_deg) as a RigidTransform."""
    return RigidTransform(RollPitchYaw(np.radians(pose.rpy_deg)), np.asarray(pose.xyz, float))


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


@numba.njit(cache=True)
def _skew(w) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


@numba.njit(cache=True)
def grasp_rows(R_WT, R_WG, p_WT, p_WG, J_T, J_G, phi, J, row):
    """Writes one holder's phi (6) and J (6 x n) into phi[row:], J[row:] from the poses and
    the spatial velocity Jacobians (rows: angular, then translational) of T and G."""
    R_GT = R_WG.T @ R_WT
    E = orientation_rate_matrix(R_GT)
    phi[row : row + 3] = p_WT - p_WG
    phi[row + 3 : row + 6] = orientation_error(R_GT)
    J[row : row + 3] = J_T[3:] - J_G[3:]
    J[row + 3 : row + 6] = E @ (R_WG.T @ (J_T[:3] - J_G[:3]))


@numba.njit(cache=True)
def grasp_bias_rows(R_WT, R_WG, J_T, J_G, qdot, a_T, a_G, jdq, row):
    """Writes one holder's Jdot qdot (6) into jdq[row:], from the spatial bias accelerations
    a_T, a_G (angular, then translational) of T and G."""
    R_GT = R_WG.T @ R_WT
    E = orientation_rate_matrix(R_GT)
    omega_T = J_T[:3] @ qdot
    omega_G = J_G[:3] @ qdot
    relative = omega_T - omega_G
    w = R_WG.T @ relative
    E_dot = orientation_rate_matrix(_skew(w) @ R_GT)
    w_dot = R_WG.T @ (a_T[:3] - a_G[:3] - np.cross(omega_G, relative))
    jdq[row : row + 3] = a_T[3:] - a_G[3:]
    jdq[row + 3 : row + 6] = E_dot @ w + E @ w_dot


# ---------------------------------------------------------------- the plant


class ArmModel(NamedTuple):
    """One arm in a team's MultibodyPlant."""

    instance: object
    joints: tuple  # its revolute joints, root to tip
    last_link: object  # the last joint's child body
    grasp: object  # the grasp frame G on the last link
    links: tuple  # (body, link index) of every body that moves: joint k's child is link k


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


def _chain(plant, instance, field: str):
    """(root body, revolute joints root to tip, [(body, link index)]) of a parsed model."""
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(instance)]
    world = plant.world_body().index()
    parent_of = {}
    for joint in joints:
        if joint.parent_body().index() == world:
            raise DescriptionError(
                f"{field}: the model joins the world itself (joint "
                f"{joint.name()!r}); remove that joint: the description's "
                "base pose places its root link"
            )
        if joint.type_name() not in ("revolute", "weld"):
            raise DescriptionError(
                f"{field}: joint {joint.name()!r} is {joint.type_name()}; "
                "allowed: revolute (or continuous) and fixed joints"
            )
        parent_of[joint.child_body().index()] = joint
    bodies = [plant.get_body(b) for b in plant.GetBodyIndices(instance)]
    roots = [b.name() for b in bodies if b.index() not in parent_of]
    if len(roots) != 1:
        raise DescriptionError(
            f"{field}: the model must be one tree of links from one root "
            f"link, got the roots {roots}"
        )

    def revolute_path(body):
        path = []
        while body.index() in parent_of:
            joint = parent_of[body.index()]
            if joint.type_name() == "revolute":
                path.append(joint)
            body = joint.parent_body()
        return path[::-1]

    revolute = [j for j in joints if j.type_name() == "revolute"]
    chain = max((revolute_path(j.child_body()) for j in revolute), key=len, default=[])
    if not 1 <= len(revolute) <= MAX_JOINTS:
        raise DescriptionError(
            f"{field}: must have 1 to {MAX_JOINTS} revolute joints, got {len(revolute)}"
        )
    off = [j.name() for j in revolute if j not in chain]
    if off:
        raise DescriptionError(
            f"{field}: the revolute joints must form one serial chain; "
            f"{off} branch off the chain {[j.name() for j in chain]}"
        )
    root = plant.get_body(next(b.index() for b in bodies if b.index() not in parent_of))
    links = [(b, len(revolute_path(b)) - 1) for b in bodies if revolute_path(b)]
    return root, tuple(chain), tuple(links)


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
    arms = []
    for index, arm in enumerate(d.arms):
        field = f"arms[{index}].model"
        try:
            instances = Parser(plant, scene_graph, arm.name).AddModels(str(d.model_path(arm)))
        except RuntimeError as error:  # Drake's parser reports every problem so
            raise DescriptionError(
                f"{field}: Drake's Parser could not read {arm.model!r}: "
                f"{' '.join(str(error).split())}"
            ) from None
        if len(instances) != 1:
            raise DescriptionError(f"{field}: must hold one model, got {len(instances)}")
        root, chain, links = _chain(plant, instances[0], field)
        plant.WeldFrames(plant.world_frame(), root.body_frame(), transform(arm.base))
        last = chain[-1].child_body()
        grasp = plant.AddFrame(
            FixedOffsetFrame(f"{arm.name}_grasp", last.body_frame(), transform(arm.grasp))
        )
        arms.append(ArmModel(instances[0], chain, last, grasp, links))
    o = d.object
    names = [a.name for a in d.arms]
    carrier = names.index(o.grasps[0].arm)
    holders = tuple(names.index(g.arm) for g in o.grasps[1:])
    instance = plant.AddModelInstance(o.name)
    body = plant.AddRigidBody(o.name, instance, object_inertia(o))
    X_OG0 = transform(o.grasps[0])
    X_LO = transform(d.arms[carrier].grasp) @ X_OG0.inverse()
    plant.WeldFrames(arms[carrier].last_link.body_frame(), body.body_frame(), X_LO)
    targets = tuple(
        plant.AddFrame(FixedOffsetFrame(f"{o.name}_grasp{i}", body.body_frame(), transform(g)))
        for i, g in enumerate(o.grasps)
        if i > 0
    )
    if weld_grasps:
        for g, h in zip(o.grasps[1:], holders):
            plant.AddWeldConstraint(
                body, transform(g), arms[h].last_link, transform(d.arms[h].grasp)
            )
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
    bodies = tuple(b for arm in arms for b, _ in arm.links) + (body,)
    return TeamModel(plant, tuple(arms), body, targets, carrier, holders, bodies, q_index)


def object_inertia(o) -> SpatialInertia:
    """The object's spatial inertia about its frame's origin: the solid box's central inertia
    unless given."""
    if o.inertia:
        central = RotationalInertia(*o.inertia)
    else:
        central = UnitInertia.SolidBox(*o.size) * o.mass
    return SpatialInertia.MakeFromCentralInertia(o.mass, np.asarray(o.com, float), central)


def inertial_values(M: SpatialInertia) -> np.ndarray:
    """(mass, com (3), central Ixx Iyy Izz Ixy Ixz Iyz) of a spatial inertia about Bo."""
    com = M.get_com()
    central = M.Shift(com).CalcRotationalInertia()
    return np.concatenate([[M.get_mass()], com, central.get_moments(), central.get_products()])


def spatial_inertia(values) -> SpatialInertia:
    mass, com, moments, products = values[0], values[1:4], values[4:7], values[7:10]
    return SpatialInertia.MakeFromCentralInertia(
        float(mass), np.asarray(com, float), RotationalInertia(*moments, *products)
    )


# ---------------------------------------------------------------- the team


class SpatialTeam(NewtonTeam):
    """A team of arms in 3D from model files: the methods PlanarTeam offers the systems
    (mm_drake.team_systems), on a MultibodyPlant calculator (see the module's docstring)."""

    spatial = True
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
            for _, link in arm_model.links:
                f = arm.nominal.links[link] if arm.nominal.links else arm.nominal
                factors.append((f.mass_factor, f.inertia_factor))
        factors.append((d.object.nominal.mass_factor, d.object.nominal.inertia_factor))
        for row, (mass, inertia) in zip(values, factors):
            row[0] *= mass
            row[4:] *= inertia
        return values.ravel()

    def parameters(self, payload: float = 0.0) -> np.ndarray:
        """The true parameters with a point mass `payload` (kg) at the object frame's origin."""
        values = self.true_parameters.reshape(-1, INERTIAL_SIZE).copy()
        if payload:
            M = spatial_inertia(values[-1])
            M += SpatialInertia(float(payload), _ZERO, UnitInertia(0.0, 0.0, 0.0))  # a point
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

    def _columns(self, A):
        return np.ascontiguousarray(A if self._identity else A[..., self._order])

    # ---- the grasps
    def _grasp_kinematics(self, context):
        """(phi (m), J (m x n, team order), per holder (R_WT, R_WG, J_T, J_G))."""
        plant, world = self._plant, self._world
        m, n = self.sizes.constraints, self.sizes.joints
        phi, J, parts = np.empty(m), np.empty((m, n)), []
        for i, (T, G) in enumerate(zip(self.model.targets, self._grasps)):
            X_WT, X_WG = T.CalcPoseInWorld(context), G.CalcPoseInWorld(context)
            R_WT, R_WG = X_WT.rotation().matrix(), X_WG.rotation().matrix()
            J_T = self._columns(
                plant.CalcJacobianSpatialVelocity(context, _KV, T, _ZERO, world, world)
            )
            J_G = self._columns(
                plant.CalcJacobianSpatialVelocity(context, _KV, G, _ZERO, world, world)
            )
            grasp_rows(
                R_WT, R_WG, X_WT.translation(), X_WG.translation(), J_T, J_G, phi, J, GRASP_ROWS * i
            )
            parts.append((R_WT, R_WG, J_T, J_G))
        return phi, J, parts

    def _grasp_bias(self, context, qdot, parts) -> np.ndarray:
        """Jdot qdot (m) at the context's state (see the module's docstring)."""
        plant, world = self._plant, self._world
        jdq = np.empty(self.sizes.constraints)
        for i, (T, G, (R_WT, R_WG, J_T, J_G)) in enumerate(
            zip(self.model.targets, self._grasps, parts)
        ):
            a_T = plant.CalcBiasSpatialAcceleration(context, _KV, T, _ZERO, world, world)
            a_G = plant.CalcBiasSpatialAcceleration(context, _KV, G, _ZERO, world, world)
            grasp_bias_rows(
                R_WT, R_WG, J_T, J_G, qdot, a_T.get_coeffs(), a_G.get_coeffs(), jdq, GRASP_ROWS * i
            )
        return jdq

    def _dynamics(self, context):
        """(M, h) in team order at the context's state."""
        plant = self._plant
        M = np.ascontiguousarray(plant.CalcMassMatrix(context))
        h = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
        if self._identity:
            return M, h
        return M[np.ix_(self._order, self._order)], h[self._order]

    # ---- what the systems evaluate
    def terms(self, q, qdot, params):
        """(M, h, phi, J, Jdot qdot) at (q, qdot)."""
        context = self.context(params)
        qdot = np.asarray(qdot, float)
        self._set(context, q, qdot)
        phi, J, parts = self._grasp_kinematics(context)
        M, h = self._dynamics(context)
        return M, h, phi, J, self._grasp_bias(context, qdot, parts)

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
        n = self.sizes.joints
        x, tau, G = (np.asarray(a, float) for a in (x, tau, G))
        M, h, phi, J, jdq = self.terms(x[:n], x[n:], params)
        return closed_chain.plant_outputs(M, h, J, jdq, phi, x, tau, G, float(stabilization))

    def controller_model(self, x, r, v, guess, params, gains):
        """(q = Q(0, q2), tau_ff, G, M~, J1) of eq. (6) at the state x and the reference r
        (layout.reference_layout), by Newton from `guess`; PoseError when the chain cannot
        close. gains: (kp, kv, kf)."""
        n = self.sizes.joints
        kp, kv, kf = (np.asarray(g, float) for g in gains)
        x, r = np.asarray(x, float), np.asarray(r, float)
        q2, q2dot = x[self._independent], x[n + self._independent]
        q = self.solve_closure(q2, guess)
        Mr, hr, D, J1 = self.manifold_model(q, q2dot, params)
        tau, G = closed_chain.controller_outputs(
            Mr,
            hr,
            D,
            J1,
            self._dependent,
            self._independent,
            kp,
            kv,
            kf,
            x,
            r,
            np.asarray(v, float),
        )
        return q, tau, G, Mr, J1

    def residual_and_jacobian(self, q):
        """(phi, J) at q."""
        context = self._kinematic_context
        self._set(context, q)
        phi, J, _ = self._grasp_kinematics(context)
        return phi, J

    def residual(self, q) -> np.ndarray:
        return self.residual_and_jacobian(q)[0]

    def manifold_model(self, q, q2dot, params):
        """(M~, h~, D, J1) of eq. (3) at a closed pose q (closed_chain.reduced_model)."""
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

    # ---- energy (the tests' balance)
    def energy(self, q, qdot, params=None) -> tuple[float, float]:
        """(kinetic, potential) energy in J at (q, qdot)."""
        context = self.context(self.true_parameters if params is None else params)
        self._set(context, q, qdot)
        return (self._plant.CalcKineticEnergy(context), self._plant.CalcPotentialEnergy(context))

    # ---- closing the chain
    def solve_closure(self, q2, guess) -> np.ndarray:
        """Q(0, q2) by Newton's method from `guess` (n), each step halved until |phi| falls;
        PoseError when it does not converge."""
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
