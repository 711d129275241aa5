"""Team: the one seam between a cooperative system and everything that runs or draws it (the
plant and the controller of mm_drake.systems.cooperative, the diagram, the runner, the figures and
the
viewers); the tolerances of closing its chain; Newton's method, written once.

The implementations: the paper's pair in Appendix G's closed form and any planar team from a
description (mm_drake.teams.planar), arms in 3D from model files (mm_drake.teams.spatial)."""

from __future__ import annotations

import abc
import math
from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)
from ..core.layout import Sizes
from ..paper.kinematics import PoseError

NEWTON_TOLERANCE = 1e-13  # m, rad: largest |phi| at which Omega's Newton iteration stops
NEWTON_ITERATIONS = 50
# Configs keep the task away from singular poses: Omega's derivative -J1^-1 J2 must exist with
# margin (the paper's pair: |cos q12| <= 1 - SINGULAR_MARGIN; a team: the smallest singular
# value of J1 at least SINGULAR_VALUE).
SINGULAR_MARGIN = 1e-3
SINGULAR_VALUE = 1e-2
OMEGA_SINGULAR_MARGIN = 1e-6  # at run time: where Omega's derivative stops existing
OBJECT_WIDTH = 0.09  # m: the viewer's held object (a planar team's bar overhangs its grasps by it)


class PathError(PoseError):
    """A pose of a path (sample `index`) the closed chain cannot take."""

    def __init__(self, index: int, message: str):
        super().__init__(message)
        self.index = index


class PlanarGeometry(NamedTuple):
    """What the 2D viewer builds its drawing plant from (mm_drake.viewer.meshcat_scene): each arm's
    base (x, y in m, angle in rad) and link lengths (m); the links drawn as the held object
    ((arm, link), 0-based: the paper's common link); a held object that is a body of its own,
    (arm, link, x, y, angle, length): a bar of that length (m) centred at (x, y) (m) and turned
    by angle (rad) in that link's frame; and the arm at whose tip the force lambda (its first
    two components) is drawn."""

    bases: tuple  # ((x, y, angle), ...) per arm
    lengths: tuple  # ((l_0, l_1, ...), ...) per arm
    force_arm: int
    object_links: tuple = ()
    object_bar: tuple = ()


