"""The description of a spatial cooperative system (a YAML file whose top key `kind` is
`spatial`): arms from URDF or SDF model files, each welded to the world at a base pose with a
grasp frame on its last link, the object they hold rigidly, the independent joints, gravity, and
the nominal model the controller believes (per-link factors on the models' inertial values).

    kind: spatial
    name: spatial-pair
    gravity: [0.0, 0.0, -9.81]          # m/s^2 (default)
    arms:
      - name: left
        model: ../models/arm6.urdf       # URDF or SDF (Drake's Parser), relative to this file,
                                         # or package://NAME/path (see packages)
        base: {xyz: [-0.6, 0, 0], rpy_deg: [0, 0, 0]}   # the model's root link in the world
                                         # (or, if the model has a `world` link, that link)
        grasp: {frame: "", xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}  # the grasp frame: an
                                         # offset from the named frame of the model (a link or
                                         # a frame; its chain of joints is the arm's) or, with
                                         # no frame, from the last link of the longest chain
        start_deg: [0, 30, 60, 0, -20, 0]   # near the start: Newton's first guess, the branch
        shares: ""                       # an earlier arm's name: this arm is another chain of
                                         # that arm's copy of its model (no model, no base)
        hold: []                         # joints off the arm's chain held fixed:
                                         # {joint: NAME, position: deg (revolute) or m}
        nominal:                         # the controller's model of this arm: every link's mass
          mass_factor: 1.0               # and its rotational inertia about the centre of mass
          inertia_factor: 1.0            # times these factors (the centres of mass stay) ...
          links: []                      # ... or one {mass_factor, inertia_factor} per joint's
      - ...                              # child link (bodies welded to it take its factors)
    object:                              # a box held rigidly; its mass rides on grasp 0's arm
      name: box
      size: [0.3, 0.16, 0.16]            # m, along its x, y, z (drawn)
      mass: 2.0
      com: [0, 0, 0]                     # m, in the object frame
      inertia: []                        # Ixx Iyy Izz Ixy Ixz Iyz about the com (kg m^2);
                                         # empty: the solid box's
      grasps:                            # where each arm's grasp frame sits on the object
        - {arm: left, xyz: [-0.15, 0, 0], rpy_deg: [0, 90, 0]}
        - ...
      nominal: {mass_factor: 1.0, inertia_factor: 1.0}
    independent: [left.0, left.1, left.2, left.3, left.4, left.5]  # ARM.JOINT, 0-based
    packages: []                         # {name: NAME, path: FOLDER (relative to this file)}

Each arm is the serial chain of revolute (or continuous) joints from the model's root link to
its grasp frame; fixed joints weld extra links on (massless links included: a massless link
that moves alone is refused), and every other joint of the model (revolute or prismatic: a
gripper's fingers, a head) must be held in `hold`. An arm that `shares` an earlier arm's model
is a second chain of the same copy (e.g. Baxter's two arms on one torso, welded to the world).
A `world` link in a model is placed by the base pose. `package://NAME/...` URIs (the model and
its meshes) resolve through Drake's PackageMap: the description's `packages`, then
ROS_PACKAGE_PATH, then the installed example-robot-data (package `example-robot-data`). Only
illustration geometry is drawn (collision geometry is left out).

Angles are roll, pitch, yaw about the fixed x, y, z axes (Drake's RollPitchYaw). Loaded with
Drake's yaml_load_typed, then checked: every error is one line naming the field, the value
and what is allowed (a DescriptionError).
"""

# No `from __future__ import annotations`: Drake's yaml_load_typed reads the field types.
import dataclasses as dc
import functools
import importlib.metadata
import pathlib

import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.parsing import PackageMap

from .description import (
    DescriptionError,
    check_arm_count,
    check_arm_name,
    check_grasp_arms,
    check_listed_once,
    check_scalar,
    check_shape,
    check_vector,
    description_path,
    load_file,
)

KIND = "spatial"
MAX_JOINTS = 12  # per arm


@dc.dataclass
class PoseDescription:
    xyz: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])  # m
    rpy_deg: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])  # deg


@dc.dataclass
class GraspDescription:
    frame: str = ""  # a frame of the model (a link's name or a frame's); empty: the last link
    xyz: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])  # m
    rpy_deg: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])  # deg


@dc.dataclass
class HeldJoint:
    joint: str = ""  # a joint of the model off every arm's chain
    position: float = 0.0  # deg (revolute) or m (prismatic)


@dc.dataclass
class PackageDescription:
    name: str = ""  # as in package://NAME/...
    path: str = ""  # its folder, relative to the description


@dc.dataclass
class InertialFactors:
    mass_factor: float = 1.0
    inertia_factor: float = 1.0


@dc.dataclass
class NominalFactors:
    """An arm's nominal model: factors on every link, or per link (`links`)."""

    mass_factor: float = 1.0
    inertia_factor: float = 1.0
    links: list[InertialFactors] = dc.field(default_factory=list)


