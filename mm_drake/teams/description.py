"""The description of a planar cooperative system (a YAML file): the arms, the object they hold
rigidly, the independent joints, gravity, and the nominal model the controller believes.

    name: three-arms
    gravity: [0.0, 0.0]               # m/s^2 in the plane (default: none, a horizontal plane)
    arms:
      - name: left
        base: [0.0, 0.0]              # m
        base_angle_deg: 0.0
        start_deg: [100, -40, -60]    # a pose near the start: Newton's first guess, the branch
        links:                        # joint to joint; the last link's end is the tip
          - {length: 0.8, mass: 3.0, com: [0.4, 0.0], inertia: 0.16}
          - ...
      - ...
    object:                           # held rigidly; its mass rides on grasp 0's arm
      mass: 1.0
      com: [0.0, 0.0]                 # m, in the object's frame
      inertia: 0.1                    # kg m^2 about its centre of mass
      grasps:                         # where each arm's tip frame sits on the object
        - {arm: left, position: [-0.6, 0.0], angle_deg: 0.0}
        - ...
    independent: [left.0, left.1, left.2]   # ARM.JOINT (0-based); the rest are dependent
    nominal:                          # the controller's model, per arm: links (inertial values)
      arms:                           # or coefficients (the link-pair A, B, Gamma of planar.py)
        - links: [{mass: 2.5, com: [0.35, 0.0], inertia: 0.12}, ...]
        - coefficients: {A: [[...]], B: [[...]], Gamma: [[...]]}
      object: {mass: 0.8, com: [0.0, 0.0], inertia: 0.08}

Loaded with Drake's yaml_load_typed, then checked: every error is one line naming the field,
the value and what is allowed (DescriptionError, a ConfigError). The keys in REQUIRED must be
given; the others default as above (gravity, base_angle_deg, the object's mass, com and
inertia, a grasp's angle_deg, nominal, B and Gamma).
"""

# No `from __future__ import annotations`: Drake's yaml_load_typed reads the field types.
import dataclasses as dc
import functools
import math
import pathlib
import typing

import yaml
from pydrake.common.yaml import yaml_load_typed

from ..core import checks
from ..core.checks import ConfigError, check_number, read_yaml_file

TEAM_DIR = pathlib.Path(__file__).parents[1] / "teams"


class DescriptionError(ConfigError):
    """A description that cannot be used; the message names the field."""


@dc.dataclass
class LinkDescription:
    length: float = 1.0  # m, joint to the next joint (or the tip)
    mass: float = 1.0  # kg
    com: list[float] = dc.field(default_factory=lambda: [0.5, 0.0])  # m, in the link frame
    inertia: float = 0.1  # kg m^2 about the centre of mass


@dc.dataclass
class ArmDescription:
    name: str = ""
    base: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    base_angle_deg: float = 0.0
    start_deg: list[float] = dc.field(default_factory=list)
    links: list[LinkDescription] = dc.field(default_factory=list)


@dc.dataclass
class GraspDescription:
    arm: str = ""
    position: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])  # m, object frame
    angle_deg: float = 0.0


@dc.dataclass
class ObjectDescription:
    mass: float = 0.0
    com: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    inertia: float = 0.0
    grasps: list[GraspDescription] = dc.field(default_factory=list)


@dc.dataclass
class InertialDescription:
    """A link's inertial values in a nominal model (its length is the arm's)."""

    mass: float = 1.0
    com: list[float] = dc.field(default_factory=lambda: [0.5, 0.0])
    inertia: float = 0.1


@dc.dataclass
class CoefficientDescription:
    """An arm's link-pair coefficients (planar.py): A symmetric, B antisymmetric (both n x n,
    kg m^2), Gamma (n x 2, kg m). Empty B or Gamma: zero."""

    A: list[list[float]] = dc.field(default_factory=list)
    B: list[list[float]] = dc.field(default_factory=list)
    Gamma: list[list[float]] = dc.field(default_factory=list)


@dc.dataclass
class NominalArm:
    links: list[InertialDescription] = dc.field(default_factory=list)
    coefficients: CoefficientDescription = dc.field(default_factory=CoefficientDescription)


@dc.dataclass
class NominalObject:
    mass: float = 0.0
    com: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    inertia: float = 0.0


