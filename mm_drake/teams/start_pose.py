"""Joint angles where a spatial team's chain closes with the held object at a stated pose
(`mm-drake pose DESCRIPTION`): Drake's InverseKinematics on the team's MultibodyPlant, within the
models' joint limits less a margin (10 deg, or a tenth of a shorter range), from many random
starts (every other start with the arms of one model file at the same angles: a layout mirrored
about the object closes there). Each pose found is polished by Newton's method (Omega, to 1e-13);
of them, the one farthest from a singular pose (the largest smallest singular value of J1, the
dependent joints' block of the constraint Jacobian) is returned.

The constraints: the object's frame at the stated pose in the world (it rides on grasp 0's arm),
each holding arm's grasp frame G_i on its target T_i on the object (position and orientation),
and every moving link's origin no lower than the lowest base (the arms stand on a floor). Angles
are moved by whole turns into [-180, 180) deg where the limits allow. With more joints than
constraints (a redundant team), the starts explore the self-motion and the best of them is kept:
a search, not a proof of the maximum.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve

from ..paper.kinematics import PoseError
from .spatial import SpatialTeam, transform

STARTS = 40
LIMIT_MARGIN = math.radians(10.0)  # kept from each joint limit (at most 10% of the range)
TOLERANCE = 1e-6  # m, rad: the solver's; Newton then closes the chain to NEWTON_TOLERANCE


class StartPose:
    """What `find_pose` found: q (team order, rad), its smallest singular value of J1, and
    how many of the starts reached a closed pose."""

    def __init__(self, team: SpatialTeam, q, sigma: float, closed: int, starts: int):
        self.team, self.q, self.sigma, self.closed, self.starts = team, q, sigma, closed, starts

    def q2(self) -> np.ndarray:
        return self.q[list(self.team.independent)]

    def choices(self) -> list[str]:
        """For each independent joint of a holding arm (a redundant team's), the smallest
        singular value of J1 at q were it swapped with each dependent joint of its arm."""
        team, lines = self.team, []
        _, J = team.residual_and_jacobian(self.q)
        arm_of = [name.split(".")[0] for name in team.joint_names]
        carrier = team.description.object.grasps[0].arm
        for i in team.independent:
            if arm_of[i] == carrier:
                continue
            values = []
            for j in team.dependent:
                if arm_of[j] != arm_of[i]:
                    continue
                dependent = [i if d == j else d for d in team.dependent]
                sigma = np.linalg.svd(J[:, dependent], compute_uv=False).min()
                values.append(f"{team.joint_names[j]} {sigma:.3g}")
            lines.append(
                f"{team.joint_names[i]} independent: {self.sigma:.3g}; instead of it, "
                + ", ".join(values)
            )
        return lines

    def yaml(self, header: str = "") -> str:
        """The lines to paste: each arm's start_deg (the description) and q2 in degrees (the
        config's trajectory.q2_initial_deg or q2_final_deg)."""
        team, lines = self.team, []
        if header:
            lines.append(f"# {header}")
        lines.append(
            f"# smallest singular value of J1: {self.sigma:.3g} (best of {self.closed} closed "
            f"poses from {self.starts} starts)"
        )
        lines.extend(f"# {line}" for line in self.choices())
        lines.append("arms:  # each arm's start_deg, for the description")
        offset = 0
        for arm, model in zip(team.description.arms, team.model.arms):
            count = len(model.joints)
            angles = _degrees(self.q[offset : offset + count])
            lines.append(f"  - {{name: {arm.name}, start_deg: {angles}}}")
            offset += count
        lines.append(f"q2_deg: {_degrees(self.q2())}  # for the config's trajectory")
        return "\n".join(lines) + "\n"


def _degrees(values) -> str:
    return "[" + ", ".join(f"{math.degrees(x):.3f}" for x in values) + "]"


def find_pose(team: SpatialTeam, pose, starts: int = STARTS, seed: int = 0, near=None) -> StartPose:
    """The closed pose with the object's frame at `pose` (xyz m, rpy_deg) farthest from a
    singular one, of `starts` InverseKinematics solves from random joint angles within the
    limits (with `near`, q in team order, the one start: the closed pose nearest that branch);
    PoseError when none closes."""
    plant, model = team.model.plant, team.model
    X_WO = transform(pose)
    low, high = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    margin = np.minimum(LIMIT_MARGIN, 0.1 * (high - low))
    low, high = low + margin, high - margin
    lower, upper = np.maximum(low, -math.pi), np.minimum(high, math.pi)
    rng = np.random.default_rng(seed)
    ik = InverseKinematics(plant, with_joint_limits=False)
    ik.get_mutable_prog().AddBoundingBoxConstraint(low, high, ik.q())
    frame = model.object_body.body_frame()
    ik.AddPositionConstraint(
        frame, np.zeros(3), plant.world_frame(), X_WO.translation(), X_WO.translation()
    )
    ik.AddOrientationConstraint(plant.world_frame(), X_WO.rotation(), frame, RotationMatrix(), 0.0)
    floor = min(arm.base.xyz[2] for arm in team.description.arms)
    for arm in model.arms:  # every moving link's origin above the lowest base
        for body, _ in arm.links:
            ik.AddPositionConstraint(
                body.body_frame(),
                np.zeros(3),
                plant.world_frame(),
                [-np.inf, -np.inf, floor],
                [np.inf, np.inf, np.inf],
            )
    for target, holder in zip(model.targets, model.holders):
        grasp = model.arms[holder].grasp
        ik.AddPositionConstraint(grasp, np.zeros(3), target, np.zeros(3), np.zeros(3))
        ik.AddOrientationConstraint(target, RotationMatrix(), grasp, RotationMatrix(), 0.0)
    best, closed = None, 0
    same = _same_models(team)
    for start in range(starts):
        guess = rng.uniform(lower, upper)
        if near is not None:
            guess = np.clip(np.asarray(near, float)[np.argsort(model.q_index)], low, high)
        elif start % 2 == 0:  # every arm of one model file at the first one's angles
            for first, other in same:
                guess[other] = guess[first]
        ik.get_mutable_prog().SetInitialGuess(ik.q(), guess)
        result = Solve(ik.prog())
        if not result.is_success():
            continue
        q = wrapped(result.GetSolution(ik.q())[model.q_index], team)  # team order
        try:
            q = team.solve_closure(q[list(team.independent)], q)
        except PoseError:
            continue
        if not _at(team, q, X_WO):
            continue
        closed += 1
        _, J = team.residual_and_jacobian(q)
        sigma = np.linalg.svd(J[:, list(team.dependent)], compute_uv=False).min()
        if best is None or sigma > best[1]:
            best = (q, sigma)
    if best is None:
        raise PoseError(
            f"object pose xyz {list(pose.xyz)} m, rpy_deg {list(pose.rpy_deg)}: no closed pose "
            f"within the joint limits from {starts} starts (out of reach?)"
        )
    return StartPose(team, best[0], float(best[1]), closed, starts)


def _same_models(team: SpatialTeam) -> list:
    """(plant positions of an arm, the same joints of a later arm of the same model file)."""
    d, model, pairs = team.description, team.model, []
    for i, arm in enumerate(d.arms):
        for j in range(i + 1, len(d.arms)):
            if not arm.shares and d.model_path(d.arms[j]) == d.model_path(arm):
                first = [joint.position_start() for joint in model.arms[i].joints]
                other = [joint.position_start() for joint in model.arms[j].joints]
                if len(first) == len(other):
                    pairs.append((first, other))
    return pairs


def wrapped(q, team: SpatialTeam) -> np.ndarray:
    """q with each angle moved by whole turns into [-180, 180) deg where its limits allow."""
    q = np.array(q, float)
    turned = (q + math.pi) % (2 * math.pi) - math.pi
    inside = (turned >= team._lower) & (turned <= team._upper)
    q[inside] = turned[inside]
    return q


def _at(team: SpatialTeam, q, X_WO: RigidTransform) -> bool:
    """Whether the object's frame is at X_WO (to the solver's tolerance, 10x)."""
    context = team.model.plant.CreateDefaultContext()
    team.model.plant.SetPositions(context, np.asarray(q, float)[np.argsort(team.model.q_index)])
    X = team.model.object_body.body_frame().CalcPoseInWorld(context)
    return bool(
        np.abs(X.translation() - X_WO.translation()).max() < 10 * TOLERANCE + 1e-5
        and np.abs(X.rotation().matrix() - X_WO.rotation().matrix()).max() < 1e-4
    )
