"""The cooperative systems the method runs on: the paper's pair in Appendix G's closed form
(`PaperTeam`, the default and the oracle), and any planar team from a description
(`PlanarTeam`, mm_drake.teams.description + mm_drake.chain.planar_chain +
mm_drake.chain.closed_chain).

A team gives its sizes (n joints, m constraints, k independent joints), which joints are
independent, the closed-chain pose Q(0, q2), the points to draw, and its plant and controller
systems. `load_team(name_or_path)`: "paper", a shipped description (mm_drake/teams/), or a path.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..chain import closed_chain, planar_chain
from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)
from ..core.layout import PAPER, Sizes
from ..paper import appendix_g, kinematics
from ..paper.dynamics import parameter_constants
from ..paper.table_i import (
    BASE_POSITIONS,
    LINK_LENGTHS,
    TABLE_I_ESTIMATED,
    TABLE_I_TRUE,
    ModelParameters,
    with_payload,
)
from .base import (
    NEWTON_ITERATIONS,
    NEWTON_TOLERANCE,
    OBJECT_WIDTH,
    OMEGA_SINGULAR_MARGIN,
    SINGULAR_MARGIN,
    NewtonTeam,
    PlanarGeometry,
    Team,
    newton_method,
)
from .description import TeamDescription, load_description

# ---------------------------------------------------------------- the paper's pair


class PaperTeam(Team):
    """The paper's 3-link and 2-link arms in Appendix G's closed form (kinematics, dynamics;
    mm_drake.paper.appendix_g). Its parameters are the 9 lumped constants of Table I
    (dynamics.parameter_constants): `true` and `nominal` (Table I's "True" and "Estimated"
    unless given)."""

    name = "paper"
    sizes = PAPER
    independent = (3, 4)
    dependent = (0, 1, 2)
    joint_names = ("q11", "q12", "q13", "q21", "q22")
    start = kinematics.closed_chain_pose(np.radians([90.0, 30.0]))

    def __init__(
        self, true: ModelParameters = TABLE_I_TRUE, nominal: ModelParameters = TABLE_I_ESTIMATED
    ):
        self.tables = (true, nominal)
        self.true_parameters = np.array(parameter_constants(true))
        self.nominal_parameters = np.array(parameter_constants(nominal))

    def with_tables(self, true, nominal) -> PaperTeam:
        return self if (true, nominal) == self.tables else PaperTeam(true, nominal)

    def parameters(self, payload: float = 0.0) -> np.ndarray:
        """The true constants with a point mass `payload` (kg) at the common tip
        (parameters.with_payload)."""
        true = self.tables[0]
        return np.array(parameter_constants(with_payload(true, payload) if payload else true))

    def solve_closure(self, q2, guess=None) -> np.ndarray:
        """Q(0, q2) by the analytic inverse kinematics (on the initial pose's elbow branch;
        `guess` is not used)."""
        return kinematics.closed_chain_pose(q2)

    def check_pose(self, q2, guess=None) -> np.ndarray:
        return np.concatenate([kinematics.omega(q2, singular_margin=SINGULAR_MARGIN), q2])

    def plant_solution(self, q, qdot, tau, G, params, stabilization: float) -> np.ndarray:
        return appendix_g.plant_solution(q, qdot, tau, G, params, stabilization)

    def plant_outputs(self, x, tau, G, params, stabilization: float) -> np.ndarray:
        return appendix_g.plant_outputs(x, tau, G, params, stabilization)

    def controller_model(self, x, r, v, guess, params, gains):
        """(None, tau_ff, G, M~, J1) of eq. (6) at the state x; PoseError where Omega does not
        exist (the analytic inverse kinematics; `guess` is not used)."""
        kp, kv, kf = gains
        status, tau, G, Mr, J1 = appendix_g.controller_model(
            x, r, v, params, kp, kv, kf, OMEGA_SINGULAR_MARGIN
        )
        if status:
            kinematics.omega_angles(x[3], x[4], OMEGA_SINGULAR_MARGIN)  # raises, naming it
        return None, tau, G, Mr, J1

    def terms(self, q, qdot, params):
        return appendix_g.terms(np.asarray(q, float), np.asarray(qdot, float), params)

    def residual(self, q) -> np.ndarray:
        return np.array(kinematics.constraint_values(np.asarray(q, float)))

    def residual_and_jacobian(self, q):
        return self.residual(q), kinematics.constraint_jacobian(q)

    def manifold_model(self, q, q2dot, params):
        return appendix_g.manifold_model(q, np.asarray(q2dot, float), params)

    def arm_points(self, q) -> list[np.ndarray]:
        return list(kinematics.joint_positions(q))

    def object_point(self, q) -> np.ndarray:
        return kinematics.tip_positions(q)[0]

    def grasp_point(self, q) -> np.ndarray:
        """Robot 2's tip (at a closed pose, robot 1's too)."""
        return kinematics.joint_positions(q)[1][-1]

    arm_labels = ("robot 1 (3 links)", "robot 2 (2 links)")
    object_label = "common link"
    bases = tuple(tuple(b) for b in BASE_POSITIONS)

    def drawing(self, q):
        """Robot 1's and robot 2's own links, then the common link (the two last links)."""
        arm1, arm2 = kinematics.joint_positions(q)
        return [(arm1[:3], 0), (arm2[:2], 1), (np.array([arm1[2], arm2[1]]), None)]

    def scene_model(self) -> PlanarGeometry:
        """Section 6's pair: robot 1 (links 1, 1, 0.5 m) at (0, 0), robot 2 (1, 0.5 m) at
        (1, 0); the two last links are the common link; the force at robot 2's tip."""
        return PlanarGeometry(
            bases=tuple((float(x), float(y), 0.0) for x, y in BASE_POSITIONS),
            lengths=LINK_LENGTHS,
            force_arm=1,
            object_links=tuple((i, len(lengths) - 1) for i, lengths in enumerate(LINK_LENGTHS)),
        )


