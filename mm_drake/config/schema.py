"""The experiment's configuration: dataclasses loaded from YAML with Drake's `yaml_load_typed`,
named configs shipped in mm_drake/configs/, `key.path=value` overrides.

A config is built in layers, each loaded by `yaml_load_typed` onto the one before (its
`defaults`): the dataclass defaults (`Config()`, which are the paper's literal settings, the
named config `paper`), the file's base and its bases in turn (`base: NAME_OR_PATH`, a named
config or a YAML file relative to the file naming it), the file, then every `--set
key.path=value`. A file without `base:` starts from the defaults, i.e. from `paper`: the CLI,
`load_config` and `Config()` agree. Each layer's keys and value types are checked first, so
that a mistake is one line naming the field, the value and what is allowed. `yaml_load_typed`
assigns fields after constructing the defaults (a `__post_init__` sees only the defaults), so
every config is validated after loading (`Config.validate`): the ranges and sizes are declared
next to each field (`setting(...)`), the checks that involve several fields are in
`check_consistency`. `validate` returns the validated config, frozen: it is checked once, at
the entry point (load_config, or build_diagram, TrialRunner and run_experiment for a Config
made in Python), and what flows down is not checked again (an equal config validated before in
the process returns at once). Loading checks the fields; what needs the team's geometry (the
task's poses solved from the object's, the desired path's 201 poses in reach, a task family's
draws, the loop's model files) is one named step after it, `mm_drake.config.resolve.resolve`,
which the diagram, `mm-drake run --check` and the bench call.

The simulator's settings are Drake's own `SimulatorConfig` (`simulation.simulator`);
`simulation.step` and `simulation.integration_scheme` are accepted as aliases of its
`max_step_size` and `integration_scheme`.

The sections are in mm_drake.config.sections, the checks of `validate` (and the pose that
`resolve` solves) in mm_drake.config.validation; every name stays importable from here.
"""

# No `from __future__ import annotations`: Drake's yaml_load_typed reads the field types.
import copy
import dataclasses as dc
import functools
import pathlib
import typing

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.systems.analysis import SimulatorConfig

from ..core.checks import (
    ConfigError,
    ShapeRules,
    check_shape,
    read_yaml,
    read_yaml_file,
)
from ..core.factories import FROM_PYTHON, factory_file
from . import validation
from .sections import (  # noqa: F401  the sections, importable from here as before
    REMOVED_SIMULATOR_FIELDS,
    SIMULATION_ALIASES,
    BaselineConfig,
    EstimatorConfig,
    ForceSensorConfig,
    GainConfig,
    LoopConfig,
    NetworkConfig,
    ParameterConfig,
    ScenarioConfig,
    Section,
    SimulationConfig,
    TasksConfig,
    TrajectoryConfig,
    default_simulator,
    estimated,
    setting,
)

CONFIG_DIR = pathlib.Path(__file__).parents[1] / "configs"


