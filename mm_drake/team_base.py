"""What the diagram, the runner and the figures need of a cooperative system (`Team`), and the
tolerances of closing its chain; the systems themselves are in mm_drake.team (the paper's pair,
planar teams) and mm_drake.spatial (arms from model files)."""

from __future__ import annotations

import math

import numpy as np

from .kinematics import PoseError
from .layout import Sizes

NEWTON_TOLERANCE = 1e-13  # m, rad: largest |phi| at which Omega's Newton iteration stops
NEWTON_ITERATIONS = 50
# Configs keep the task away from singular poses: Omega's derivative -J1^-1 J2 must exist with
# margin (the paper's pair: |cos q12| <= 1 - SINGULAR_MARGIN; a team: the smallest singular
# value of J1 at least SINGULAR_VALUE).
SINGULAR_MARGIN = 1e-3
SINGULAR_VALUE = 1e-2
OMEGA_SINGULAR_MARGIN = 1e-6  # at run time: where Omega's derivative stops existing


class PathError(PoseError):
    """A pose of a path (sample `index`) the closed chain cannot take."""

    def __init__(self, index: int, message: str):
        super().__init__(message)
        self.index = index


class Team:
    """What the diagram, the runner and the figures need of a cooperative system."""

    name: str
    sizes: Sizes
    independent: tuple  # indices of q2 in q
    dependent: tuple  # indices of q1 in q
    joint_names: tuple

    @property
    def q2_state(self) -> tuple:
        """Indices of q2 in the state (q, qdot)."""
        return self.independent

    @property
    def q2dot_state(self) -> tuple:
        return tuple(self.sizes.joints + j for j in self.independent)

    def closed_chain_pose(self, q2) -> np.ndarray:
        """Q(0, q2): the whole pose with the dependent joints closing the chain. Raises
        PoseError where that is not possible."""
        raise NotImplementedError

    def check_pose(self, q2) -> np.ndarray:
        """Q(0, q2) away from singular poses; PoseError otherwise."""
        raise NotImplementedError

    def check_path(self, path) -> None:
        """Every q2 of `path` (in order) can be taken; PathError naming the first that cannot."""
        for index, q2 in enumerate(path):
            try:
                self.check_pose(q2)
            except PoseError as error:
                raise PathError(index, str(error)) from None

    def arm_points(self, q) -> list[np.ndarray]:
        """Per arm, (links + 1, 2): base, joints, tip (m), for drawing."""
        raise NotImplementedError

    def object_point(self, q) -> np.ndarray:
        """The held object's reference point (x, y), whose path the figures draw."""
        raise NotImplementedError

    def drawing(self, q) -> list[tuple[np.ndarray, int | None]]:
        """What a figure draws at q: (points (p, 2), arm index, or None for the held object)."""
        raise NotImplementedError

    arm_labels: tuple = ()
    object_label = "held object"
    bases: tuple = ()

    def poses_along(self, path) -> list[np.ndarray]:
        """Q(0, q2) at each q2 of `path`, in order."""
        return [self.closed_chain_pose(q2) for q2 in path]

    def force_units(self) -> tuple:
        """The unit of each multiplier: per grasp constraint x, y force (N), moment (N m)."""
        return ("N", "N", "N m") * (self.sizes.constraints // 3)


class NewtonTeam(Team):
    """A team whose Omega is Newton's method from a guess: `solve_closure(q2, guess)`, first
    from `self.start`, then (along a path) from the pose before, as the controller does. The
    planar teams (mm_drake.team.PlanarTeam) and the spatial ones (mm_drake.spatial)."""

    start: np.ndarray

    def solve_closure(self, q2, guess) -> np.ndarray:
        raise NotImplementedError

    def residual_and_jacobian(self, q):
        """(phi, J) at q."""
        raise NotImplementedError

    def closed_chain_pose(self, q2) -> np.ndarray:
        return self.solve_closure(q2, self.start)

    def check_path(self, path) -> None:
        guess = self.start
        for index, q2 in enumerate(path):  # Newton from the pose before, as the controller does
            try:
                guess = self.check_pose(q2, guess)
            except PoseError as error:
                raise PathError(index, str(error)) from None

    def poses_along(self, path) -> list[np.ndarray]:
        poses, guess = [], self.start
        for q2 in path:  # Newton from the pose before
            guess = self.solve_closure(q2, guess)
            poses.append(guess)
        return poses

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