# ---------------------------------------------------------------- planar teams


@numba.njit(cache=True)
def _closure(q, kin):
    """(phi, J) of a planar team at q (kin: its planar.TeamKinematics)."""
    phi, J, _ = planar_chain.closure_terms(q, q, kin)
    return phi, J


_planar_newton = newton_method(_closure, closed_chain.dependent_step)


@numba.njit(cache=True)
def _solve_closure(q2, guess, dependent, independent, kin, tolerance, iterations):
    """_planar_newton compiled, for calls from Python (PlanarTeam.solve_closure)."""
    return _planar_newton(q2, guess, dependent, independent, kin, tolerance, iterations)


@numba.njit(cache=True)
def _plant_solution(q, qdot, tau, G, params, a, kin):
    M, h = planar_chain.joint_dynamics(q, qdot, params, kin)
    phi, J, jdq = planar_chain.closure_terms(q, qdot, kin)
    return closed_chain.kkt_solution(M, h, J, jdq, phi, qdot, tau, G, a)


@numba.njit(cache=True)
def _manifold_model(q, q2dot, params, dependent, independent, kin):
    """(M~, h~, D, J1) of eq. (3) at a closed pose q and q2dot."""
    _, J, _ = planar_chain.closure_terms(q, q, kin)
    qdot, D, J1 = closed_chain.manifold_velocity(J, q2dot, dependent, independent)
    M, h = planar_chain.joint_dynamics(q, qdot, params, kin)
    _, _, jdq = planar_chain.closure_terms(q, qdot, kin)
    Mr, hr = closed_chain.reduced_model(M, h, jdq, D, J1, dependent, independent)
    return Mr, hr, D, J1


@numba.njit(cache=True)
def _plant_outputs(x, tau, G, params, a, kin):
    n = kin.lengths.shape[0]
    q, qdot = x[:n], x[n:]
    M, h = planar_chain.joint_dynamics(q, qdot, params, kin)
    phi, J, jdq = planar_chain.closure_terms(q, qdot, kin)
    return closed_chain.plant_outputs(M, h, J, jdq, phi, x, tau, G, a)