@dc.dataclass
class Config(Section):
    system: str = setting(
        "paper",
        doc="the cooperative system: paper (the pair of section 6 in "
        "Appendix G's closed form), a shipped description "
        "(mm_drake/teams/: paper-generic, three-arms) or a path "
        "to one",
    )
    controller_model: str = setting(
        "nominal",
        choices=("nominal", "exact"),
        doc="the controller's model: nominal (Table I 'Estimated', a "
        "description's nominal) or exact (the plant's own "
        "values)",
    )
    plant_parameters: ParameterConfig = dc.field(default_factory=ParameterConfig)
    controller_parameters: ParameterConfig = dc.field(default_factory=estimated)
    gains: GainConfig = dc.field(default_factory=GainConfig)
    trajectory: TrajectoryConfig = dc.field(default_factory=TrajectoryConfig)
    estimator: EstimatorConfig = dc.field(default_factory=EstimatorConfig)
    force_sensor: ForceSensorConfig = dc.field(default_factory=ForceSensorConfig)
    network: NetworkConfig = dc.field(default_factory=NetworkConfig)
    baseline: BaselineConfig = dc.field(default_factory=BaselineConfig)
    scenario: ScenarioConfig = dc.field(default_factory=ScenarioConfig)
    tasks: TasksConfig = dc.field(default_factory=TasksConfig)
    loop: LoopConfig = dc.field(default_factory=LoopConfig)
    simulation: SimulationConfig = dc.field(default_factory=SimulationConfig)
    trials: int = setting(250, low=1, high=100000, doc="number of trials")
    keep_logs: list[int] = setting(
        [1, 5, 6, 10, 11], low=1, doc="trials whose full logs are kept (and the last)"
    )

    def validate(self) -> "Config":
        """The validated config: every field checked against its `setting(...)` and the checks
        of several fields (`check_consistency`), lists of zeros (none, their default) sized
        to the system, frozen. ConfigError names what is wrong. `self` is not changed: the
        validated config is `self` (frozen) unless a list was sized, then a new one. The
        checks run once for a config: one validated before in this process (this one, or an
        equal one of the same system, e.g. read back from a results directory) returns at
        once. What needs the team's geometry (the task's poses from the object's, the path in
        reach, the task family's draws, the loop's model files) is the next step,
        mm_drake.config.resolve.resolve."""
        if not 1 <= len(self.network.hidden_sizes) <= 4:
            raise ConfigError(
                f"network.hidden_sizes: must list 1 to 4 layer sizes, got "
                f"{self.network.hidden_sizes!r}"
            )
        team = self.team()
        sizes = team.sizes
        sizes = {
            "joints": sizes.joints,
            "constraints": sizes.constraints,
            "independent": sizes.independent,
            "layers": len(self.network.hidden_sizes) + 1,
        }
        validated = validation.sized(self, sizes)
        key = (id(team), validation.snapshot(validated))
        if validation.VALIDATED.get(key) is not team:
            validation.check_fields(validated, "", sizes)
            validation.check_consistency(validated, team)
            validation.remember(validation.VALIDATED, key, team)
        validated._freeze()
        return validated

    @property
    def validated(self) -> bool:
        """Whether this is a validated config (Config.validate's result, frozen)."""
        return bool(self.__dict__.get("_frozen"))

    def compensator_kind(self) -> str:
        """What sits in the compensator's place: network, ilc, adaptive, custom or none."""
        return "network" if self.network.enabled else self.baseline.kind

    def team(self):
        """The cooperative system (mm_drake.teams.planar.load_team(system))."""
        if not isinstance(self.system, str) or not self.system:
            raise ConfigError(f"system: must name a system or a description, got {self.system!r}")
        from ..teams.planar import load_team

        return load_team(self.system)

    def to_yaml(self) -> str:
        return yaml_dump_typed(self)


# ---------------------------------------------------------------- loading


def named_configs() -> list[str]:
    return sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))


def config_path(name_or_path: str, relative_to: pathlib.Path | None = None) -> pathlib.Path:
    """The file of a named config or a path to a YAML file (a relative path is taken relative
    to `relative_to`, the folder of the file naming it as its base, when given)."""
    path = pathlib.Path(name_or_path)
    if relative_to is not None and not path.is_absolute():
        near = relative_to / path
        if path.suffix in (".yaml", ".yml") or near.is_file():
            return near
    elif path.suffix in (".yaml", ".yml") or path.is_file():
        return path
    path = CONFIG_DIR / f"{name_or_path}.yaml"
    if not path.exists():
        raise ConfigError(
            f"config: unknown name {name_or_path!r}; named configs are "
            f"{', '.join(named_configs())}, or give a path to a YAML file"
        )
    return path


# How many `base:` links a config may follow (a longer chain is surely a cycle of names).
MAX_BASES = 16