@dc.dataclass
class NominalDescription:
    """Empty: the controller knows the true values."""

    arms: list[NominalArm] = dc.field(default_factory=list)
    object: typing.Optional[NominalObject] = None


@dc.dataclass
class TeamDescription:
    name: str = ""
    gravity: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    arms: list[ArmDescription] = dc.field(default_factory=list)
    object: ObjectDescription = dc.field(default_factory=ObjectDescription)
    independent: list[str] = dc.field(default_factory=list)
    nominal: NominalDescription = dc.field(default_factory=NominalDescription)

    # ---- derived
    @property
    def joint_names(self) -> list[str]:
        return [f"{arm.name}.{j}" for arm in self.arms for j in range(len(arm.links))]

    @property
    def independent_indices(self) -> tuple:
        names = self.joint_names
        return tuple(names.index(name) for name in self.independent)

    @property
    def dependent_indices(self) -> tuple:
        independent = set(self.independent_indices)
        return tuple(j for j in range(len(self.joint_names)) if j not in independent)


# The keys a description must give; the others take the defaults above (no gravity, a base angle
# of 0, a massless object, a grasp at 0 deg, a nominal model equal to the true one, B and Gamma
# zero). A link's length, a mass or a pose is never guessed.
REQUIRED = {
    TeamDescription: ("arms", "object", "independent"),
    ArmDescription: ("name", "base", "start_deg", "links"),
    LinkDescription: ("length", "mass", "com", "inertia"),
    ObjectDescription: ("grasps",),
    GraspDescription: ("arm", "position"),
    InertialDescription: ("mass", "com", "inertia"),
    NominalObject: ("mass", "com", "inertia"),
    CoefficientDescription: ("A",),
}


def team_names() -> list[str]:
    return sorted(p.stem for p in TEAM_DIR.glob("*.yaml"))


def description_path(name_or_path: str) -> pathlib.Path:
    path = pathlib.Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.is_file():
        return path
    path = TEAM_DIR / f"{name_or_path}.yaml"
    if not path.exists():
        raise DescriptionError(
            f"system: unknown name {name_or_path!r}; shipped systems are "
            f"paper, {', '.join(team_names())}, or give a path to a "
            "description (YAML)"
        )
    return path


@functools.lru_cache(maxsize=32)
def _load(path: str, mtime: float) -> TeamDescription:
    data = read_yaml_file(path, "system", DescriptionError)
    if not isinstance(data, dict):
        raise DescriptionError(f"system: {path!r} must hold a mapping, got {type(data).__name__}")
    check_shape(TeamDescription, data, "")
    try:
        description = yaml_load_typed(schema=TeamDescription, data=yaml.safe_dump(data))
    except Exception as error:
        raise DescriptionError(f"system {path}: {' '.join(str(error).split())}") from None
    check_description(description, prefix="")
    return description


def load_description(name_or_path: str) -> TeamDescription:
    """A shipped description (mm_drake/teams/NAME.yaml) or a YAML file, checked."""
    return load_file(name_or_path, _load)


def load_file(name_or_path: str, load):
    """`load(resolved path, mtime)` of a shipped description or a file (the planar or the
    spatial loader, each cached per file version); its errors name the file."""
    path = description_path(name_or_path)
    try:
        mtime = path.stat().st_mtime
    except OSError as error:
        raise DescriptionError(f"system: cannot read {str(path)!r}: {error.strerror}") from None
    try:
        return load(str(path.resolve()), mtime)
    except DescriptionError as error:
        raise DescriptionError(f"system {path.name}: {error}") from None


# ---------------------------------------------------------------- checks


# fields a loader sets, never a file (mm_drake.teams.spatial_description: the file's folder)
SET_BY_LOADER = ("directory",)


def check_shape(schema, data, path: str) -> None:
    """Unknown keys, value types and the REQUIRED keys of a mapping loaded into `schema` (a
    description's dataclass, planar or spatial), with the dotted path (lists of sections
    indexed); DescriptionError naming the first that is wrong (checks.check_shape)."""
    checks.check_shape(schema, data, path, DESCRIPTION_SHAPE)


