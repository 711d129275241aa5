"""A spatial description's arms put into a MultibodyPlant (used by
mm_drake.teams.spatial.build_model):
the model files parsed (package:// URIs through the description's PackageMap; arms naming one
file share one copy of it), each model's root welded to the world at its arm's base pose (a
`world` link of the model is that pose), the joints off the arms' chains held (each replaced by
a weld at its stated position, so that the plant's positions are the chains' joints alone), and
the grasp frames. Every problem a model file can have here is a DescriptionError: one line
naming the field, the value and what is allowed.

Drawing (a SceneGraph given) parses a copy of each file without its collision geometry: the
recordings draw illustration geometry only, and Drake refuses collision meshes it cannot make a
convex hull of (.stl, .dae)."""

from __future__ import annotations

import logging
import math
import pathlib
import xml.etree.ElementTree as ET
from typing import NamedTuple

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.tree import FixedOffsetFrame

from .description import DescriptionError
from .spatial_description import MAX_JOINTS, SpatialArm, SpatialDescription

CHAIN_JOINT = "revolute"
HELD_JOINTS = ("revolute", "prismatic")


class ArmModel(NamedTuple):
    """One arm in a team's MultibodyPlant."""

    instance: object
    joints: tuple  # its revolute joints, root to tip
    last_link: object  # the last joint's child body
    grasp: object  # the grasp frame G (on the last link, or on a frame welded to it)
    links: tuple  # (body, link index) of every body that moves: joint k's child is link k


def transform(pose) -> RigidTransform:
    """A description's pose (xyz in m, rpy_deg) as a RigidTransform."""
    return RigidTransform(RollPitchYaw(np.radians(pose.rpy_deg)), np.asarray(pose.xyz, float))


def add_arms(plant, scene_graph, d: SpatialDescription) -> tuple[ArmModel, ...]:
    """Parses the arms' models into `plant` (not finalized), places and holds them, and adds
    the grasp frames; the ArmModel of each arm, in the description's order."""
    names = [arm.name for arm in d.arms]
    groups: dict = {}  # index of the arm with the model -> the arms in its copy
    for index, arm in enumerate(d.arms):
        groups.setdefault(names.index(arm.shares) if arm.shares else index, []).append(index)
    arms: dict = {}
    for first, indices in groups.items():
        field = f"arms[{first}].model"
        path = d.model_path(d.arms[first])
        before = set(plant.GetConstraintIds())
        instance = _parse(plant, scene_graph, d, d.arms[first], path, field, indices)
        # the parser's coupler constraints (URDF mimic tags): only between held joints, which
        # become welds; the plant must have none left to remove a joint
        for constraint in set(plant.GetConstraintIds()) - before:
            plant.RemoveConstraint(constraint)
        arms.update(_place_and_hold(plant, d, instance, indices, mimics(path)))
    return tuple(arms[index] for index in range(len(d.arms)))


# ---------------------------------------------------------------- parsing


def _parse(plant, scene_graph, d, arm: SpatialArm, path, field, indices):
    prefix = "_".join(d.arms[i].name for i in indices)
    parser = Parser(plant, scene_graph, prefix)
    warnings = _ParserWarnings()
    try:
        parser.package_map().AddMap(d.package_map())
        if scene_graph is None:
            instances = parser.AddModels(str(path))
        else:
            text, kind = illustration_only(path)
            instances = parser.AddModelsFromString(text, kind)
    except (RuntimeError, ValueError, ET.ParseError) as error:  # the parser's errors
        raise DescriptionError(
            f"{field}: Drake's Parser could not read {arm.model!r}: {' '.join(str(error).split())}"
        ) from None
    finally:
        warnings.close()
    if warnings.problems:  # e.g. a negative mass, which the parser replaces by another
        raise DescriptionError(
            f"{field}: Drake's Parser warns of {arm.model!r}: {warnings.problems[0]}"
        )
    if len(instances) != 1:
        raise DescriptionError(f"{field}: must hold one model, got {len(instances)}")
    return instances[0]


class _ParserWarnings(logging.Handler):
    """Drake's warnings while parsing, kept (not printed): those of tags it ignores (e.g. a
    URDF's safety_controller) dropped, every other one a problem of the file (Drake replaces an
    unphysical inertia by another and only warns)."""

    IGNORED = ("is currently unsupported and will be ignored", "is ignored")

    def __init__(self):
        super().__init__(logging.WARNING)
        self.problems: list[str] = []
        self._logger = logging.getLogger("drake")
        self._propagate = self._logger.propagate
        self._logger.addHandler(self)
        self._logger.propagate = False

    def emit(self, record) -> None:
        text = " ".join(record.getMessage().split())
        if not any(phrase in text for phrase in self.IGNORED):
            self.problems.append(text)

    def close(self) -> None:
        self._logger.removeHandler(self)
        self._logger.propagate = self._propagate
        super().close()