def config_layers(name_or_path: str) -> list[tuple[pathlib.Path, dict]]:
    """The files a config is built from, the deepest base first, each as (path, its fields
    without `base`). Raises ConfigError (unreadable, not YAML, a base cycle)."""
    layers, seen = [], []
    name, relative_to = name_or_path, None
    while True:
        path = config_path(name, relative_to)
        where = str(path)
        if path.resolve() in seen:
            chain = " -> ".join([*(str(p) for p in seen), where])
            raise ConfigError(f"config: base: the bases form a cycle: {chain}")
        seen.append(path.resolve())
        data = read_yaml_file(path, "config")
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise ConfigError(
                f"config: {where!r} must hold a mapping of fields, got {type(data).__name__}"
            )
        base = data.pop("base", None)
        data.pop("provenance", None)  # a results directory's config.yaml: what it was made from
        layers.append((path, data))
        if base is None:
            return layers[::-1]
        if not isinstance(base, str) or not base.strip():
            raise ConfigError(
                f"{where}: base: must name a config ({', '.join(named_configs())}) "
                f"or a YAML file, got {base!r}"
            )
        if len(layers) > MAX_BASES:
            raise ConfigError(f"config: base: more than {MAX_BASES} bases from {name_or_path!r}")
        name, relative_to = base.strip(), path.parent


def config_origin(name_or_path: str) -> str:
    """Where a config starts, for the first line of a run: e.g. 'mine.yaml <- working <-
    defaults (= paper, the paper's literal settings)'."""
    names = []
    for path, _ in reversed(config_layers(name_or_path)):
        names.append(path.stem if path.parent == CONFIG_DIR else str(path))
    if names[-1] != "paper":
        names.append("defaults (= paper, the paper's literal settings)")
    return " <- ".join(names)


def load_config(
    name_or_path: str = "paper",
    overrides: typing.Sequence[str] = (),
    sized_overrides: typing.Callable | None = None,
) -> Config:
    """A named config (see `named_configs()`) or a YAML file, then `key.path=value` overrides,
    each a layer on the one before, validated (Config.validate; resolve it for its team with
    mm_drake.config.resolve.resolve). A file
    may name the config it builds on with `base: NAME_OR_PATH` (a named config, or a YAML file
    relative to it); without one it starts from the defaults, `Config()`, which are `paper`.
    `sized_overrides(sizes)`: more overrides, for the system's sizes (those of the config
    with `overrides`), applied before `overrides` (a named scenario's:
    mm_drake.config.scenarios.scenario_overrides). Raises ConfigError."""
    layers = config_layers(name_or_path)
    files = Config()
    for index, (path, data) in enumerate(layers):
        what = "" if index == len(layers) - 1 else f"base {str(path)!r}: "
        data = _with_system_near(_with_factory_near(data, path.parent), path.parent)
        files = apply_layer(files, data, what)
    config = _overridden(files, overrides)
    if sized_overrides is not None:
        config = _overridden(files, [*sized_overrides(config.team().sizes), *overrides])
    config = config.validate()
    if config.baseline.kind == "custom" and not config.baseline.factory.startswith(FROM_PYTHON):
        factory_file(config.baseline.factory)  # it exists (nothing is imported)
    return config


def _overridden(config: Config, overrides: typing.Sequence[str]) -> Config:
    """`config` with each `key.path=value` applied in turn. Each override's keys and types are
    checked on its own, then they are loaded together, in one yaml_load_typed: the same config
    as one by one (a later value of a field replaces an earlier one, a mapping keeps what a
    later override does not name), 40 times faster for a bench run's 40 overrides. One by one
    where a field and a mapping in its place meet, or the simulator's aliases."""
    layers = []
    for item in overrides:
        layer = override_layer(item)
        if "base" in layer:
            raise ConfigError(
                f"--set {item}: base is named in a config file (base: "
                "NAME_OR_PATH) or by --config; --set changes fields"
            )
        layer = _with_factory_near(layer, pathlib.Path.cwd())
        _check_shape(Config, _resolve_aliases(copy.deepcopy(layer), ""), "", "")
        layers.append(layer)
    merged = _merged(layers)
    if merged is not None:
        return apply_layer(config, merged) if merged else config
    for layer in layers:
        config = apply_layer(config, layer)
    return config