def check_value(kind, value, name) -> None:
    """One field's value against its type (checks.ShapeRules.check of descriptions)."""
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    if origin is typing.Union or str(origin) == "<class 'types.UnionType'>":
        if value is None:
            return
        kind = next(a for a in args if a is not type(None))
        origin, args = typing.get_origin(kind), typing.get_args(kind)
    if dc.is_dataclass(kind):
        check_shape(kind, value, name + ".")
    elif origin is list:
        if not isinstance(value, list):
            raise DescriptionError(f"{name}: must be a list, got {value!r}")
        for index, element in enumerate(value):
            check_value(args[0], element, f"{name}[{index}]")
    elif kind is float:
        ok = not isinstance(value, bool) and isinstance(value, (int, float, str))
        if isinstance(value, str):
            try:
                float(value)
            except ValueError:
                ok = False
        if not ok:
            raise DescriptionError(f"{name}: must be a number, got {value!r}")
    elif kind is str and not isinstance(value, str):
        raise DescriptionError(f"{name}: must be a string, got {value!r}")


DESCRIPTION_SHAPE = checks.ShapeRules(
    error=DescriptionError,
    what="",
    root="description",
    fields=typing.get_type_hints,
    allowed=lambda schema, path, hints: [h for h in hints if h not in SET_BY_LOADER],
    check=lambda rules, kind, value, name: check_value(kind, value, name),
    required=REQUIRED,
)


def check_vector(name, values, size, low=None, high=None, low_open=False):
    if len(values) != size:
        raise DescriptionError(f"{name}: must have {size} values, got {len(values)} ({values!r})")
    for index, value in enumerate(values):
        check_scalar(f"{name}[{index}]", value, low, high, low_open)


def check_scalar(name, value, low=None, high=None, low_open=False):
    try:
        check_number(name, value, low, high, low_open)
    except ConfigError as error:
        raise DescriptionError(str(error)) from None


def check_arm_count(arms, prefix: str = "") -> None:
    if len(arms) < 2:
        raise DescriptionError(
            f"{prefix}arms: a cooperative system needs at least 2 arms, got {len(arms)}"
        )


def check_arm_name(field: str, name: str, earlier) -> None:
    """An arm's name: not empty, without '.', none of the `earlier` arms' names."""
    if not name or "." in name or name in earlier:
        raise DescriptionError(f"{field}.name: must be a unique name without '.', got {name!r}")


def check_listed_once(independent, prefix: str = "") -> None:
    if len(set(independent)) != len(independent):
        raise DescriptionError(f"{prefix}independent: a joint is listed twice: {independent!r}")


def check_grasp_arms(grasps, names, prefix: str = "") -> None:
    """One grasp per arm, each naming an arm of `names` once (planar and spatial objects)."""
    if len(grasps) != len(names):
        raise DescriptionError(
            f"{prefix}object.grasps: one grasp per arm ({len(names)}), got {len(grasps)}"
        )
    held = [g.arm for g in grasps]
    for index, grasp in enumerate(grasps):
        if grasp.arm not in names or grasp.arm in held[:index]:
            raise DescriptionError(
                f"{prefix}object.grasps[{index}].arm: must name an arm ({', '.join(names)}) "
                f"once, got {grasp.arm!r}"
            )


