"""`mm-drake bench`'s suites and laws, and the sweep tasks they make.

A suite (mm_drake/suites/NAME.yaml, shipped with the package, versioned by its `suite:` line)
fixes teams x scenarios x seeds and the trials per team:

    suite: quick-1
    teams:                       # name, config (its system, gains, task and its network), trials
      - {name: paper, config: working, trials: 40}
    scenarios: [ideal, wear]     # named scenarios, or {name, scenario, set}; {middle} in a `set`
    seeds: [0, 1]                # is the team's middle trial

A law is what sits in the compensator's place (with the controller's model), laid over each
team's config: the project's laws (always on the table: PROJECT_LAWS), a named config or a
config file (its `network`, `baseline` and `controller_model`), or a factory
'module:callable' / 'path/to/file.py:callable' (baseline.kind custom). One task per law, team,
scenario and seed: LAW@TEAM@SCENARIO__seed=S, its config the team's with the law's settings, the
scenario's overrides, the trials and the seed (every seed key: mm_drake.core.exits.SEEDS)."""

from __future__ import annotations

import dataclasses as dc
import hashlib
import importlib.util
import json
import pathlib

from ..config.resolve import resolve
from ..config.scenarios import scenario_names, scenario_overrides
from ..config.schema import (
    BaselineConfig,
    ConfigError,
    NetworkConfig,
    config_layers,
    load_config,
    named_configs,
)
from ..core.checks import read_yaml_file
from ..core.exits import SEEDS
from ..core.factories import portable, split_factory
from .hidden import HiddenPlant, draw, hidden_plant, overrides
from .sweep import Task, check_name, yaml_scalar

SUITE_DIR = pathlib.Path(__file__).parents[1] / "suites"
UNCOMPENSATED = "no-compensator"
# The project's laws: name -> (what it is, how it is laid over a team's config)
PROJECT_LAWS = {
    "network": ("the paper's network with the `working` settings (each team's own config)", None),
    "robust": ("the network with the `robust` learning law", "robust"),
    "ilc": ("P-type iterative learning control (`ilc`)", "ilc"),
    "adaptive": ("Lewis's on-line adaptive network (`adaptive`)", "adaptive"),
    UNCOMPENSATED: ("v = 0: the nominal controller alone (`no-compensator`)", UNCOMPENSATED),
    "exact-model": ("v = 0, the controller given the plant's own model", "exact"),
    "transfer": ("`robust` at a tenth of its rate, harmonic schedule (`transfer`)", "transfer"),
}
# What a run is measured by (mm_drake.studies.bench): the columns of every cell
MEASURES = ("mu_ratio", "rises", "position_ratio", "force_ratio", "peak_torque", "wall_per_trial")
SUITE_KEYS = ("suite", "teams", "scenarios", "seeds")
OPTIONAL_SUITE_KEYS = ("transfer", "hidden")
TRANSFER_KEYS = ("name", "trials", "held_out", "set")
TRANSFER = "transfer"  # the scenario name of the transfer runs
TEAM_KEYS = ("name", "config", "trials", "set")
# Every law named on the command line with code of its own runs apart from the plant
# (mm_drake.systems.isolated); the project's laws are the package's own code, run in-process.
ISOLATED = "baseline.isolated=true"
SCENARIO_KEYS = ("name", "scenario", "set")


@dc.dataclass(frozen=True)
class Team:
    name: str
    config: str
    trials: int
    overrides: tuple = ()


@dc.dataclass(frozen=True)
class Scenario:
    name: str
    overrides: tuple  # with {middle} to fill per team
    named: str = ""  # the named scenario whose overrides come first


@dc.dataclass(frozen=True)
class TransferTeam:
    """A team of the suite trained on a task family and tested on held-out tasks: `trials`
    trials, the last `held_out` of them held out with learning frozen, the family's settings
    (tasks.*) in `overrides`; on the ideal plant, the task draws seeded by the suite's seed."""

    name: str
    trials: int
    held_out: int
    overrides: tuple


@dc.dataclass(frozen=True)
class Suite:
    name: str  # quick, standard, full (the file's stem)
    version: str  # e.g. quick-1
    teams: tuple
    scenarios: tuple
    seeds: tuple
    digest: str  # sha256 of the suite file
    transfer: tuple = ()  # TransferTeam: the transfer column (none before quick-2, standard-3)
    hidden: HiddenPlant | None = None  # the hidden plants' distribution (from quick-3)


@dc.dataclass(frozen=True)
class Law:
    name: str
    kind: str  # project, config, factory
    source: str  # what was named
    about: str
    settings: tuple  # key.path=value laid over a team's config (before fitting to it)
    digest: str  # sha256 of what defines it (its settings, files and factory source)