class Team(abc.ABC):
    """What the plant, the controller, the diagram, the runner, the figures and the viewers
    need of a cooperative system. Attributes every team sets:

    - ``name``; ``sizes`` (layout.Sizes: n joints, m constraints, k independent joints);
      ``independent`` and ``dependent`` (the indices of q2 and q1 in q); ``joint_names``;
    - ``start``: the pose (n, rad) Newton's first guess is (a closed pose);
    - ``true_parameters`` and ``nominal_parameters``: the plant's numeric parameter and the
      controller's model (the paper's pair: Table I "True" and "Estimated");
    - ``dimension``: 2 (planar teams, drawn in the x-y plane) or 3;
    - ``arm_labels``, ``object_label``, ``bases``: the figures' legend and ground.
    """

    name: str
    sizes: Sizes
    independent: tuple  # indices of q2 in q
    dependent: tuple  # indices of q1 in q
    joint_names: tuple
    start: np.ndarray
    true_parameters: np.ndarray
    nominal_parameters: np.ndarray
    dimension: int = 2
    arm_labels: tuple = ()
    object_label = "held object"
    bases: tuple = ()

    @property
    def q2_state(self) -> tuple:
        """Indices of q2 in the state (q, qdot)."""
        return self.independent

    @property
    def q2dot_state(self) -> tuple:
        return tuple(self.sizes.joints + j for j in self.independent)

    # ---- parameters
    @abc.abstractmethod
    def parameters(self, payload: float = 0.0) -> np.ndarray:
        """The true parameters with a point mass `payload` (kg) at the held object."""

    def scaled_parameters(self, scale: float, payload: float = 0.0) -> np.ndarray:
        """The true parameters with every link's and the object's mass and inertia times
        `scale`, then a point mass `payload` (kg) at the held object. Here for a parameter
        vector linear in the masses and inertias (the paper's lumped constants, a planar
        team's coefficients: tests/test_hidden.py checks it against scaled descriptions)."""
        if scale == 1.0:
            return self.parameters(payload)
        base = self.parameters(0.0)
        return scale * base + (self.parameters(payload) - base)

    def with_tables(self, true, nominal) -> Team:
        """This team with the paper's parameter tables `true` and `nominal`
        (parameters.ModelParameters: a config's plant_parameters and controller_parameters).
        Only the paper's pair is described by them; any other team has its parameters from its
        description and returns itself."""
        return self

    # ---- closing the chain
    @abc.abstractmethod
    def solve_closure(self, q2, guess=None) -> np.ndarray:
        """Q(0, q2): the whole pose with the dependent joints closing the chain (Newton from
        `guess` where the team has no closed form). Raises PoseError where that is not
        possible."""

    def closed_chain_pose(self, q2) -> np.ndarray:
        """Q(0, q2) (from the start pose)."""
        return self.solve_closure(q2, self.start)

    @abc.abstractmethod
    def check_pose(self, q2, guess=None) -> np.ndarray:
        """Q(0, q2) away from singular poses (and within joint limits); PoseError otherwise."""

    def check_path(self, path) -> None:
        """Every q2 of `path` (in order) can be taken; PathError naming the first that cannot.
        Each pose from the one before, as the controller finds them."""
        guess = self.start
        for index, q2 in enumerate(path):
            try:
                guess = self.check_pose(q2, guess)
            except PoseError as error:
                raise PathError(index, str(error)) from None

    def poses_along(self, path) -> list[np.ndarray]:
        """Q(0, q2) at each q2 of `path`, in order, each from the pose before."""
        poses, guess = [], self.start
        for q2 in path:
            guess = self.solve_closure(q2, guess)
            poses.append(guess)
        return poses

    @abc.abstractmethod
    def residual(self, q) -> np.ndarray:
        """phi(q) (m): the closure constraints' residual."""

    @abc.abstractmethod
    def residual_and_jacobian(self, q):
        """(phi, J = dphi/dq) at q."""

    # ---- what the systems evaluate
    @abc.abstractmethod
    def terms(self, q, qdot, params):
        """(M, h, phi, J, Jdot qdot) at (q, qdot): M qddot + h = tau - J^T lambda."""

    @abc.abstractmethod
    def plant_solution(self, q, qdot, tau, G, params, stabilization: float) -> np.ndarray:
        """(qddot, lambda) of the constrained dynamics (closed_chain.kkt_solution)."""

    @abc.abstractmethod
    def plant_outputs(self, x, tau, G, params, stabilization: float) -> np.ndarray:
        """The plant's cached solution at the state x (layout.solution_layout): qddot, lambda,
        the applied torque tau - G lambda, then the state derivative (qdot, qddot)."""

    @abc.abstractmethod
    def controller_model(self, x, r, v, guess, params, gains):
        """(q = Q(0, q2) or None, tau_ff, G, M~, J1) of eq. (6) at the state x and the
        reference r (layout.reference_layout); q is the next Newton guess (None: the team has
        a closed form). PoseError where the chain cannot close. gains: (kp, kv, kf)."""

    @abc.abstractmethod
    def manifold_model(self, q, q2dot, params):
        """(M~, h~, D, J1) of eq. (3) at a closed pose q and q2dot."""

    # ---- what is drawn and logged
    @abc.abstractmethod
    def arm_points(self, q) -> list[np.ndarray]:
        """Per arm, (points, dimension): base, joints, tip (m)."""

    @abc.abstractmethod
    def object_point(self, q) -> np.ndarray:
        """The held object's reference point (dimension values, m), whose path is drawn."""

    @abc.abstractmethod
    def drawing(self, q) -> list[tuple[np.ndarray, int | None]]:
        """What a figure draws at q: (points (p, dimension), arm index, or None for the held
        object)."""

    @abc.abstractmethod
    def grasp_point(self, q) -> np.ndarray:
        """Where the viewers draw the force lambda: the grasp of the first holding arm (m)."""

    @abc.abstractmethod
    def scene_model(self):
        """What the viewer's drawing plant is built from (mm_drake.viewer.meshcat_scene.Scene): a
        PlanarGeometry (dimension 2) or the team's spatial description (dimension 3)."""

    def force_units(self) -> tuple:
        """The unit of each multiplier: per grasp constraint x, y force (N), moment (N m)."""
        return ("N", "N", "N m") * (self.sizes.constraints // 3)


def newton_method(terms, solve):
    """Newton's method on the closure, the one written here: `newton(q2, guess, dependent,
    independent, data, tolerance, iterations)` -> (q, iterations used, or -1 when it did not
    converge): the dependent joints that close the chain at q2 from `guess`, each step halved
    until |phi| falls. terms(q, data) -> (phi, J); solve(J, phi, dependent) -> the step delta
    with J[:, dependent] delta = phi. With numba kernels the result is compiled where compiled
    code calls it (a planar team's controller); with Python functions it is plain Python (a
    spatial team's calculator). Element loops, not fancy indexing: numba compiles them to
    plain loops, and the vectors are a few joints long."""

    @register_jitable
    def newton(q2, guess, dependent, independent, data, tolerance, iterations):
        q = guess.copy()
        for c in range(independent.shape[0]):
            q[independent[c]] = q2[c]
        phi, J = terms(q, data)
        size = np.abs(phi).max()
        for step in range(iterations):
            if size <= tolerance:
                return q, step
            delta = solve(J, phi, dependent)
            scale = 1.0
            trial = q.copy()
            for _ in range(30):
                trial = q.copy()
                for c in range(dependent.shape[0]):
                    trial[dependent[c]] -= scale * delta[c]
                phi_t, J_t = terms(trial, data)
                size_t = np.abs(phi_t).max()
                if size_t < size or size_t <= tolerance:
                    break
                scale *= 0.5
            q, phi, J, size = trial, phi_t, J_t, size_t
        return q, -1 if size > tolerance else iterations

    return newton


class NewtonTeam(Team):
    """A team whose Omega is Newton's method (newton_method) from a guess: first from
    `self.start`, then (along a path) from the pose before, as the controller does. The planar
    teams (mm_drake.teams.planar.PlanarTeam) and the spatial ones (mm_drake.teams.spatial). A
    subclass sets
    `_newton` (newton_method of its kernels), `_newton_data` (what they take after q),
    `_dependent` and `_independent` (int arrays)."""

    _newton = None
    _newton_data = None
    _dependent: np.ndarray
    _independent: np.ndarray

    def solve_closure(self, q2, guess=None) -> np.ndarray:
        """Q(0, q2) by Newton's method from `guess` (n; default the start pose); PoseError when
        it does not converge."""
        q2 = np.asarray(q2, float)
        q, used = self._newton(
            q2,
            np.asarray(self.start if guess is None else guess, float),
            self._dependent,
            self._independent,
            self._newton_data,
            NEWTON_TOLERANCE,
            NEWTON_ITERATIONS,
        )
        if used < 0 or not np.isfinite(q).all():
            raise self.not_closed(q2, np.abs(self.residual(q)).max())
        return q

    @staticmethod
    def not_closed(q2, largest: float) -> PoseError:
        """The error of a Newton iteration that did not close the chain at q2."""
        return PoseError(
            f"q2 = ({shown_degrees(q2)}) deg: Newton's method did not close the chain in "
            f"{NEWTON_ITERATIONS} steps (largest |phi| {largest:.3g}): out of reach or singular"
        )

    def check_not_singular(self, q, q2) -> None:
        """PoseError when the dependent joints' block J1 of the constraint Jacobian at q has a
        singular value below SINGULAR_VALUE (Omega's derivative -J1^-1 J2 without margin)."""
        _, J = self.residual_and_jacobian(q)
        smallest = np.linalg.svd(J[:, list(self.dependent)], compute_uv=False).min()
        if smallest < SINGULAR_VALUE:
            raise PoseError(
                f"q2 = ({shown_degrees(q2)}) deg is near a singular pose: the dependent joints' "
                f"block J1 of the constraint Jacobian has a singular value "
                f"{smallest:.2g} < {SINGULAR_VALUE:g}"
            )


def shown_degrees(q2) -> str:
    """q2 (rad) as the errors show it: degrees to 3 decimals, comma-separated."""
    return ", ".join(f"{math.degrees(x):.3f}" for x in np.asarray(q2, float))