@dc.dataclass
class SpatialArm:
    name: str = ""
    model: str = ""
    base: PoseDescription = dc.field(default_factory=PoseDescription)
    grasp: GraspDescription = dc.field(default_factory=GraspDescription)
    start_deg: list[float] = dc.field(default_factory=list)
    shares: str = ""  # an earlier arm whose copy of its model holds this arm's chain too
    hold: list[HeldJoint] = dc.field(default_factory=list)
    nominal: NominalFactors = dc.field(default_factory=NominalFactors)


@dc.dataclass
class SpatialGrasp:
    arm: str = ""
    xyz: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_deg: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dc.dataclass
class SpatialObject:
    name: str = "box"
    size: list[float] = dc.field(default_factory=lambda: [0.3, 0.15, 0.15])
    mass: float = 1.0
    com: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    inertia: list[float] = dc.field(default_factory=list)
    grasps: list[SpatialGrasp] = dc.field(default_factory=list)
    nominal: InertialFactors = dc.field(default_factory=InertialFactors)


@dc.dataclass
class SpatialDescription:
    kind: str = KIND
    name: str = ""
    gravity: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, -9.81])
    arms: list[SpatialArm] = dc.field(default_factory=list)
    object: SpatialObject = dc.field(default_factory=SpatialObject)
    independent: list[str] = dc.field(default_factory=list)
    packages: list[PackageDescription] = dc.field(default_factory=list)
    # where the file is: model paths are relative to it (set by the loader)
    directory: str = ""

    def model_path(self, arm: SpatialArm) -> pathlib.Path:
        """The arm's model file: a path relative to the description, or a package:// URL."""
        if arm.shares:
            return self.model_path(next(a for a in self.arms if a.name == arm.shares))
        if arm.model.startswith(PACKAGE_SCHEME):
            return pathlib.Path(self.package_map().ResolveUrl(arm.model))
        return (pathlib.Path(self.directory) / arm.model).resolve()

    def package_map(self) -> PackageMap:
        """Drake's PackageMap for package:// URIs: the description's `packages`, then
        ROS_PACKAGE_PATH, then the installed example-robot-data."""
        packages = PackageMap()
        for package in self.packages:
            packages.Add(package.name, str((pathlib.Path(self.directory) / package.path).resolve()))
        packages.PopulateFromRosPackagePath()
        installed = example_robot_data()
        if installed is not None and not packages.Contains(EXAMPLE_ROBOT_DATA):
            packages.Add(EXAMPLE_ROBOT_DATA, str(installed))
        return packages


PACKAGE_SCHEME = "package://"
EXAMPLE_ROBOT_DATA = "example-robot-data"


@functools.lru_cache(maxsize=1)
def example_robot_data() -> pathlib.Path | None:
    """The installed example-robot-data's folder (the PyPI wheel's share/example-robot-data),
    or None."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    folder = pathlib.Path(dist.locate_file("cmeel.prefix/share/example-robot-data"))
    return folder if folder.is_dir() else None


def is_spatial(name_or_path: str) -> bool:
    """Whether the description (a shipped name or a path) is spatial: a mapping whose `kind`
    is `spatial`. Unknown names and unreadable files are left to the planar loader's errors."""
    try:
        path = description_path(name_or_path)
        return _is_spatial(str(path.resolve()), path.stat().st_mtime)
    except (DescriptionError, OSError):
        return False


@functools.lru_cache(maxsize=32)
def _is_spatial(path: str, mtime: float) -> bool:
    try:
        data = yaml.safe_load(pathlib.Path(path).read_text())
    except (yaml.YAMLError, OSError, UnicodeDecodeError):
        return False
    return isinstance(data, dict) and data.get("kind") == KIND


def load_spatial_description(name_or_path: str) -> SpatialDescription:
    """A spatial description (a shipped name or a path), checked; DescriptionError otherwise."""
    return load_file(name_or_path, _load)


@functools.lru_cache(maxsize=16)
def _load(path: str, mtime: float) -> SpatialDescription:
    try:
        data = yaml.safe_load(pathlib.Path(path).read_text())
    except yaml.YAMLError as error:
        raise DescriptionError(f"is not valid YAML: {' '.join(str(error).split())}") from None
    if not isinstance(data, dict):
        raise DescriptionError(f"must hold a mapping, got {type(data).__name__}")
    if "directory" in data:  # set by the loader: model paths are relative to the file
        raise DescriptionError(
            "directory: unknown field; model paths are relative to the description's own folder"
        )
    check_shape(SpatialDescription, data, "")
    try:
        d = yaml_load_typed(schema=SpatialDescription, data=yaml.safe_dump(data))
    except RuntimeError as error:  # Drake's loader: what the shape check lets through
        raise DescriptionError(f"{' '.join(str(error).split())}") from None
    d.directory = str(pathlib.Path(path).parent)
    check_spatial_description(d)
    return d


# ---------------------------------------------------------------- checks


def _pose(field: str, pose: PoseDescription) -> None:
    check_vector(f"{field}.xyz", pose.xyz, 3, -100, 100)
    check_vector(f"{field}.rpy_deg", pose.rpy_deg, 3, -360, 360)