def suite_names() -> list[str]:
    return sorted(p.stem for p in SUITE_DIR.glob("*.yaml"))


def load_suite(name: str) -> Suite:
    """A shipped suite by name; ConfigError naming the field when the file is not as above."""
    if name not in suite_names():
        raise ConfigError(f"--suite: unknown suite {name!r}; suites are {', '.join(suite_names())}")
    path = SUITE_DIR / f"{name}.yaml"
    spec = read_yaml_file(path, "suite")
    where = f"suite {name}"
    if (
        not isinstance(spec, dict)
        or not set(SUITE_KEYS) <= set(spec)
        or not set(spec) <= set(SUITE_KEYS + OPTIONAL_SUITE_KEYS)
    ):
        raise ConfigError(
            f"{where}: must be a mapping with the keys {', '.join(SUITE_KEYS)} (and, from "
            "quick-2 and standard-3, transfer)"
        )
    version = spec["suite"]
    if not isinstance(version, str) or not version.startswith(f"{name}-"):
        raise ConfigError(f"{where}.suite: must be '{name}-N', got {version!r}")
    teams = []
    for index, entry in enumerate(spec["teams"] or []):
        at = f"{where}.teams[{index}]"
        if not isinstance(entry, dict) or not {"name", "config", "trials"} <= set(entry):
            raise ConfigError(f"{at}: needs name, config and trials, got {entry!r}")
        _known(entry, TEAM_KEYS, at)
        teams.append(
            Team(str(entry["name"]), str(entry["config"]), int(entry["trials"]), _set(entry, at))
        )
    scenarios = []
    for index, entry in enumerate(spec["scenarios"] or []):
        at = f"{where}.scenarios[{index}]"
        entry = {"name": entry, "scenario": entry} if isinstance(entry, str) else entry
        if not isinstance(entry, dict) or "name" not in entry:
            raise ConfigError(f"{at}: a named scenario or {{name, scenario, set}}, got {entry!r}")
        _known(entry, SCENARIO_KEYS, at)
        named = str(entry.get("scenario", ""))
        if named and named not in scenario_names():
            raise ConfigError(f"{at}.scenario: unknown {named!r}; named: {scenario_names()}")
        scenarios.append(Scenario(str(entry["name"]), _set(entry, at), named))
    seeds = spec["seeds"]
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) for s in seeds):
        raise ConfigError(f"{where}.seeds: must be a list of whole numbers, got {seeds!r}")
    for item in [t.name for t in teams] + [s.name for s in scenarios]:
        check_name(item, where)
    if TRANSFER in [s.name for s in scenarios]:
        raise ConfigError(f"{where}.scenarios: {TRANSFER!r} names the transfer runs")
    transfer = []
    for index, entry in enumerate(spec.get("transfer") or []):
        at = f"{where}.transfer[{index}]"
        if not isinstance(entry, dict) or not {"name", "trials", "held_out"} <= set(entry):
            raise ConfigError(f"{at}: needs name, trials and held_out, got {entry!r}")
        _known(entry, TRANSFER_KEYS, at)
        if entry["name"] not in [t.name for t in teams]:
            raise ConfigError(
                f"{at}.name: {entry['name']!r} is not a team of the suite "
                f"({', '.join(t.name for t in teams)})"
            )
        for key in ("trials", "held_out"):
            if not isinstance(entry[key], int) or isinstance(entry[key], bool) or entry[key] < 1:
                raise ConfigError(f"{at}.{key}: must be a whole number >= 1, got {entry[key]!r}")
        transfer.append(
            TransferTeam(entry["name"], entry["trials"], entry["held_out"], _set(entry, at))
        )
    return Suite(
        name,
        version,
        tuple(teams),
        tuple(scenarios),
        tuple(seeds),
        hashlib.sha256(path.read_bytes()).hexdigest(),
        tuple(transfer),
        hidden_plant(spec.get("hidden"), where),
    )


def _known(entry: dict, allowed, where: str) -> None:
    unknown = [key for key in entry if key not in allowed]
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(allowed)}")


def _set(entry: dict, where: str) -> tuple:
    value = entry.get("set") or []
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ConfigError(f"{where}.set: must be a list of key.path=value, got {value!r}")
    return tuple(value)


# ---------------------------------------------------------------- laws


def project_laws() -> list[Law]:
    return [_project_law(name) for name in PROJECT_LAWS]


def _project_law(name: str) -> Law:
    about, source = PROJECT_LAWS[name]
    if source is None:  # the team's own network
        settings = ()
    elif source == "exact":
        settings = ("network.enabled=false", "controller_model=exact")
    else:
        settings = _compensator_settings(load_config(source))
    return Law(name, "project", name, about, settings, _digest(settings, []))


