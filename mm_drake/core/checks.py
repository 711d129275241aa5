"""The one-line errors of bad input and the checks they come from: a name, the value and what is
allowed (config fields, team descriptions, sweep files)."""

import copy
import math
import pathlib
from typing import NamedTuple

import yaml


class ConfigError(ValueError):
    """A config that cannot be used; the message names the field, the value and what is allowed."""


# Nodes a YAML text may expand to with its aliases followed: a config or a sweep file has a
# few hundred; nested aliases (`b: &b [*a, *a, ...]`) grow exponentially and would make what
# reads the data (a sweep's overrides, an error message) run for ever.
YAML_NODES = 100_000


# The data of the YAML texts read in this process (text -> data; a copy is handed out): a
# bench's --check reads each of its 40 overrides' values and its config files for every run.
_PARSED: dict = {}
PARSED_TEXT = 65536  # the longest text kept (characters): a config file, a value, not a log


def read_yaml(text: str, what: str):
    """The data of a YAML text (a copy of its own: a text read before is parsed once);
    ConfigError naming `what` when it is not valid YAML, when its aliases expand to more than
    YAML_NODES nodes or refer to themselves."""
    if text in _PARSED:
        return copy.deepcopy(_PARSED[text])
    try:
        _check_expansion(yaml.compose(text, Loader=yaml.SafeLoader), what)
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ConfigError(f"{what} is not valid YAML: {' '.join(str(error).split())}") from None
    except RecursionError:
        raise ConfigError(f"{what}: nested too deep to be read as YAML") from None
    if len(text) <= PARSED_TEXT:
        if len(_PARSED) >= 4096:
            _PARSED.clear()
        _PARSED[text] = copy.deepcopy(data)
    return data


def _check_expansion(root, what: str) -> None:
    """The node count of a composed YAML document with its aliases followed (each shared node
    counted once per use), without expanding it; ConfigError over YAML_NODES or on a cycle."""
    if root is None:
        return
    size, open_, stack = {}, set(), [(root, False)]
    while stack:
        node, children_done = stack.pop()
        if id(node) in size:
            continue
        children = (
            [part for pair in node.value for part in pair]
            if isinstance(node, yaml.MappingNode)
            else list(node.value)
            if isinstance(node, yaml.SequenceNode)
            else []
        )
        if children_done:
            open_.discard(id(node))
            size[id(node)] = 1 + sum(size[id(child)] for child in children)
            if size[id(node)] > YAML_NODES:
                raise ConfigError(
                    f"{what}: its aliases expand to more than {YAML_NODES} values (nested "
                    "aliases, each repeating the one before); write the values out"
                )
            continue
        if id(node) in open_:
            raise ConfigError(f"{what}: a YAML alias refers to the value that holds it")
        open_.add(id(node))
        stack.append((node, True))
        for child in children:
            if id(child) in open_:
                raise ConfigError(f"{what}: a YAML alias refers to the value that holds it")
            if id(child) not in size:
                stack.append((child, False))


def read_yaml_file(path, what: str, error=ConfigError):
    """The data of a YAML file; `error` (ConfigError or a subclass) naming `what` and the file
    when it cannot be read or is not UTF-8, ConfigError when it is not valid YAML."""
    where = str(path)
    try:
        text = pathlib.Path(path).read_text()
    except OSError as failure:
        raise error(f"{what}: cannot read {where!r}: {failure.strerror}") from None
    except UnicodeDecodeError:
        raise error(f"{what}: {where!r} is not UTF-8 text") from None
    return read_yaml(text, f"{what}: {where!r}")


def range_text(low, high, low_open=False, high_open=False) -> str:
    def number(x):
        return str(x) if isinstance(x, int) else f"{x:g}"

    if low is not None and high is not None:
        return (
            f"in {'(' if low_open else '['}{number(low)}, {number(high)}{')' if high_open else ']'}"
        )
    if low is not None:
        return f"{'>' if low_open else '>='} {number(low)}"
    if high is not None:
        return f"{'<' if high_open else '<='} {number(high)}"
    return ""


def check_number(name, value, low=None, high=None, low_open=False, high_open=False) -> None:
    text = range_text(low, high, low_open, high_open)
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ConfigError(f"{name}: must be a finite number {text}, got {value!r}")
    if low is not None and (value < low or (low_open and value == low)):
        raise ConfigError(f"{name}: must be {text}, got {value!r}")
    if high is not None and (value > high or (high_open and value == high)):
        raise ConfigError(f"{name}: must be {text}, got {value!r}")


class ShapeRules(NamedTuple):
    """How check_shape reads one file format (a config, a team description): `error` (the
    exception raised), `what` (a prefix of every message, e.g. the file), `root` (the name of
    the whole mapping), `fields(schema)` -> {key: type}, `allowed(schema, path, fields)` -> the
    keys an unknown key's message lists, `check(rules, kind, value, name)` checks one field's
    value (a section through check_shape again), `required` -> {schema: keys it must give}."""

    error: type
    what: str
    root: str
    fields: object
    allowed: object
    check: object
    required: dict


def check_shape(schema, data, path: str, rules: ShapeRules) -> None:
    """Unknown keys, value types and the required keys of a mapping loaded into `schema` (a
    dataclass), with the dotted path (lists of sections indexed); rules.error naming the
    first that is wrong. The one shape check of config files and team descriptions."""
    if not isinstance(data, dict):
        raise rules.error(
            f"{rules.what}{path.rstrip('.') or rules.root}: must be a mapping, got {data!r}"
        )
    hints = rules.fields(schema)
    for key, value in data.items():
        name = f"{path}{key}"
        if key not in hints:
            allowed = ", ".join(rules.allowed(schema, path, hints))
            raise rules.error(f"{rules.what}{name}: unknown field; allowed: {allowed}")
        rules.check(rules, hints[key], value, name)
    required = rules.required.get(schema, ())
    for key in required:
        if key not in data:
            raise rules.error(
                f"{rules.what}{path}{key}: missing; required here: {', '.join(required)}"
            )
