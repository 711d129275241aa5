"""The description of a spatial cooperative system (a YAML file whose top key `kind` is
`spatial`): arms from URDF or SDF model files, each welded to the world at a base pose with a
grasp frame on its last link, the object they hold rigidly, the independent joints, gravity, and
the nominal model the controller believes (per-link factors on the models' inertial values).

    kind: spatial
    name: spatial-pair
    gravity: [0.0, 0.0, -9.81]          # m/s^2 (default)
    arms:
      - name: left
        model: ../models/arm6.urdf       # URDF or SDF (Drake's Parser), relative to this file
        base: {xyz: [-0.6, 0, 0], rpy_deg: [0, 0, 0]}   # the model's root link in the world
        grasp: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}  # the grasp frame on the last link
        start_deg: [0, 30, 60, 0, -20, 0]   # near the start: Newton's first guess, the branch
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

The model's joints must be revolute (or continuous) and form one serial chain from its root
link; fixed joints may weld extra links on. Angles are roll, pitch, yaw about the fixed x, y, z
axes (Drake's RollPitchYaw). Loaded with Drake's yaml_load_typed, then checked: every error is
one line naming the field, the value and what is allowed (a DescriptionError).
"""

# No `from __future__ import annotations`: Drake's yaml_load_typed reads the field types.
import dataclasses as dc
import functools
import pathlib

import yaml
from pydrake.common.yaml import yaml_load_typed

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
    grasp: PoseDescription = dc.field(default_factory=PoseDescription)
    start_deg: list[float] = dc.field(default_factory=list)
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
    # where the file is: model paths are relative to it (set by the loader)
    directory: str = ""

    def model_path(self, arm: SpatialArm) -> pathlib.Path:
        return (pathlib.Path(self.directory) / arm.model).resolve()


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


def check_spatial_description(d: SpatialDescription) -> None:
    """The fields that need no model file: sizes, ranges, names. The models themselves (their
    joints, the start pose's size, the independent joints) are checked when the team is built
    (mm_drake.spatial)."""
    if d.kind != KIND:
        raise DescriptionError(f"kind: must be {KIND!r}, got {d.kind!r}")
    if not d.name:
        raise DescriptionError("name: must be a non-empty name, got ''")
    check_vector("gravity", d.gravity, 3, -100, 100)
    check_arm_count(d.arms)
    names = [arm.name for arm in d.arms]
    for index, arm in enumerate(d.arms):
        field = f"arms[{index}]"
        check_arm_name(field, arm.name, names[:index])
        if pathlib.Path(arm.model).suffix.lower() not in (".urdf", ".sdf"):
            raise DescriptionError(
                f"{field}.model: must be a .urdf or .sdf file, got {arm.model!r}"
            )
        if not d.model_path(arm).is_file():
            raise DescriptionError(
                f"{field}.model: no such file {arm.model!r} (relative to {d.directory})"
            )
        _pose(f"{field}.base", arm.base)
        _pose(f"{field}.grasp", arm.grasp)
        check_vector(f"{field}.start_deg", arm.start_deg, len(arm.start_deg), -720, 720)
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