@numba.njit(cache=True)
def _controller_model(
    x, r, v, guess, params, kp, kv, kf, dependent, independent, kin, tolerance, iterations
):
    """(Newton's iterations or -1, q = Q(0, q2), tau_ff, G, M~, J1) at the state x."""
    n = kin.lengths.shape[0]
    k = independent.shape[0]
    q2, q2dot = np.empty(k), np.empty(k)
    for c in range(k):
        q2[c] = x[independent[c]]
        q2dot[c] = x[n + independent[c]]
    q, used = _planar_newton(q2, guess, dependent, independent, kin, tolerance, iterations)
    if used < 0:
        empty = np.empty((0, 0))
        return used, q, np.empty(0), empty, empty, empty
    Mr, hr, D, J1 = _manifold_model(q, q2dot, params, dependent, independent, kin)
    tau, G = closed_chain.controller_outputs(
        Mr, hr, D, J1, dependent, independent, kp, kv, kf, x, r, v
    )
    return used, q, tau, G, Mr, J1


class PlanarTeam(NewtonTeam):
    """A planar team from a description: kinematics and dynamics of planar.py, the equations
    of closed_chain.py, all compiled (Newton's method too: team_base.newton_method)."""

    _newton = staticmethod(_solve_closure)

    def __init__(self, description: TeamDescription):
        d = description
        self.description = d
        self.name = d.name
        lengths, arm, first, last, base = [], [], [], [], []
        for index, a in enumerate(d.arms):
            first.append(len(lengths))
            for link in a.links:
                lengths.append(link.length)
                arm.append(index)
            last.append(len(lengths) - 1)
            base.append([*a.base, math.radians(a.base_angle_deg)])
        names = [a.name for a in d.arms]
        grasps = d.object.grasps
        g0 = _pose(grasps[0])
        relative = [_compose(_invert(g0), _pose(g)) for g in grasps[1:]]
        self.kinematics = planar_chain.TeamKinematics(
            lengths=np.array(lengths, float),
            arm=np.array(arm, np.int64),
            first=np.array(first, np.int64),
            last=np.array(last, np.int64),
            base=np.array(base, float),
            carrier=names.index(grasps[0].arm),
            holders=np.array([names.index(g.arm) for g in grasps[1:]], np.int64),
            relative=np.array(relative, float).reshape(-1, 3),
        )
        n = len(lengths)
        self.independent = d.independent_indices
        self.dependent = d.dependent_indices
        self.sizes = Sizes(
            joints=n, constraints=self.kinematics.constraints, independent=len(self.independent)
        )
        self.joint_names = tuple(d.joint_names)
        self._independent = np.array(self.independent, np.int64)
        self._dependent = np.array(self.dependent, np.int64)
        self._newton_data = self.kinematics
        self.start = np.radians(np.concatenate([a.start_deg for a in d.arms]))
        self.true_parameters = self.parameters(payload=0.0)
        self.nominal_parameters = self._nominal_parameters()

    # ---- parameters
    def _arm_coefficients(self, arm_index: int, links, object_mass, object_com, object_inertia):
        a = self.description.arms[arm_index]
        lengths = [link.length for link in a.links]
        masses = [link.mass for link in links]
        coms = [list(link.com) for link in links]
        inertias = [link.inertia for link in links]
        if arm_index == self.kinematics.carrier and object_mass > 0:
            # the object rides on the carrier's last link: a composite body
            grasp = _pose(self.description.object.grasps[0])
            x, y, _ = _compose(_invert(grasp), (*object_com, 0.0))
            com = np.array([lengths[-1] + x, y])
            total = masses[-1] + object_mass
            moment = masses[-1] * np.array(coms[-1]) + object_mass * com
            joint_inertia = (
                inertias[-1]
                + masses[-1] * float(np.dot(coms[-1], coms[-1]))
                + object_inertia
                + object_mass * float(com @ com)
            )
            masses[-1], coms[-1] = total, list(moment / total) if total else [0.0, 0.0]
            inertias[-1] = joint_inertia - total * float(np.dot(coms[-1], coms[-1]))
        return planar_chain.arm_coefficients(lengths, masses, coms, inertias)

    def parameters(self, payload: float = 0.0) -> np.ndarray:
        """The true parameters (planar.pack_parameters), with a point mass `payload` (kg) at
        the object's origin."""
        o = self.description.object
        mass = o.mass + payload
        com = (np.array(o.com) * o.mass / mass).tolist() if mass else [0.0, 0.0]
        inertia = (
            (o.inertia + o.mass * float(np.dot(o.com, o.com)) - mass * float(np.dot(com, com)))
            if mass
            else 0.0
        )
        blocks = [
            self._arm_coefficients(i, arm.links, mass, com, inertia)
            for i, arm in enumerate(self.description.arms)
        ]
        return self._pack(blocks)

    def _nominal_parameters(self) -> np.ndarray:
        nominal = self.description.nominal
        if not nominal.arms:
            return self.true_parameters.copy()
        o = nominal.object if nominal.object is not None else self.description.object
        blocks = []
        for index, (arm, model) in enumerate(zip(self.description.arms, nominal.arms)):
            if model.links:
                blocks.append(
                    self._arm_coefficients(index, model.links, o.mass, list(o.com), o.inertia)
                )
            else:
                c, size = model.coefficients, len(arm.links)
                blocks.append(
                    (
                        np.array(c.A, float),
                        np.array(c.B, float) if c.B else np.zeros((size, size)),
                        np.array(c.Gamma, float) if c.Gamma else np.zeros((size, 2)),
                    )
                )
        return self._pack(blocks)

    def _pack(self, blocks) -> np.ndarray:
        n = self.sizes.joints
        A, B, Gamma = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, 2))
        for index, (a, b, gamma) in enumerate(blocks):
            part = slice(self.kinematics.first[index], self.kinematics.last[index] + 1)
            A[part, part], B[part, part], Gamma[part] = a, b, gamma
        return planar_chain.pack_parameters(A, B, Gamma, self.description.gravity)

    # ---- what the systems evaluate
    def plant_solution(self, q, qdot, tau, G, params, stabilization: float) -> np.ndarray:
        """(qddot, lambda) of the constrained dynamics (closed_chain.kkt_solution)."""
        k = self.kinematics
        return _plant_solution(
            q,
            qdot,
            tau,
            G,
            params,
            stabilization,
            k,
        )

    def plant_outputs(self, x, tau, G, params, stabilization: float) -> np.ndarray:
        """The plant's cached solution at the state x (closed_chain.plant_outputs)."""
        k = self.kinematics
        return _plant_outputs(
            x,
            tau,
            G,
            params,
            stabilization,
            k,
        )

    def controller_model(self, x, r, v, guess, params, gains):
        """(q = Q(0, q2), tau_ff, G, M~, J1) of eq. (6) at the state x, by Newton from
        `guess`; PoseError when the chain cannot close."""
        k = self.kinematics
        kp, kv, kf = gains
        used, q, tau, G, Mr, J1 = _controller_model(
            x,
            r,
            v,
            guess,
            params,
            kp,
            kv,
            kf,
            self._dependent,
            self._independent,
            k,
            NEWTON_TOLERANCE,
            NEWTON_ITERATIONS,
        )
        if used < 0:
            self.solve_closure(x[list(self.independent)], guess)  # raises, naming the pose
        return q, tau, G, Mr, J1

    def terms(self, q, qdot, params):
        """(M, h, phi, J, Jdot qdot) at (q, qdot)."""
        k = self.kinematics
        M, h = planar_chain.joint_dynamics(q, qdot, params, k)
        phi, J, jdq = planar_chain.closure_terms(
            q,
            qdot,
            k,
        )
        return M, h, phi, J, jdq

    def residual(self, q) -> np.ndarray:
        k = self.kinematics
        return planar_chain.closure_terms(
            q,
            q,
            k,
        )[0]

    def check_pose(self, q2, guess=None) -> np.ndarray:
        q = self.solve_closure(q2, self.start if guess is None else guess)
        self.check_not_singular(q, q2)
        return q

    def residual_and_jacobian(self, q):
        """(phi, J) at q."""
        k = self.kinematics
        phi, J, _ = planar_chain.closure_terms(
            np.asarray(q, float),
            np.asarray(q, float),
            k,
        )
        return phi, J

    def manifold_model(self, q, q2dot, params):
        """(M~, h~, D, J1) at a closed pose q (closed_chain.reduced_model)."""
        k = self.kinematics
        return _manifold_model(
            q,
            np.asarray(q2dot, float),
            params,
            self._dependent,
            self._independent,
            k,
        )

    # ---- drawing
    def arm_points(self, q) -> list[np.ndarray]:
        k = self.kinematics
        theta = planar_chain.absolute_angles(np.asarray(q, float), k.arm, k.first, k.base)
        points = []
        for index in range(len(k.first)):
            part = slice(k.first[index], k.last[index] + 1)
            steps = np.c_[np.cos(theta[part]), np.sin(theta[part])] * k.lengths[part, None]
            points.append(
                np.vstack([k.base[index, :2], k.base[index, :2] + np.cumsum(steps, axis=0)])
            )
        return points

    @property
    def arm_labels(self) -> tuple:
        return tuple(f"{a.name} ({len(a.links)} links)" for a in self.description.arms)

    @property
    def bases(self) -> tuple:
        return tuple(tuple(a.base) for a in self.description.arms)

    def drawing(self, q):
        """Each arm's links, then the object through the grasps (in order along its x axis)."""
        arms = self.arm_points(q)
        grasps = self.description.object.grasps
        names = [a.name for a in self.description.arms]
        order = sorted(range(len(grasps)), key=lambda i: grasps[i].position[0])
        tips = np.array([arms[names.index(grasps[i].arm)][-1] for i in order])
        return [(points, index) for index, points in enumerate(arms)] + [(tips, None)]

    def grasp_point(self, q) -> np.ndarray:
        """The tip of the arm whose constraint comes first in lambda (grasp 1's)."""
        return self.arm_points(q)[int(self.kinematics.holders[0])][-1]

    def scene_model(self) -> PlanarGeometry:
        """The arms, and the object as a bar through its grasps on the carrying arm's last
        link; the force at the tip of the arm whose constraint comes first in lambda."""
        d, k = self.description, self.kinematics
        grasps = d.object.grasps
        xs = [g.position[0] for g in grasps]
        g0 = grasps[0]
        # the bar's centre and axis in the object frame, then in the carrier's last-link
        # frame: link -> tip (l, 0) -> object (grasp 0 inverted)
        centre = ((min(xs) + max(xs)) / 2, float(np.mean([g.position[1] for g in grasps])))
        c, s = math.cos(math.radians(g0.angle_deg)), math.sin(math.radians(g0.angle_deg))
        dx, dy = centre[0] - g0.position[0], centre[1] - g0.position[1]
        x, y = c * dx + s * dy, -s * dx + c * dy
        carrier = int(k.carrier)
        lengths = tuple(tuple(link.length for link in a.links) for a in d.arms)
        bar = (
            carrier,
            len(lengths[carrier]) - 1,
            lengths[carrier][-1] + x,
            y,
            -math.radians(g0.angle_deg),
            max(xs) - min(xs) + 2 * OBJECT_WIDTH,
        )
        return PlanarGeometry(
            bases=tuple((*a.base, math.radians(a.base_angle_deg)) for a in d.arms),
            lengths=lengths,
            force_arm=int(k.holders[0]),
            object_bar=bar,
        )

    def tips(self, q) -> np.ndarray:
        """(N, 3): each arm's tip x, y, angle."""
        k = self.kinematics
        return planar_chain.tip_poses(np.asarray(q, float), k)

    def object_point(self, q) -> np.ndarray:
        """The object frame's origin: grasp 0's tip frame moved by (grasp 0)^-1."""
        x, y, angle = self.tips(q)[self.kinematics.carrier]
        ox, oy, _ = _compose((x, y, angle), _invert(_pose(self.description.object.grasps[0])))
        return np.array([ox, oy])


def _pose(grasp) -> tuple:
    return (float(grasp.position[0]), float(grasp.position[1]), math.radians(grasp.angle_deg))


def _compose(a, b) -> tuple:
    """a b for planar poses (x, y, angle)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def _invert(a) -> tuple:
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-(c * a[0] + s * a[1]), -(-s * a[0] + c * a[1]), -a[2])


# ---------------------------------------------------------------- loading

PAPER_TEAM = PaperTeam()


_TEAMS: dict = {}  # id of a (cached) description -> (description, its PlanarTeam)


def load_team(name_or_path: str) -> Team:
    """ "paper" (the closed form), a spatial description's SpatialTeam (mm_drake.teams.spatial) or a
    planar description's PlanarTeam (one per description)."""
    if name_or_path == "paper":
        return PAPER_TEAM
    from . import spatial, spatial_description  # 3D arms from model files

    if spatial_description.is_spatial(name_or_path):
        return spatial.load_spatial_team(name_or_path)
    description = load_description(name_or_path)
    key = id(description)
    if key not in _TEAMS:
        _TEAMS[key] = (description, PlanarTeam(description))
    return _TEAMS[key][1]