def resolve_law(text: str) -> Law:
    """A LAW named on the command line: a named config, a config file or a factory; ConfigError
    (one line naming the law) when it cannot be one."""
    if not isinstance(text, str) or not text.strip():
        raise ConfigError(f"LAW: must name a config, a config file or a factory, got {text!r}")
    if text in PROJECT_LAWS:
        return _project_law(text)
    files = []
    if text in named_configs() or text.endswith((".yaml", ".yml")):
        if text not in named_configs() and not pathlib.Path(text).is_file():
            raise ConfigError(f"LAW {text!r}: no such config file")
        try:
            config = load_config(text)
        except ConfigError as error:
            raise ConfigError(f"LAW {text!r}: {error}") from None
        files = [path for path, _ in config_layers(text)]
        kind, name = "config", pathlib.Path(text).stem
        if config.compensator_kind() == "custom":
            files.append(_factory_file(config.baseline.factory, text))
        settings = _compensator_settings(config)
        if config.compensator_kind() == "custom":
            settings += (ISOLATED,)
        about = f"the compensator of {portable(text)}"
    elif ":" in text:
        try:
            where, attribute = split_factory(text)
        except ConfigError as error:
            raise ConfigError(f"LAW {text!r}: {error}") from None
        if where.endswith(".py"):
            text = f"{pathlib.Path(where).resolve()}:{attribute}"
        files = [_factory_file(text, text)]
        kind, name = "factory", pathlib.Path(where).stem if where.endswith(".py") else where
        name = name.split(".")[-1]
        settings = (
            "network.enabled=false",
            "baseline.kind=custom",
            f"baseline.factory={json.dumps(text)}",
            ISOLATED,
        )
        about = f"the factory {portable(text)}"
    else:
        raise ConfigError(
            f"LAW {text!r}: not a named config ({', '.join(named_configs())}), a config file "
            "(.yaml) or a factory 'module:callable' / 'path/to/file.py:callable'"
        )
    if name in PROJECT_LAWS:
        raise ConfigError(
            f"LAW {text!r}: its name {name!r} is a project law's; copy it to a file of another "
            f"name (the project's laws: {', '.join(PROJECT_LAWS)})"
        )
    check_name(name, f"LAW {text!r}")
    digest = _digest(settings, files)
    return Law(name, kind, portable(text), f"{about} (sha256 {digest[:12]})", settings, digest)


def _factory_file(factory: str, law: str) -> pathlib.Path:
    """The source file of a factory, found without importing it."""
    where, _ = split_factory(factory)
    if where.endswith(".py"):
        path = pathlib.Path(where)
    else:
        try:
            spec = importlib.util.find_spec(where)
        except (ImportError, ValueError) as error:
            raise ConfigError(f"LAW {law!r}: cannot find the module {where!r} ({error})") from None
        if spec is None or not spec.origin or not pathlib.Path(spec.origin).is_file():
            raise ConfigError(f"LAW {law!r}: cannot find the module {where!r}")
        path = pathlib.Path(spec.origin)
    if not path.is_file():
        raise ConfigError(f"LAW {law!r}: no file {str(path)!r}")
    return path


def _compensator_settings(config) -> tuple:
    """The config's compensator as key.path=value: every network and baseline field and the
    controller's model (so a law is the same on every team's config)."""
    out = []
    for section, schema in (("network", NetworkConfig), ("baseline", BaselineConfig)):
        values = getattr(config, section)
        for field in dc.fields(schema):
            value = getattr(values, field.name)
            if isinstance(value, dict):
                out += [f"{section}.{field.name}.{k}={_scalar(v)}" for k, v in value.items()]
            else:
                out.append(f"{section}.{field.name}={_scalar(value)}")
    out.append(f"controller_model={config.controller_model}")
    return tuple(out)


def _scalar(value) -> str:
    """A value as the text of a key.path=value override (strings quoted)."""
    return json.dumps(value) if isinstance(value, str) else yaml_scalar(value)


def _digest(settings, files) -> str:
    digest = hashlib.sha256("\n".join(settings).encode())
    for path in files:
        digest.update(pathlib.Path(path).read_bytes())
    return digest.hexdigest()


