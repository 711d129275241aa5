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
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.solvers import Solve

from ..paper.kinematics import PoseError
from .spatial import SpatialTeam, transform

STARTS = 40
LIMIT_MARGIN = math.radians(10.0)  # kept from each joint limit (at most 10% of the range)
TOLERANCE = 1e-6  # m, rad: the solver's; Newton then closes the chain to NEWTON_TOLERANCE
TASK_TOLERANCE = 1e-12  # m, rad: a task's object pose after Gauss-Newton's polish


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
            angles = degrees_text(self.q[offset : offset + count])
            lines.append(f"  - {{name: {arm.name}, start_deg: {angles}}}")
            offset += count
        lines.append(f"q2_deg: {degrees_text(self.q2())}  # for the config's trajectory")
        return "\n".join(lines) + "\n"


def degrees_text(values) -> str:
    """Angles (rad) as a YAML list of degrees to 1e-3 deg."""
    return "[" + ", ".join(f"{math.degrees(x):.3f}" for x in values) + "]"


def find_pose(
    team: SpatialTeam, pose, starts: int = STARTS, seed: int = 0, near=None, margin=LIMIT_MARGIN
) -> StartPose:
    """The closed pose with the object's frame at `pose` (xyz m, rpy_deg) farthest from a
    singular one, of `starts` InverseKinematics solves from random joint angles within the
    limits less `margin` (rad; at most a tenth of a range). With `near` (q, team order): the
    closed pose nearest it, solved from `near` with the distance to it as the cost (`starts` 1
    is enough). PoseError when none closes."""
    plant, model = team.model.plant, team.model
    X_WO = transform(pose)
    low, high = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    margin = np.minimum(margin, 0.1 * (high - low))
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
    if near is not None:  # the closed pose nearest `near`: a least-squares pull towards it
        near_plant = np.asarray(near, float)[np.argsort(model.q_index)]
        ik.get_mutable_prog().AddQuadraticErrorCost(np.eye(len(near_plant)), near_plant, ik.q())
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
            guess = np.clip(near_plant, low, high)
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
            f"object pose xyz {_listed(pose.xyz)} m, rpy_deg {_listed(pose.rpy_deg)}: no closed "
            f"pose within the joint limits from {starts} starts (out of reach?)"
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


def task_q2(team: SpatialTeam, initial=None, final=None, q2_initial=None):
    """(q2 at the task's start, q2 at its end), rad, for the held object's frame at the poses
    `initial` and `final` (PoseDescription, or None: `q2_initial` as given; no end pose: None),
    found by find_pose nearest the description's start pose (`start_deg`, for the start) and
    nearest the start's closed pose (for the end): the branch the trial's Newton's method then
    follows. PoseError when a pose is out of reach or Newton from there reaches another closed
    pose than the solver's. Cached per team and poses."""
    key = (id(team), _pose_key(initial), _pose_key(final), _pose_key(q2_initial))
    found = _TASKS.get(key)
    if found is not None and found[0] is team:
        return found[1]
    if initial is not None:
        q_start = nearest_pose(team, initial, team.start, "start")
    else:
        q_start = team.solve_closure(np.asarray(q2_initial, float), team.start)
    q2_final = None
    if final is not None:
        q2_final = nearest_pose(team, final, q_start, "end")[list(team.independent)]
    result = (q_start[list(team.independent)], q2_final)
    if len(_TASKS) >= 64:
        _TASKS.clear()
    _TASKS[key] = (team, result)
    return result


_TASKS: dict = {}


def _pose_key(value):
    if value is None:
        return None
    if isinstance(value, np.ndarray | list | tuple):
        return tuple(float(x) for x in value)
    return (tuple(map(float, value.xyz)), tuple(map(float, value.rpy_deg)))


def nearest_pose(team: SpatialTeam, pose, near, which: str) -> np.ndarray:
    """The closed pose (team order) with the object at `pose` nearest `near`, checked to be
    the one Newton's method reaches from `near`."""
    where = f"the {which} pose xyz {_listed(pose.xyz)} m, rpy_deg {_listed(pose.rpy_deg)}"
    try:
        q = find_pose(team, pose, starts=1, near=near, margin=0.0).q
    except PoseError:
        raise PoseError(
            f"{where}: no closed pose within the joint limits near the {_named(which)} (out "
            "of the arms' reach, or on another branch: mm-drake pose DESCRIPTION --xyz X Y Z "
            "--rpy-deg R P Y searches them all)"
        ) from None
    q = _polished(team, q, transform(pose), where)
    newton = team.solve_closure(q[list(team.independent)], near)
    if np.abs(newton - q).max() > 1e-6:
        raise PoseError(
            f"{where}: Newton's method from the {_named(which)} reaches another closed pose "
            "than the solver's (a branch change on the way); set start_deg nearer the pose "
            "(mm-drake pose DESCRIPTION prints one)"
        )
    return q


def _named(which: str) -> str:
    return "description's start_deg" if which == "start" else "start pose"


def _listed(values) -> str:
    return "[" + ", ".join(f"{float(x):g}" for x in values) + "]"


def _polished(team: SpatialTeam, q, X_WO: RigidTransform, where: str) -> np.ndarray:
    """q (team order) moved by Gauss-Newton's least-norm steps until the object's frame is at
    X_WO and the chain closed, both to TASK_TOLERANCE (the solver stops at TOLERANCE)."""
    plant, model = team.model.plant, team.model
    context = plant.CreateDefaultContext()
    order = np.argsort(model.q_index)
    frame, world = model.object_body.body_frame(), plant.world_frame()
    q = np.array(q, float)
    for _ in range(20):
        plant.SetPositions(context, q[order])
        X = frame.CalcPoseInWorld(context)
        turn = (X.rotation() @ X_WO.rotation().transpose()).ToAngleAxis()
        error = np.concatenate([turn.axis() * turn.angle(), X.translation() - X_WO.translation()])
        phi, J = team.residual_and_jacobian(q)
        if max(np.abs(error).max(), np.abs(phi).max()) < TASK_TOLERANCE:
            return q
        J_object = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kQDot, frame, np.zeros(3), world, world
        )[:, model.q_index]
        A = np.vstack([J_object, J])
        q = q - np.linalg.lstsq(A, np.concatenate([error, phi]), rcond=None)[0]
    raise PoseError(f"{where}: the object's pose cannot be met to {TASK_TOLERANCE:g} (singular?)")