def illustration_only(path: pathlib.Path) -> tuple[str, str]:
    """(the model file's text without its collision elements, 'urdf' or 'sdf'), relative mesh
    paths made absolute (the text is parsed without the file's folder)."""
    tree = ET.parse(path)
    for parent in list(tree.iter()):
        for child in list(parent):
            if child.tag == "collision":
                parent.remove(child)
    for element in tree.iter():
        for key in ("filename",) if element.tag == "mesh" else ():
            element.set(key, _absolute(element.get(key, ""), path.parent))
        if element.tag == "uri" and element.text:
            element.text = _absolute(element.text.strip(), path.parent)
    kind = "sdf" if path.suffix.lower() == ".sdf" else "urdf"
    return ET.tostring(tree.getroot(), encoding="unicode"), kind


def mimics(path: pathlib.Path) -> list[tuple[str, str]]:
    """(joint, the joint it mimics) of every URDF mimic tag in the model file."""
    if path.suffix.lower() != ".urdf":
        return []
    pairs = []
    for joint in ET.parse(path).getroot().iter("joint"):
        for mimic in joint.iter("mimic"):
            pairs.append((joint.get("name", ""), mimic.get("joint", "")))
    return pairs


def _absolute(uri: str, folder: pathlib.Path) -> str:
    if not uri or "://" in uri or pathlib.Path(uri).is_absolute():
        return uri
    return str((folder / uri).resolve())


# ---------------------------------------------------------------- the chains


def _place_and_hold(plant, d, instance, indices, mimicked=()):
    """{arm index: ArmModel} of the arms of one parsed model."""
    first = d.arms[indices[0]]
    field = f"arms[{indices[0]}].model"
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(instance)]
    world = plant.world_body().index()
    X_W_root = transform(first.base)
    for joint in [j for j in joints if j.parent_body().index() == world]:
        if joint.type_name() != "weld":
            raise DescriptionError(
                f"{field}: joint {joint.name()!r} joins the model to its world link with a "
                f"{joint.type_name()} joint; allowed there: a fixed joint (the base pose "
                "places the world link)"
            )
        # the model's world link is where the base pose puts it
        X_FM = joint.X_FM()
        X_WF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
        X_CM = joint.frame_on_child().GetFixedPoseInBodyFrame()
        X_W_root = X_W_root @ X_WF @ X_FM @ X_CM.inverse()
        plant.RemoveJoint(joint)
        joints.remove(joint)
    parent_of = {j.child_body().index(): j for j in joints}
    bodies = [plant.get_body(b) for b in plant.GetBodyIndices(instance)]
    roots = [b for b in bodies if b.index() not in parent_of]
    if len(roots) != 1:
        raise DescriptionError(
            f"{field}: the model must be one tree of links from one root link, got the roots "
            f"{[b.name() for b in roots]}"
        )
    _check_finite(plant, field, joints, bodies)

    def path_of(body) -> list:
        joints_on = []
        while body.index() in parent_of:
            joint = parent_of[body.index()]
            joints_on.append(joint)
            body = joint.parent_body()
        return joints_on[::-1]

    held = {}
    for index in indices:
        for j, h in enumerate(d.arms[index].hold):
            if h.joint in held:
                raise DescriptionError(
                    f"arms[{index}].hold[{j}].joint: {h.joint!r} is held twice (arms sharing "
                    "a model share its held joints)"
                )
            held[h.joint] = (f"arms[{index}].hold[{j}]", h.position)
    chains, grasp_frames = {}, {}
    for index in indices:
        arm = d.arms[index]
        frame = _grasp_parent(plant, instance, arm, index)
        tip = frame.body() if frame is not None else _deepest(bodies, path_of)
        chain = [j for j in path_of(tip) if j.type_name() != "weld" and j.name() not in held]
        for joint in chain:
            if joint.type_name() != CHAIN_JOINT:
                raise DescriptionError(
                    f"arms[{index}]: joint {joint.name()!r} on the arm's chain is "
                    f"{joint.type_name()}; allowed on a chain: revolute (or continuous) "
                    "joints; hold it (hold: [{joint: NAME, position: ...}]) or grasp before it"
                )
        if not 1 <= len(chain) <= MAX_JOINTS:
            raise DescriptionError(
                f"arms[{index}]: must have 1 to {MAX_JOINTS} revolute joints from the root "
                f"link {roots[0].name()!r} to {tip.name()!r}, got {len(chain)}"
            )
        for other, other_chain in chains.items():
            shared = [j.name() for j in chain if j in other_chain]
            if shared:
                raise DescriptionError(
                    f"arms[{index}]: its chain shares the joints {shared} with arms[{other}]'s "
                    "(name a grasp frame on each arm's own branch)"
                )
        chains[index], grasp_frames[index] = chain, frame
    in_chains = {j.name() for chain in chains.values() for j in chain}
    # each arm's moving links, before the held joints are removed (their Python objects then
    # refer to nothing)
    links = {}
    for index, chain in chains.items():
        names = [j.name() for j in chain]
        links[index] = tuple(
            (body, max(names.index(j.name()) for j in path_of(body) if j.name() in names))
            for body in bodies
            if any(j.name() in names for j in path_of(body))
        )
    for follower, leader in mimicked:
        if {follower, leader} & in_chains:
            raise DescriptionError(
                f"{field}: joint {follower!r} mimics {leader!r} (a URDF mimic tag), which "
                "couples a joint of an arm's chain; allowed: mimic tags between held joints"
            )
    free = [j for j in joints if j.type_name() != "weld" and j.name() not in in_chains]
    for name, (where, _) in held.items():
        if name in in_chains or name not in {j.name() for j in joints}:
            names = ", ".join(j.name() for j in free) or "none"
            raise DescriptionError(
                f"{where}.joint: {name!r} is not a joint off the arms' chains; those are: {names}"
            )
    for joint in free:
        if joint.name() not in held:
            raise DescriptionError(
                f"arms[{indices[0]}].hold: joint {joint.name()!r} ({joint.type_name()}) is off "
                f"the arms' chains; hold it: hold: [{{joint: {joint.name()}, position: ...}}] "
                "(deg for revolute, m for prismatic)"
            )
        where, position = held[joint.name()]
        _hold(plant, joint, where, position)
    plant.WeldFrames(plant.world_frame(), roots[0].body_frame(), X_W_root)
    out = {}
    for index in indices:
        arm, chain = d.arms[index], chains[index]
        last = chain[-1].child_body()
        on = grasp_frames[index] if grasp_frames[index] is not None else last.body_frame()
        grasp = plant.AddFrame(FixedOffsetFrame(f"{arm.name}_grasp", on, transform(arm.grasp)))
        out[index] = ArmModel(instance, tuple(chain), last, grasp, links[index])
    return out