def fit_settings(law: Law, team: Team, sizes) -> list[str]:
    """The law's settings on a team of `sizes`: a list sized by the system (joints,
    constraints, independent) whose length differs is resized when its entries are all equal,
    dropped when the network is off, refused otherwise (ConfigError naming law, team, field)."""
    from ..config.schema import Config

    schema = {}
    for section in ("network", "baseline"):
        for field in dc.fields(type(getattr(Config(), section))):
            schema[f"{section}.{field.name}"] = field.metadata.get("size")
    enabled = "network.enabled=false" not in law.settings
    out = []
    for item in law.settings:
        key, _, text = item.partition("=")
        size = schema.get(key)
        count = getattr(sizes, size, None) if isinstance(size, str) else None
        if count is None or not text.startswith("["):
            out.append(item)
            continue
        values = [v.strip() for v in text.strip("[]").split(",") if v.strip()]
        if len(values) == count:
            out.append(item)
        elif values and len(set(values)) == 1:
            out.append(f"{key}=[{', '.join(values[:1] * count)}]")
        elif enabled:
            raise ConfigError(
                f"LAW {law.source!r} on team {team.name}: {key} has {len(values)} entries, the "
                f"team has {count} {size}; give equal entries (resized to any team) or a law "
                "for this team"
            )
    return out


# ---------------------------------------------------------------- tasks


def task_name(law: str, team: str, scenario: str, seed: int) -> str:
    return f"{law}@{team}@{scenario}__seed={seed}"


def hidden_overrides(suite: Suite, team: str, seed: int, secret: str | None, joints: int) -> tuple:
    """The hidden plant's overrides of a team and seed (mm_drake.experiment.hidden); none
    without a secret (a --check) or a `hidden:` section."""
    if suite.hidden is None or secret is None:
        return ()
    return overrides(draw(secret, suite.version, team, seed, suite.hidden, joints))


def suite_tasks(suite: Suite, laws, secret: str | None = None) -> list[Task]:
    """Every task of the suite for `laws` (on the hidden plants `secret` draws), each config
    loaded once to check it (ConfigError naming the task)."""
    tasks = []
    for team in suite.teams:
        try:
            sizes = load_config(team.config, list(team.overrides)).team().sizes
        except ConfigError as error:
            raise ConfigError(f"suite {suite.version} team {team.name}: {error}") from None
        middle = team.trials // 2 + 1
        for law in laws:
            settings = fit_settings(law, team, sizes)
            for scenario in suite.scenarios:
                named = scenario_overrides(scenario.named, sizes) if scenario.named else []
                own = [item.replace("{middle}", str(middle)) for item in scenario.overrides]
                for seed in suite.seeds:
                    overrides = (
                        *team.overrides,
                        *settings,
                        *named,
                        *own,
                        *hidden_overrides(suite, team.name, seed, secret, sizes.joints),
                        f"trials={team.trials}",
                        *(f"{key}={seed}" for key in SEEDS),
                    )
                    name = task_name(law.name, team.name, scenario.name, seed)
                    tasks.append(
                        Task(
                            name,
                            law.name,
                            f"{team.name}@{scenario.name}",
                            team.config,
                            overrides,
                            (("network.seed", seed),),
                        )
                    )
    return tasks + transfer_tasks(suite, laws, secret)


def transfer_tasks(suite: Suite, laws, secret: str | None = None) -> list[Task]:
    """The transfer runs: per transfer team, law and seed, LAW@TEAM@transfer__seed=S: the
    team's config with the law's settings, the task family, its trials and held-out trials and
    every seed (the task draws' too) on the ideal plant."""
    teams = {team.name: team for team in suite.teams}
    tasks = []
    for entry in suite.transfer:
        team = teams[entry.name]
        try:
            sizes = load_config(team.config, list(team.overrides)).team().sizes
        except ConfigError as error:
            raise ConfigError(f"suite {suite.version} team {team.name}: {error}") from None
        for law in laws:
            settings = fit_settings(law, team, sizes)
            for seed in suite.seeds:
                overrides = (
                    *team.overrides,
                    *settings,
                    "tasks.kind=family",
                    *entry.overrides,
                    *hidden_overrides(suite, team.name, seed, secret, sizes.joints),
                    f"tasks.held_out={entry.held_out}",
                    f"trials={entry.trials}",
                    *(f"{key}={seed}" for key in SEEDS),
                )
                tasks.append(
                    Task(
                        task_name(law.name, team.name, TRANSFER, seed),
                        law.name,
                        f"{team.name}@{TRANSFER}",
                        team.config,
                        overrides,
                        (("network.seed", seed),),
                    )
                )
    return tasks


def config_digests(tasks) -> dict:
    """Task name -> sha256 of its resolved config (every field: mm_drake.config.resolve);
    ConfigError naming the task."""
    out = {}
    for task in tasks:
        try:
            config = resolve(load_config(task.config, task.overrides)).config
        except ConfigError as error:
            raise ConfigError(f"bench task {task.name}: {error}") from None
        out[task.name] = hashlib.sha256(config.to_yaml().encode()).hexdigest()
    return out