def check_description(d: TeamDescription, prefix: str = "") -> None:
    """Sizes, ranges, names; the closure's structure (the dependent block square)."""
    check_vector(f"{prefix}gravity", d.gravity, 2, -100, 100)
    check_arm_count(d.arms, prefix)
    names = [arm.name for arm in d.arms]
    for index, arm in enumerate(d.arms):
        field = f"{prefix}arms[{index}]"
        check_arm_name(field, arm.name, names[:index])
        check_vector(f"{field}.base", arm.base, 2, -100, 100)
        check_scalar(f"{field}.base_angle_deg", arm.base_angle_deg, -360, 360)
        if not 1 <= len(arm.links) <= 12:
            raise DescriptionError(f"{field}.links: must list 1 to 12 links, got {len(arm.links)}")
        check_vector(f"{field}.start_deg", arm.start_deg, len(arm.links), -720, 720)
        for j, link in enumerate(arm.links):
            _check_link(f"{field}.links[{j}]", link, with_length=True)
    o = d.object
    check_scalar(f"{prefix}object.mass", o.mass, 0, 1e4)
    check_vector(f"{prefix}object.com", o.com, 2, -100, 100)
    check_scalar(f"{prefix}object.inertia", o.inertia, 0, 1e4)
    check_grasp_arms(o.grasps, names, prefix)
    for index, grasp in enumerate(o.grasps):
        field = f"{prefix}object.grasps[{index}]"
        check_vector(f"{field}.position", grasp.position, 2, -100, 100)
        check_scalar(f"{field}.angle_deg", grasp.angle_deg, -360, 360)
    joints = d.joint_names
    for index, name in enumerate(d.independent):
        if name not in joints:
            raise DescriptionError(
                f"{prefix}independent[{index}]: unknown joint {name!r}; "
                f"joints are {', '.join(joints)}"
            )
    check_listed_once(d.independent, prefix)
    m = 3 * (len(d.arms) - 1)
    if len(joints) - len(d.independent) != m or not d.independent:
        raise DescriptionError(
            f"{prefix}independent: the {m} closure constraints need {m} dependent joints (a "
            f"square dependent block of J), so {len(joints) - m} independent of the "
            f"{len(joints)} joints; got {len(d.independent)}"
        )
    nominal = d.nominal
    if nominal.arms and len(nominal.arms) != len(d.arms):
        raise DescriptionError(
            f"{prefix}nominal.arms: one entry per arm ({len(d.arms)}), got {len(nominal.arms)}"
        )
    for index, (arm, model) in enumerate(zip(d.arms, nominal.arms)):
        field = f"{prefix}nominal.arms[{index}]"
        n = len(arm.links)
        c = model.coefficients
        if bool(model.links) == bool(c.A):
            raise DescriptionError(
                f"{field}: give either links ({n} inertial values) or coefficients (A, B, Gamma)"
            )
        if model.links:
            if len(model.links) != n:
                raise DescriptionError(
                    f"{field}.links: must have {n} entries, got {len(model.links)}"
                )
            for j, link in enumerate(model.links):
                _check_link(f"{field}.links[{j}]", link, with_length=False)
        else:
            _check_coefficients(f"{field}.coefficients", c, n)
    if nominal.object is not None:
        check_scalar(f"{prefix}nominal.object.mass", nominal.object.mass, 0, 1e4)
        check_vector(f"{prefix}nominal.object.com", nominal.object.com, 2, -100, 100)
        check_scalar(f"{prefix}nominal.object.inertia", nominal.object.inertia, 0, 1e4)


def _check_link(field, link, with_length: bool) -> None:
    if with_length:
        check_scalar(f"{field}.length", link.length, 0, 100, low_open=True)
    check_scalar(f"{field}.mass", link.mass, 0, 1e4)
    check_vector(f"{field}.com", link.com, 2, -100, 100)
    check_scalar(f"{field}.inertia", link.inertia, 0, 1e4)


def _check_coefficients(field, c: CoefficientDescription, n: int) -> None:
    for name, rows, columns in (("A", c.A, n), ("B", c.B, n), ("Gamma", c.Gamma, 2)):
        if name != "A" and not rows:
            continue
        if len(rows) != n or any(len(row) != columns for row in rows):
            raise DescriptionError(f"{field}.{name}: must be {n} x {columns}, got {rows!r}")
        for i, row in enumerate(rows):
            for j, value in enumerate(row):
                check_scalar(f"{field}.{name}[{i}][{j}]", value, -1e4, 1e4)
    for i in range(n):
        for j in range(n):
            if not math.isclose(c.A[i][j], c.A[j][i], rel_tol=0, abs_tol=1e-12):
                raise DescriptionError(
                    f"{field}.A: must be symmetric, A[{i}][{j}] = "
                    f"{c.A[i][j]!r} but A[{j}][{i}] = {c.A[j][i]!r}"
                )
            if c.B and not math.isclose(c.B[i][j], -c.B[j][i], rel_tol=0, abs_tol=1e-12):
                raise DescriptionError(
                    f"{field}.B: must be antisymmetric, B[{i}][{j}] = "
                    f"{c.B[i][j]!r} but B[{j}][{i}] = {c.B[j][i]!r}"
                )