def _deepest(bodies, path_of):
    """The body with the most revolute joints between it and the root (the first such)."""
    return max(bodies, key=lambda b: sum(j.type_name() == CHAIN_JOINT for j in path_of(b)))


def _grasp_parent(plant, instance, arm: SpatialArm, index: int):
    """The frame the arm's grasp names, or None (the last link's)."""
    name = arm.grasp.frame
    if not name:
        return None
    if plant.HasFrameNamed(name, instance):
        return plant.GetFrameByName(name, instance)
    names = sorted(
        {plant.get_frame(f).name() for f in plant.GetFrameIndices(instance)} - {""},
    )
    raise DescriptionError(
        f"arms[{index}].grasp.frame: the model has no frame {name!r}; its frames: "
        f"{', '.join(names)}"
    )


def _hold(plant, joint, where: str, position: float) -> None:
    """Replaces `joint` by a weld at `position` (deg or m), within its limits."""
    if joint.type_name() not in HELD_JOINTS:
        raise DescriptionError(
            f"{where}.joint: {joint.name()!r} is a {joint.type_name()} joint; allowed: "
            f"{' or '.join(HELD_JOINTS)} joints can be held"
        )
    value = math.radians(position) if joint.type_name() == "revolute" else float(position)
    lower, upper = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
    if not lower - 1e-12 <= value <= upper + 1e-12:
        unit, scale = ("deg", math.degrees) if joint.type_name() == "revolute" else ("m", float)
        raise DescriptionError(
            f"{where}.position: {position:g} {unit} is outside joint {joint.name()!r}'s limits "
            f"[{scale(lower):g}, {scale(upper):g}] {unit}"
        )
    if joint.type_name() == "revolute":
        X_FM = RigidTransform(AngleAxis(value, joint.revolute_axis()), np.zeros(3))
    else:
        X_FM = RigidTransform(value * np.asarray(joint.translation_axis(), float))
    F, M = joint.frame_on_parent(), joint.frame_on_child()
    for actuator in [
        plant.get_joint_actuator(a)
        for a in plant.GetJointActuatorIndices()
        if plant.get_joint_actuator(a).joint().index() == joint.index()
    ]:
        plant.RemoveJointActuator(actuator)
    plant.RemoveJoint(joint)
    plant.WeldFrames(F, M, X_FM)


def _check_finite(plant, field, joints, bodies) -> None:
    """Every joint frame's pose, joint axis and body inertia finite."""
    for joint in joints:
        for frame in (joint.frame_on_parent(), joint.frame_on_child()):
            if not np.isfinite(frame.GetFixedPoseInBodyFrame().GetAsMatrix34()).all():
                raise DescriptionError(
                    f"{field}: joint {joint.name()!r}'s origin is not finite; a pose must be "
                    "finite numbers"
                )
    for body in bodies:
        M = body.default_spatial_inertia()
        values = np.concatenate(
            [
                [M.get_mass()],
                M.get_com(),
                M.CalcRotationalInertia().get_moments(),
                M.CalcRotationalInertia().get_products(),
            ]
        )
        if not np.isfinite(values).all():
            raise DescriptionError(
                f"{field}: link {body.name()!r}'s inertial values are not finite; they must be "
                "finite numbers"
            )