def _merged(layers: list[dict]) -> dict | None:
    """The layers as one mapping, later values replacing earlier ones; None where a mapping
    and a value meet at one key, or the simulation section names an alias beside the
    simulator's own fields (its check of the two against each other reads one layer at a
    time)."""
    merged: dict = {}

    def merge(into: dict, layer: dict) -> bool:
        for key, value in layer.items():
            if key in into and (isinstance(into[key], dict) or isinstance(value, dict)):
                if not (isinstance(into[key], dict) and isinstance(value, dict)):
                    return False
                if not merge(into[key], value):
                    return False
            else:
                into[key] = copy.deepcopy(value)
        return True

    for layer in layers:
        if not merge(merged, layer):
            return None
    simulation = merged.get("simulation")
    if isinstance(simulation, dict) and "simulator" in simulation:
        if any(alias in simulation for alias in SIMULATION_ALIASES):
            return None
    return merged


def _with_system_near(data: dict, folder: pathlib.Path) -> dict:
    """`system: a/description.yaml` (a relative path, not a shipped name) made absolute,
    relative to `folder` (the config file's, as its `base:`), so that it is found from any
    working directory."""
    system = data.get("system") if isinstance(data, dict) else None
    if not isinstance(system, str) or pathlib.Path(system).suffix not in (".yaml", ".yml"):
        return data
    if pathlib.Path(system).is_absolute():
        return data
    return {**data, "system": str((folder / system).resolve())}


def _with_factory_near(data: dict, folder: pathlib.Path) -> dict:
    """`baseline.factory: file.py:callable` with a relative file made absolute, relative to
    `folder` (the config file's, or the working directory for --set), so that the resolved
    config finds it from anywhere (a sweep's workers, a results directory)."""
    baseline = data.get("baseline") if isinstance(data, dict) else None
    factory = baseline.get("factory") if isinstance(baseline, dict) else None
    if not isinstance(factory, str):
        return data
    file, sep, attribute = factory.rpartition(":")
    if sep and file.endswith(".py") and not pathlib.Path(file).is_absolute():
        data = copy.deepcopy(data)
        data["baseline"]["factory"] = f"{(folder / file).resolve()}:{attribute}"
    return data


def as_config(config) -> Config:
    """A Config as given, or the named config / YAML file a string (or path) names."""
    if isinstance(config, Config):
        return config
    if isinstance(config, (str, pathlib.PurePath)):
        return load_config(str(config))
    raise ConfigError(
        f"config: must be a Config (mm_drake.config.schema.load_config) or the name of "
        f"one, got {type(config).__name__}"
    )


def config_from_yaml(text: str, what: str = "config") -> Config:
    """A config from a whole YAML text (e.g. a results directory's config.yaml), validated."""
    data = read_yaml(text, what)
    if not isinstance(data, dict):
        raise ConfigError(f"{what}: must hold a mapping of fields, got {type(data).__name__}")
    return apply_layer(Config(), data).validate()


def override_layer(item: str) -> dict:
    """`key.path=value` as the nested mapping {key: {path: value}}."""
    key, sep, text = item.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set: expected key.path=value, got {item!r}")
    value = read_yaml(text, f"--set {key}: the value {text!r}")
    layer = node = {}
    parts = key.strip().split(".")
    for part in parts[:-1]:
        node[part] = node = {}
    node[parts[-1]] = value
    return layer


def apply_layer(config: Config, data: dict, what: str = "") -> Config:
    """`config` with the fields of `data` loaded onto it by yaml_load_typed (a new Config)."""
    data = _resolve_aliases(copy.deepcopy(data), what)
    _check_shape(Config, data, "", what)
    try:
        return yaml_load_typed(schema=Config, data=yaml.safe_dump(data), defaults=config)
    except Exception as error:  # the shape check above should leave nothing for the loader
        raise ConfigError(f"{what}config: {' '.join(str(error).split())}") from None


def _resolve_aliases(data: dict, what: str) -> dict:
    simulation = data.get("simulation") if isinstance(data, dict) else None
    if not isinstance(simulation, dict):
        return data
    _drop_removed_fields(simulation.get("simulator"), what)
    for alias, field in SIMULATION_ALIASES.items():
        if alias in simulation:
            value = simulation.pop(alias)
            simulator = simulation.setdefault("simulator", {})
            if not isinstance(simulator, dict):
                raise ConfigError(
                    f"{what}simulation.simulator: must be a mapping, got {simulator!r}"
                )
            if field in simulator and simulator[field] != value:
                raise ConfigError(
                    f"{what}simulation.{alias}: {value!r} contradicts "
                    f"simulation.simulator.{field}: {simulator[field]!r}"
                )
            simulator[field] = value
    return data