def _factors(field: str, factors) -> None:
    check_scalar(f"{field}.mass_factor", factors.mass_factor, 0, 100, low_open=True)
    check_scalar(f"{field}.inertia_factor", factors.inertia_factor, 0, 100, low_open=True)


def _check_packages(d: SpatialDescription) -> None:
    for index, package in enumerate(d.packages):
        field = f"packages[{index}]"
        if not package.name or "/" in package.name:
            raise DescriptionError(
                f"{field}.name: must be a package name (as in package://NAME/...), "
                f"got {package.name!r}"
            )
        folder = pathlib.Path(d.directory) / package.path
        if not package.path or not folder.is_dir():
            raise DescriptionError(
                f"{field}.path: must be a folder (relative to {d.directory}), got {package.path!r}"
            )
        if package.name in [p.name for p in d.packages[:index]]:
            raise DescriptionError(f"{field}.name: {package.name!r} is listed twice")


def _check_shares(d: SpatialDescription, index: int) -> None:
    arm, field = d.arms[index], f"arms[{index}]"
    earlier = [a.name for a in d.arms[:index] if not a.shares]
    if arm.shares not in earlier:
        raise DescriptionError(
            f"{field}.shares: must name an earlier arm with its own model "
            f"({', '.join(earlier) or 'none'}), got {arm.shares!r}"
        )
    if arm.model or arm.base != PoseDescription():
        raise DescriptionError(
            f"{field}: an arm that shares {arm.shares!r}'s model takes its model and base "
            "from it: leave out model and base"
        )


def _check_model_file(d: SpatialDescription, arm: SpatialArm, field: str) -> None:
    if arm.model.startswith(PACKAGE_SCHEME):
        name = arm.model[len(PACKAGE_SCHEME) :].split("/", 1)[0]
        packages = d.package_map()
        if not packages.Contains(name):
            known = ", ".join(sorted(packages.GetPackageNames()))
            raise DescriptionError(
                f"{field}.model: unknown package {name!r} in {arm.model!r}; known: {known} "
                "(add it to packages:, or to ROS_PACKAGE_PATH)"
            )
        try:
            path = d.model_path(arm)
        except RuntimeError as error:
            raise DescriptionError(f"{field}.model: {' '.join(str(error).split())}") from None
        if not path.is_file():
            raise DescriptionError(f"{field}.model: no such file {arm.model!r} ({path})")
    elif not d.model_path(arm).is_file():
        raise DescriptionError(
            f"{field}.model: no such file {arm.model!r} (relative to {d.directory})"
        )


def check_spatial_description(d: SpatialDescription) -> None:
    """The fields that need no model file: sizes, ranges, names. The models themselves (their
    joints, the start pose's size, the independent joints) are checked when the team is built
    (mm_drake.teams.spatial)."""
    if d.kind != KIND:
        raise DescriptionError(f"kind: must be {KIND!r}, got {d.kind!r}")
    if not d.name:
        raise DescriptionError("name: must be a non-empty name, got ''")
    check_vector("gravity", d.gravity, 3, -100, 100)
    _check_packages(d)
    check_arm_count(d.arms)
    names = [arm.name for arm in d.arms]
    for index, arm in enumerate(d.arms):
        field = f"arms[{index}]"
        check_arm_name(field, arm.name, names[:index])
        if arm.shares:
            _check_shares(d, index)
        elif pathlib.Path(arm.model).suffix.lower() not in (".urdf", ".sdf"):
            raise DescriptionError(
                f"{field}.model: must be a .urdf or .sdf file, got {arm.model!r}"
            )
        else:
            _check_model_file(d, arm, field)
        _pose(f"{field}.base", arm.base)
        _pose(f"{field}.grasp", arm.grasp)
        check_vector(f"{field}.start_deg", arm.start_deg, len(arm.start_deg), -720, 720)
        for j, held in enumerate(arm.hold):
            if not held.joint:
                raise DescriptionError(f"{field}.hold[{j}].joint: must name a joint, got ''")
            check_scalar(f"{field}.hold[{j}].position", held.position, -720, 720)
        _factors(f"{field}.nominal", arm.nominal)
        for j, link in enumerate(arm.nominal.links):
            _factors(f"{field}.nominal.links[{j}]", link)
    o = d.object
    if not o.name:
        raise DescriptionError("object.name: must be a non-empty name, got ''")
    check_vector("object.size", o.size, 3, 0, 100, low_open=True)
    check_scalar("object.mass", o.mass, 0, 1e4, low_open=True)
    check_vector("object.com", o.com, 3, -100, 100)
    if o.inertia:
        check_vector("object.inertia", o.inertia, 6, -1e4, 1e4)
    _factors("object.nominal", o.nominal)
    check_grasp_arms(o.grasps, names)
    for index, grasp in enumerate(o.grasps):
        _pose(f"object.grasps[{index}]", grasp)
    check_listed_once(d.independent)