def _drop_removed_fields(simulator, what: str) -> None:
    """REMOVED_SIMULATOR_FIELDS that this drake lacks, at their one value, taken out of
    `simulation.simulator` (any other value is refused)."""
    if not isinstance(simulator, dict):
        return
    present = field_types(SimulatorConfig)
    for name, value in REMOVED_SIMULATOR_FIELDS.items():
        if name in simulator and name not in present:
            given = simulator.pop(name)
            if type(given) is not type(value) or given != value:
                raise ConfigError(
                    f"{what}simulation.simulator.{name}: this drake ({_drake_version()}) "
                    f"has no such setting and always behaves as {name}: "
                    f"{yaml.safe_dump(value).split()[0]}; allowed: that value, got {given!r}"
                )


def _drake_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"drake {version('drake')}"
    except PackageNotFoundError:
        return "a drake without package metadata"


def _check_shape(schema, data, path: str, what: str) -> None:
    """Unknown keys and wrong types, named with the full dotted path (checks.check_shape)."""
    check_shape(schema, data, path, _config_shape(what))


def _config_shape(what: str) -> ShapeRules:
    """How checks.check_shape reads a config layer (`what`: the prefix naming its file)."""
    return ShapeRules(
        error=ConfigError,
        what=what,
        root="config",
        fields=field_types,
        allowed=_allowed_keys,
        check=_check_field,
        required={},
    )


def _allowed_keys(schema, path: str, hints) -> list[str]:
    allowed = list(hints)
    if schema is SimulationConfig:
        allowed += list(SIMULATION_ALIASES)
    if schema is Config and not path:
        allowed = ["base", *allowed]
    return allowed


def _check_field(rules: ShapeRules, kind, value, name: str) -> None:
    """One field of a config layer: a section, a list or a mapping of scalars, a scalar."""
    what = rules.what
    if dc.is_dataclass(kind) or kind is SimulatorConfig:
        check_shape(kind, value, name + ".", rules)
    elif typing.get_origin(kind) is list:
        item = typing.get_args(kind)[0]
        if not isinstance(value, list):
            raise ConfigError(f"{what}{name}: must be a list of {item.__name__}, got {value!r}")
        for element in value:
            _check_scalar(item, element, name, value, what)
    elif typing.get_origin(kind) is dict:
        item = typing.get_args(kind)[1]
        if not isinstance(value, dict):
            raise ConfigError(
                f"{what}{name}: must be a mapping of names to {item.__name__}, got {value!r}"
            )
        for key_, element in value.items():
            if not isinstance(key_, str):
                raise ConfigError(f"{what}{name}: names must be strings, got {key_!r}")
            _check_scalar(item, element, f"{name}.{key_}", element, what)
    else:
        _check_scalar(kind, value, name, value, what)


@functools.cache
def field_types(schema) -> dict:
    """name -> type of a dataclass or of a Drake struct bound with DefAttributesUsingSerialize
    (SimulatorConfig); one dict per schema in a process (read it, do not change it)."""
    if dc.is_dataclass(schema):
        return typing.get_type_hints(schema)
    return {field.name: field.type for field in schema.__fields__}


def _is_float_text(value) -> bool:
    """YAML 1.1 reads 1e-5 as a string; Drake's loader takes it as the float it is."""
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return isinstance(value, str)


def _check_scalar(kind, value, name, shown, what) -> None:
    ok = {
        bool: isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        float: (isinstance(value, (int, float)) and not isinstance(value, bool))
        or _is_float_text(value),
        str: isinstance(value, str),
    }[kind]
    if not ok:
        raise ConfigError(
            f"{what}{name}: must be {'a list of ' if shown is not value else ''}"
            f"{kind.__name__}, got {shown!r}"
        )


# ---------------------------------------------------------------- validation
