"""Bad input at every entry point of the real CLI (issue 12): run configs (`--config FILE` and
`--set`), sweep files, team descriptions (`system:`), results directories (`--resume`,
`figures`, `claims`, `table claims`) damaged as a power loss, a full disk or a stray edit leave
them. Each case is driven through `mm_drake.cli.main` in process and must end with exit 2 and
exactly one line on stderr naming what is wrong (the field, the file and line) and no
traceback, with nothing simulated and nothing written; or, for a damaged results directory, a
repair that is proven: the resumed run equals the undamaged one in every column but wall_time.

The config cases are generated from the code: every field of `Config` (its type and its
`setting(...)` range, size and choices) and of Drake's SimulatorConfig gets text, NaN, inf, a
value below and above its range, empty, null, a wrong type and a list of the wrong size; every
field of a team description likewise, and every key it requires left out; every field left
out of a results directory's config.yaml. The count is printed (`pytest -s`)."""

import contextlib
import csv
import dataclasses as dc
import io
import math
import pathlib
import shutil
import typing

import numpy as np
import pytest
import yaml
from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from mm_drake import cli
from mm_drake.config.schema import Config, load_config
from mm_drake.studies.run import TrialRunner
from mm_drake.teams.description import REQUIRED, TEAM_DIR, TeamDescription

COUNT = {}  # entry point -> bad inputs tried


def load(text):
    return yaml.load(text, Loader=yaml.CSafeLoader)  # libyaml: the cases are many


def dump(data) -> str:
    return yaml.dump(data, Dumper=yaml.CSafeDumper)


def written(path: pathlib.Path) -> str | None:
    """'--out was written' (and the directory removed, for the next case) when it exists."""
    if path.exists():
        shutil.rmtree(path)
        return "--out was written"
    return None


@pytest.fixture(scope="module", autouse=True)
def report_count():
    yield
    total = sum(COUNT.values())
    print(
        f"\nfuzz: {total} bad inputs tried: "
        + ", ".join(f"{name} {n}" for name, n in COUNT.items())
    )


class Simulated(AssertionError):
    pass


@pytest.fixture
def nothing_runs(monkeypatch):
    """A trial or a Dask cluster started is a failure of the case (raised through main)."""

    def refuse(*args, **kwargs):
        raise Simulated("a bad input reached the simulation")

    monkeypatch.setattr(TrialRunner, "run_trial", refuse)
    import dask.distributed

    monkeypatch.setattr(dask.distributed, "LocalCluster", refuse)
    monkeypatch.setattr(dask.distributed, "Client", refuse)


def call(argv) -> tuple:
    """(exit code, stderr, stdout) of the CLI; an exception escaping main is ('raised', its
    type and message)."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            code = cli.main([str(a) for a in argv])
        except SystemExit as error:  # argparse
            code = error.code
        except BaseException as error:  # noqa: BLE001 - any escape is what the test looks for
            code = f"raised {type(error).__name__}: {error}"
    return code, err.getvalue(), out.getvalue()


def one_line_error(code, err, *words) -> str | None:
    """None when (code, err) is exit 2 with one line on stderr holding every word; else what
    is wrong."""
    lines = err.strip().splitlines()
    if code != cli.EXIT_BAD_INPUT:
        return f"exit {code!r}, stderr {err.strip()[-300:]!r}"
    if len(lines) != 1 or "Traceback" in err:
        return f"{len(lines)} lines on stderr: {err.strip()[-300:]!r}"
    missing = [w for w in words if w not in lines[0]]
    if missing:
        return f"the line does not name {missing}: {lines[0]!r}"
    return None


def check_all(name: str, cases, attempt) -> None:
    """Runs attempt(case) (None or what went wrong) on every case; one failure lists all."""
    failures = []
    for case in cases:
        problem = attempt(case)
        if problem:
            failures.append(f"{case[0] if isinstance(case, tuple) else case}: {problem}")
    COUNT[name] = COUNT.get(name, 0) + len(cases)
    assert not failures, f"{len(failures)} of {len(cases)} {name} cases:\n" + "\n".join(
        failures[:40]
    )


# ---------------------------------------------------------------- config fields


def _yaml(value) -> str:
    """A value as the text of `--set key=VALUE` (flow style, one line)."""
    return (
        yaml.safe_dump(value, default_flow_style=True, width=10**6)
        .strip()
        .removesuffix("\n...")
        .strip()
    )


# Drake's SimulatorConfig has no setting(...): its ranges as config._check_simulator checks them
SIMULATOR_RANGES = {
    "integration_scheme": dict(choices=tuple(GetIntegrationSchemes())),
    "max_step_size": dict(low=0, high=0.05, low_open=True),
    "accuracy": dict(low=0, high=1, low_open=True),
    "start_time": dict(low=0, high=0),
    "target_realtime_rate": dict(low=0),
}


def config_fields(schema=Config, prefix="", value=None):
    """(dotted name, type, setting metadata, the working config's value) of every leaf field."""
    value = load_config("working") if value is None else value
    if schema is SimulatorConfig:
        for field in SimulatorConfig.__fields__:
            yield (
                f"{prefix}{field.name}",
                field.type,
                SIMULATOR_RANGES.get(field.name, {}),
                getattr(value, field.name),
            )
        return
    hints = typing.get_type_hints(schema)
    for field in dc.fields(schema):
        kind, current = hints[field.name], getattr(value, field.name)
        if dc.is_dataclass(kind) or kind is SimulatorConfig:
            yield from config_fields(kind, f"{prefix}{field.name}.", current)
        else:
            yield f"{prefix}{field.name}", kind, field.metadata, current


def out_of_range(meta, kind) -> list:
    """Numbers just outside [low, high] (or on an open end)."""
    low, high = meta.get("low"), meta.get("high")
    values = []
    if low is not None:
        values.append(low if meta.get("low_open") else (low - 1 if low else -1))
    if high is not None:
        values.append(high if meta.get("high_open") else (high + 1 if high else 1))
    return [kind(v) if kind is int else float(v) for v in values]


SCALAR_TYPE_ERRORS = {
    float: ["abc", True, [], {"a": 1}, [1.0]],
    int: ["abc", 2.5, True, [], [1]],
    bool: ["abc", 3, 1.5, [], [True]],
    str: [3, 1.5, True, [], {"a": "b"}],
}


def bad_values(kind, meta, current) -> list:
    """The bad values of one field, each as a Python value (dumped to YAML by the caller)."""
    choices = meta.get("choices")
    if typing.get_origin(kind) is list:
        item = typing.get_args(kind)[0]
        base = list(current) or [1]
        size = meta.get("size")
        values = ["abc", 3, None, [[x] for x in base], [{"a": 1}] + base[1:]]
        values += [[v] + base[1:] for v in SCALAR_TYPE_ERRORS[item][:3]]
        values += [[v] + base[1:] for v in (math.nan, math.inf, -math.inf)]
        values += [[v] + base[1:] for v in out_of_range(meta, item)]
        if size is not None:  # (all zeros of any length are 'none': a nonzero entry)
            values += [[], [item(1)] * (len(base) + 1)]
        return values
    if typing.get_origin(kind) is dict:  # named numbers (baseline.parameters)
        return ["abc", 3, [1.0], {"gain": "abc"}, {"gain": math.nan}, {"gain": [1.0]}]
    values = list(SCALAR_TYPE_ERRORS[kind]) + [None]
    if kind in (int, float):
        values += [math.nan, math.inf, -math.inf, "1e400"] + out_of_range(meta, kind)
    if kind is str:
        values += ["", "no-such-" + (choices[0] if choices else "thing")]
    if kind is str and not choices and current == "paper":  # system: a name or a path
        values += ["no-such-system", "/no/such/description.yaml"]
    return values


def config_cases() -> list:
    cases = []
    for name, kind, meta, current in config_fields():
        for value in bad_values(kind, meta, current):
            if kind is str and value == "" and name != "system":
                continue  # "" is null on --set; kept as the empty string in files below
            cases.append((f"{name}={_yaml(value)}", name, value))
    return cases


CONFIG_CASES = config_cases()


def nested(name: str, value) -> dict:
    data = node = {}
    parts = name.split(".")
    for part in parts[:-1]:
        node[part] = node = {}
    node[parts[-1]] = value
    return data


def test_every_config_field_on_the_command_line(tmp_path, nothing_runs):
    out = tmp_path / "out"

    def attempt(case):
        override, name, _ = case
        code, err, _ = call(
            [
                "run",
                "--config",
                "working",
                "--out",
                out,
                "--set",
                override,
                "--no-figures",
                "--quiet",
            ]
        )
        return one_line_error(code, err, name) or written(out)

    check_all("--set", CONFIG_CASES, attempt)


def test_every_config_field_in_a_config_file(tmp_path, nothing_runs):
    """A config file of the one field (on the defaults, as every file is)."""
    out = tmp_path / "out"

    def attempt(case):
        _, name, value = case
        path = tmp_path / "mine.yaml"
        path.write_text(dump(nested(name, value)))
        code, err, _ = call(["run", "--config", path, "--out", out, "--no-figures", "--quiet"])
        return one_line_error(code, err, name) or written(out)

    check_all("config file", CONFIG_CASES, attempt)


def test_every_config_field_in_a_sweep(tmp_path, nothing_runs):
    """A third of the cases (every third) through a sweep variant's `set:`, checked by
    load_sweep before any worker starts."""

    def attempt(case):
        override, name, _ = case
        path = tmp_path / "sweep.yaml"
        path.write_text(dump({"variants": [{"name": "v", "config": "working", "set": [override]}]}))
        code, err, _ = call(["sweep", path, "--out", tmp_path / "out"])
        return one_line_error(code, err, "sweep task v", name)

    check_all("sweep set", CONFIG_CASES[::3], attempt)


# ---------------------------------------------------------------- command-line options

OPTION_CASES = [
    ("--trials abc", ["run", "--trials", "abc", "--out", "{out}"], "--trials"),
    ("--trials 0", ["run", "--trials", "0", "--out", "{out}"], "trials"),
    ("--trials -3", ["run", "--trials", "-3", "--out", "{out}"], "trials"),
    ("--seed abc", ["run", "--seed", "abc", "--out", "{out}"], "--seed"),
    ("--seed -1", ["run", "--seed", "-1", "--out", "{out}"], "network.seed"),
    ("--seed 2**40", ["run", "--seed", str(2**40), "--out", "{out}"], "network.seed"),
    ("--set without =", ["run", "--set", "network.seed", "--out", "{out}"], "--set"),
    ("--set =3", ["run", "--set", "=3", "--out", "{out}"], "--set"),
    ("--set bad YAML", ["run", "--set", "gains.kp=[1, 2", "--out", "{out}"], "gains.kp"),
    ("--set an unknown section", ["run", "--set", "gainz.kp=[1, 2]", "--out", "{out}"], "gainz"),
    ("--set below a scalar", ["run", "--set", "trials.x=3", "--out", "{out}"], "trials"),
    ("--config unknown", ["run", "--config", "no-such", "--out", "{out}"], "no-such"),
    ("--config a directory", ["run", "--config", "{dir}.yaml", "--out", "{out}"], "config"),
    ("--config not UTF-8", ["run", "--config", "{binary}", "--out", "{out}"], "UTF-8"),
    ("--config a list", ["run", "--config", "{list}", "--out", "{out}"], "mapping"),
    ("--out a file", ["run", "--out", "{file}"], "--out"),
    ("--out under a file", ["run", "--out", "{file}/run"], "--out"),
    ("no --out", ["run"], "--out"),
    ("unknown option", ["run", "--out", "{out}", "--colour"], "--colour"),
    ("unknown command", ["rnu"], "rnu"),
    ("sweep --out a file", ["sweep", "{sweep}", "--out", "{file}"], "--out"),
    ("sweep --workers 0", ["sweep", "{sweep}", "--out", "{out}", "--workers", "0"], "--workers"),
    ("sweep --workers -2", ["sweep", "{sweep}", "--out", "{out}", "--workers", "-2"], "--workers"),
    ("sweep file missing", ["sweep", "{dir}/none.yaml", "--out", "{out}"], "none.yaml"),
    ("sensitivity --eps 0", ["sensitivity", "--eps", "0"], "--eps"),
    ("sensitivity --eps nan", ["sensitivity", "--eps", "nan"], "--eps"),
    ("sensitivity --eps -1", ["sensitivity", "--eps", "-1"], "--eps"),
    ("diagram --out a file", ["diagram", "--out", "{file}"], "--out"),
    ("diagram --config bad", ["diagram", "--config", "no-such", "--out", "{out}"], "no-such"),
]


def test_bad_options(tmp_path, nothing_runs):
    paths = {
        "out": tmp_path / "out",
        "dir": tmp_path / "d",
        "file": tmp_path / "a-file",
        "binary": tmp_path / "binary.yaml",
        "list": tmp_path / "list.yaml",
        "sweep": tmp_path / "sweep.yaml",
    }
    (tmp_path / "d.yaml").mkdir()
    paths["dir"].mkdir()
    paths["file"].write_text("not a directory\n")
    paths["binary"].write_bytes(b"\xff\xfe\x00network: 1\n")
    paths["list"].write_text("- 1\n- 2\n")
    paths["sweep"].write_text("variants: [{config: working}]\n")

    def attempt(case):
        _, argv, word = case
        code, err, _ = call([a.format(**paths) for a in argv])
        return one_line_error(code, err, word) or written(paths["out"])

    check_all("options", OPTION_CASES, attempt)


# ---------------------------------------------------------------- sweep files

SWEEP_CASES = [  # (what, the file, a word the line must hold)
    ("not YAML", "variants: [\n", "not valid YAML"),
    ("a list", "- 1\n", "mapping"),
    ("an unknown key", "variant: []\n", "sweep"),
    ("trials: text", "trials: abc\n", "sweep.trials"),
    ("trials: NaN", "trials: .nan\n", "sweep.trials"),
    ("trials: 2.5", "trials: 2.5\n", "sweep.trials"),
    ("trials: 0", "trials: 0\n", "sweep.trials"),
    ("trials: -1", "trials: -1\n", "sweep.trials"),
    ("trials: a list", "trials: [1]\n", "sweep.trials"),
    ("workers: text", "workers: abc\n", "sweep.workers"),
    ("workers: 0", "workers: 0\n", "sweep.workers"),
    ("variants: a mapping", "variants: {a: 1}\n", "sweep.variants"),
    ("variants: text", "variants: abc\n", "sweep.variants"),
    ("a variant without config", "variants: [{name: a}]\n", "sweep.variants[0]"),
    ("a variant that is text", "variants: [working]\n", "sweep.variants[0]"),
    ("config: a list", "variants: [{config: [1]}]\n", "sweep.variants[0].config"),
    ("config: unknown", "variants: [{config: no-such}]\n", "no-such"),
    ("name: a list", "variants: [{name: [1], config: working}]\n", "sweep.variants[0].name"),
    ("set: a number", "variants: [{config: working, set: 5}]\n", "sweep.variants[0].set"),
    ("set: a mapping", "variants: [{config: working, set: {a: 1}}]\n", "sweep.variants[0].set"),
    (
        "set: a list of numbers",
        "variants: [{config: working, set: [5]}]\n",
        "sweep.variants[0].set",
    ),
    ("set: a bad override", "variants: [{config: working, set: ['gains.kp=-1']}]\n", "gains.kp"),
    (
        "two variants of one name",
        "variants: [{name: a, config: working}, {name: a, config: ilc}]\n",
        "share a name",
    ),
    ("scenarios: text", "scenarios: abc\n", "sweep.scenarios"),
    ("a scenario without name", "scenarios: [{set: []}]\n", "sweep.scenarios[0]"),
    ("a scenario's set: a number", "scenarios: [{name: a, set: 5}]\n", "sweep.scenarios[0].set"),
    ("a scenario's name: a list", "scenarios: [{name: [a]}]\n", "sweep.scenarios[0].name"),
    ("grid: a list", "grid: [1, 2]\n", "sweep.grid"),
    ("grid: a scalar value", "grid: {network.seed: 3}\n", "sweep.grid.network.seed"),
    ("grid: an empty list", "grid: {network.seed: []}\n", "sweep.grid.network.seed"),
    ("grid: a bad value", "grid: {network.seed: [0, -1]}\n", "network.seed"),
    ("grid: an unknown key", "grid: {network.sed: [0]}\n", "network.sed"),
    ("random: a list", "random: [1, 2]\n", "sweep.random"),
    ("random: no ranges", "random: {n: 2}\n", "sweep.random.ranges"),
    (
        "random.n: text",
        "random: {n: abc, ranges: {network.learning_rate: {low: 1.0e-5, high: 1.0e-3}}}\n",
        "sweep.random.n",
    ),
    (
        "random.n: -1",
        "random: {n: -1, ranges: {network.learning_rate: {low: 1.0e-5, high: 1.0e-3}}}\n",
        "sweep.random.n",
    ),
    (
        "random.seed: text",
        "random: {seed: x, ranges: {network.learning_rate: {low: 1.0e-5, high: 1.0e-3}}}\n",
        "sweep.random.seed",
    ),
    (
        "a range: a number",
        "random: {ranges: {network.learning_rate: 5}}\n",
        "sweep.random.ranges.network.learning_rate",
    ),
    (
        "a range without high",
        "random: {ranges: {network.learning_rate: {low: 1.0e-5}}}\n",
        "sweep.random.ranges.network.learning_rate",
    ),
    (
        "a range with an unknown key",
        "random: {ranges: {network.learning_rate: {low: 1.0e-5, high: 1.0e-3, lg: true}}}\n",
        "sweep.random.ranges.network.learning_rate",
    ),
    (
        "low: text",
        "random: {ranges: {network.learning_rate: {low: abc, high: 1.0e-3}}}\n",
        "sweep.random.ranges.network.learning_rate.low",
    ),
    (
        "high: NaN",
        "random: {ranges: {network.learning_rate: {low: 0.1, high: .nan}}}\n",
        "sweep.random.ranges.network.learning_rate.high",
    ),
    (
        "low > high",
        "random: {ranges: {network.learning_rate: {low: 0.1, high: 0.01}}}\n",
        "sweep.random.ranges.network.learning_rate",
    ),
    (
        "log with low 0",
        "random: {ranges: {network.learning_rate: {low: 0, high: 0.1, log: true}}}\n",
        "sweep.random.ranges.network.learning_rate",
    ),
    (
        "log: text",
        "random: {ranges: {network.learning_rate: {low: 0.01, high: 0.1, log: maybe}}}\n",
        "sweep.random.ranges.network.learning_rate.log",
    ),
    (
        "a drawn value out of range",
        "random: {ranges: {network.learning_rate: {low: 2, high: 3}}}\n",
        "network.learning_rate",
    ),
    ("not UTF-8", b"\xff\xfetrials: 1\n", "sweep"),
]


def test_malformed_sweep_files(tmp_path, nothing_runs):
    path = tmp_path / "sweep.yaml"

    def attempt(case):
        _, text, word = case
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)
        code, err, _ = call(["sweep", path, "--out", tmp_path / "out"])
        return one_line_error(code, err, word) or written(tmp_path / "out")

    check_all("sweep file", SWEEP_CASES, attempt)


# ---------------------------------------------------------------- team descriptions


def description_cases(name: str) -> list:
    """(what, change(data), the dotted field the line must name) for every field of the
    description dataclasses found in the shipped description `name` (of a list of sections,
    its first), and every key REQUIRED leaves out."""
    data = load((TEAM_DIR / f"{name}.yaml").read_text())
    cases = []

    def setter(path, value):
        def change(d):
            node = d
            for part in path[:-1]:
                node = node[part]
            if value is _MISSING:
                del node[path[-1]]
            else:
                node[path[-1]] = value

        return change

    def dotted(path):
        text = ""
        for part in path:
            text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
        return text

    def walk(schema, node, path):
        hints = typing.get_type_hints(schema)
        for key, kind in hints.items():
            here = [*path, key]
            if typing.get_origin(kind) is typing.Union:
                kind = next(a for a in typing.get_args(kind) if a is not type(None))
            if key in REQUIRED.get(schema, ()):
                cases.append((f"{dotted(here)} left out", setter(here, _MISSING), dotted(here)))
            if key not in node:
                continue
            value = node[key]
            if dc.is_dataclass(kind):
                cases.extend(
                    (f"{dotted(here)}={v!r}", setter(here, v), dotted(here))
                    for v in ("abc", 3, [1])
                )
                walk(kind, value, here)
            elif typing.get_origin(kind) is list and dc.is_dataclass(typing.get_args(kind)[0]):
                cases.extend(
                    (f"{dotted(here)}={v!r}", setter(here, v), dotted(here))
                    for v in ("abc", 3, {"a": 1}, [3])
                )
                if value:
                    walk(typing.get_args(kind)[0], value[0], [*here, 0])
            else:
                cases.extend(
                    (f"{dotted(here)}={v!r}", setter(here, v), dotted(here))
                    for v in description_values(kind, value, top=not path)
                )
                if key == "A":  # neither links nor coefficients: the arm's entry is named
                    cases.append((f"{dotted(here)}=[]", setter(here, []), dotted(path[:-1])))

    walk(TeamDescription, data, [])
    return [(what, change, field, name) for what, change, field in cases]


_MISSING = object()


def description_values(kind, current, top=False) -> list:
    """Bad values of a description field: every number there has a finite range, so -1e6 and
    1e6 lie outside all of them."""
    if kind is float:
        return ["abc", math.nan, math.inf, -1e6, 1e6, [], {"a": 1}, True, None]
    if kind is str:  # "" names no arm, no joint (a team's own name is only a label)
        return [3, [], {"a": 1}, None] + ([""] if current and not top else [])
    item = typing.get_args(kind)[0]
    if item is str:  # independent: joint names
        return ["abc", [], [3], ["nose.0"] + current[1:], current[:1] * len(current), None]
    if item is float:
        return [
            "abc",
            3,
            [],
            current + current[:1],
            ["abc"] + current[1:],
            [math.nan] + current[1:],
            [math.inf] + current[1:],
            [-1e6] + current[1:],
            [[1.0]] + current[1:],
            None,
        ]
    # list[list[float]]: the link-pair coefficients (empty A: see description_cases)
    n = len(current)
    return [
        "abc",
        [[1.0] * n],
        [row[:-1] for row in current],
        [[math.nan] * n] + current[1:],
        [[1e6] * n] + current[1:],
        [["abc"] * n] * n,
        [[float(i + 2 * j) for j in range(n)] for i in range(n)],
        None,
    ]


@pytest.mark.parametrize("name", ["three-arms", "paper-generic"])
def test_every_description_field(tmp_path, nothing_runs, name):
    """three-arms: links and a nominal model of links; paper-generic: of coefficients."""
    cases = description_cases(name)
    out = tmp_path / "out"
    index = iter(range(len(cases)))

    def attempt(case):
        _, change, field, name = case
        data = load((TEAM_DIR / f"{name}.yaml").read_text())
        change(data)
        path = tmp_path / f"team-{next(index)}.yaml"
        path.write_text(dump(data))
        config = "three-arms" if name == "three-arms" else "working"
        code, err, _ = call(
            [
                "run",
                "--config",
                config,
                "--set",
                f"system={path}",
                "--out",
                out,
                "--no-figures",
                "--quiet",
            ]
        )
        return one_line_error(code, err, path.name, field) or written(out)

    check_all("description", cases, attempt)


# ---------------------------------------------------------------- results directories

RUN = [
    "--config",
    "working",
    "--trials",
    "6",
    "--set",
    "simulation.trial_duration=0.05",
    "--set",
    "keep_logs=[1, 5, 6]",
]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished 6-trial run of 0.05 s trials (logs of 1, 5, 6) and its claims output."""
    out = tmp_path_factory.mktemp("fuzz") / "base"
    code, err, _ = call(["run", *RUN, "--out", out, "--no-figures", "--quiet"])
    assert code == 0, err
    code, err, claims = call(["claims", out])
    assert code == 0, err
    return out, claims


def rows(path) -> list:
    with open(path, newline="") as handle:
        return [
            {k: v for k, v in row.items() if k != "wall_time"} for row in csv.DictReader(handle)
        ]


def _lines(path) -> list:
    return path.read_bytes().splitlines(keepends=True)


def _edit_csv(edit):
    def damage(d):
        path = d / "trials.csv"
        path.write_bytes(b"".join(edit(_lines(path))))

    return damage


def _set_row(number, text):
    return _edit_csv(lambda lines: lines[:number] + [text] + lines[number + 1 :])


def _edit_config(edit):
    def damage(d):
        path = d / "config.yaml"
        data = load(path.read_text())
        edit(data)
        path.write_text(dump(data))

    return damage


def _save(relative, write):
    def damage(d):
        write(d / relative)

    return damage


def _cut_before(text: str, key: str) -> str:
    """The lines of `text` before the first that sets `key`: a file cut at a line end (drake
    1.51 writes one simulator field more than 1.58, so a count of lines from the end would
    name another field on each)."""
    lines = text.splitlines(True)
    return "".join(lines[: next(i for i, line in enumerate(lines) if line.strip().startswith(key))])


def _replace_dir(relative):
    def damage(d):
        path = d / relative
        path.unlink()
        path.mkdir()

    return damage


def _log_arrays(edit):
    def damage(d):
        path = d / "logs" / "trial_0005.npz"
        with np.load(path) as data:
            arrays = {name: data[name] for name in data.files}
        edit(arrays)
        np.savez(path, **arrays)

    return damage


def _empty(d):
    shutil.rmtree(d)
    d.mkdir()


OK, REPAIRED = "ok", "repaired"  # exit 0; exit 0 with the rows and weights of the undamaged
# run (a resume that repairs, or one that has nothing to repair)
# (what, damage(d), {command: OK | REPAIRED | words of the one line}); commands: resume
# (mm-drake run --resume), figures, claims (also table claims). A word "{d}" is the directory.
DAMAGES = [
    (
        "csv: last line cut short",
        _edit_csv(lambda ls: ls[:-1] + [ls[-1][: len(ls[-1]) // 2]]),
        dict(resume=REPAIRED, figures=OK, claims="5 trials"),
    ),
    (
        "csv: last line without its line break",
        _edit_csv(lambda ls: ls[:-1] + [ls[-1][:-2]]),
        dict(resume=REPAIRED, figures=OK, claims="5 trials"),
    ),
    (
        "csv: header cut short",
        _edit_csv(lambda ls: [ls[0][:20]]),
        dict(resume=REPAIRED, figures=OK, claims=["no finished trial"]),
    ),
    (
        "csv: empty",
        _edit_csv(lambda ls: []),
        dict(resume=REPAIRED, figures=OK, claims=["no finished trial"]),
    ),
    (
        "csv: text in a middle row",
        _edit_csv(lambda ls: ls[:3] + [ls[3].replace(b",", b",abc", 1)] + ls[4:]),
        dict(all=["trials.csv line 4 is damaged"]),
    ),
    (
        "csv: a middle row cut short",
        _edit_csv(lambda ls: ls[:3] + [ls[3][: len(ls[3]) // 2] + b"\r\n"] + ls[4:]),
        dict(all=["trials.csv line 4 is damaged"]),
    ),
    (
        "csv: a middle row lost",
        _edit_csv(lambda ls: ls[:3] + ls[4:]),
        dict(all=["trials.csv line 4 is damaged"]),
    ),
    (
        "csv: a row twice",
        _edit_csv(lambda ls: ls[:4] + ls[3:]),
        dict(all=["trials.csv line 5 is damaged"]),
    ),
    (
        "csv: NUL bytes in a row",
        _edit_csv(lambda ls: ls[:2] + [b"\x00" * 40 + b"\r\n"] + ls[3:]),
        dict(all=["trials.csv line 3 is damaged"]),
    ),
    (
        "csv: NaN as the trial number",
        _set_row(2, b"nan" + b",1.0" * 14 + b"\r\n"),
        dict(all=["trials.csv line 3 is damaged"]),
    ),
    (
        "csv: another header",
        _edit_csv(lambda ls: [b"T" + ls[0][1:]] + ls[1:]),
        dict(all=["trials.csv line 1 is damaged"]),
    ),
    ("csv: a directory", _replace_dir("trials.csv"), dict(all=["trials.csv", "cannot read"])),
    (
        "config.yaml: not YAML",
        _save("config.yaml", lambda p: p.write_text("network: {a: [\n")),
        dict(all=["config.yaml is damaged", "YAML"]),
    ),
    (
        "config.yaml: cut inside a line",
        _save("config.yaml", lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 3])),
        dict(all=["config.yaml is damaged"]),
    ),
    (
        "config.yaml: cut at a line end",
        _save("config.yaml", lambda p: p.write_text(_cut_before(p.read_text(), "start_time:"))),
        dict(
            all=[
                "config.yaml is damaged",
                "lacks the field simulation.simulator.start_time",
            ]
        ),
    ),
    (
        "config.yaml: empty",
        _save("config.yaml", lambda p: p.write_text("")),
        dict(all=["config.yaml is damaged"]),
    ),
    (
        "config.yaml: NUL bytes",
        _save("config.yaml", lambda p: p.write_bytes(b"\x00" * 4096)),
        dict(all=["config.yaml is damaged"]),
    ),
    (
        "config.yaml: not UTF-8",
        _save("config.yaml", lambda p: p.write_bytes(b"\xff\xfe\x00a")),
        dict(all=["config.yaml is damaged", "UTF-8"]),
    ),
    (
        "config.yaml: a list",
        _save("config.yaml", lambda p: p.write_text("- 1\n")),
        dict(all=["config.yaml is damaged"]),
    ),
    (
        "config.yaml: missing",
        _save("config.yaml", pathlib.Path.unlink),
        dict(all=["config.yaml", "missing"]),
    ),
    (
        "config.yaml: a directory",
        _replace_dir("config.yaml"),
        dict(all=["config.yaml", "cannot read"]),
    ),
    (
        "config.yaml: a value out of range",
        _edit_config(lambda c: c["network"].update(learning_rate=-1.0)),
        dict(all=["config.yaml", "network.learning_rate"]),
    ),
    (
        "config.yaml: an unknown field",
        _edit_config(lambda c: c.update(colour="red")),
        dict(all=["config.yaml", "colour"]),
    ),
    (
        "weights: last trial's missing",
        _save("weights/trial_0006.npy", pathlib.Path.unlink),
        dict(resume=["weights/trial_0006.npy is missing"], figures=OK, claims=OK),
    ),
    (
        "weights: not an .npy",
        _save("weights/trial_0006.npy", lambda p: p.write_bytes(b"\x93NUMPY garbage")),
        dict(resume=["weights/trial_0006.npy is damaged"], figures=OK, claims=OK),
    ),
    (
        "weights: cut short",
        _save("weights/trial_0006.npy", lambda p: p.write_bytes(p.read_bytes()[:300])),
        dict(resume=["weights/trial_0006.npy is damaged"], figures=OK, claims=OK),
    ),
    (
        "weights: NaN",
        _save("weights/trial_0006.npy", lambda p: np.save(p, np.full(np.load(p).shape, np.nan))),
        dict(resume=["weights/trial_0006.npy is damaged"], figures=OK, claims=OK),
    ),
    (
        "weights: of another size",
        _save("weights/trial_0006.npy", lambda p: np.save(p, np.zeros(7))),
        dict(resume=["saved weights hold 7 values"], figures=OK, claims=OK),
    ),
    (
        "weights: a stray .partial",
        _save("weights/trial_0006.npy.partial", lambda p: p.write_bytes(b"half")),
        dict(resume=REPAIRED, figures=OK, claims=OK),
    ),
    (
        "log: not an .npz",
        _save("logs/trial_0005.npz", lambda p: p.write_bytes(b"PK garbage")),
        dict(all=["logs/trial_0005.npz is damaged"]),
    ),
    (
        "log: cut short",
        _save("logs/trial_0005.npz", lambda p: p.write_bytes(p.read_bytes()[:1000])),
        dict(all=["logs/trial_0005.npz is damaged"]),
    ),
    (
        "log: an .npy",
        _save(
            "logs/trial_0005.npz",
            lambda p: p.write_bytes(
                b"\x93NUMPY\x01\x00v\x00{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }"
                + b" " * 52
                + b"\n"
                + b"\x00" * 8
            ),
        ),
        dict(all=["logs/trial_0005.npz is damaged"]),
    ),
    (
        "log: the weights missing",
        _log_arrays(lambda a: a.pop("weights")),
        dict(all=["logs/trial_0005.npz is damaged", "weights"]),
    ),
    (
        "log: lambda missing (only figures read it)",
        _log_arrays(lambda a: a.pop("lambda")),
        dict(resume=REPAIRED, figures=["logs/trial_0005.npz is damaged", "lambda"], claims=OK),
    ),
    (
        "log: samples of unequal length",
        _log_arrays(lambda a: a.update(state=a["state"][:, :-3])),
        dict(all=["logs/trial_0005.npz is damaged", "state"]),
    ),
    (
        "log: text in an array",
        _log_arrays(lambda a: a.update(times=a["times"].astype(str))),
        dict(all=["logs/trial_0005.npz is damaged", "times"]),
    ),
    (
        "an empty directory",
        _empty,
        dict(
            resume=REPAIRED, figures=["config.yaml", "missing"], claims=["config.yaml", "missing"]
        ),
    ),
]


def _expectation(expected: dict, command: str):
    return expected.get(command, expected.get("all"))


def _attempt_damage(finished, tmp_path, case, command):
    base, base_claims = finished
    what, damage, expected = case
    want = _expectation(expected, command)
    d = tmp_path / f"{command}-{len(list(tmp_path.iterdir()))}"
    shutil.copytree(base, d)
    damage(d)
    before = {p: p.read_bytes() for p in d.rglob("*") if p.is_file()}
    argv = {
        "resume": ["run", *RUN, "--out", d, "--resume", "--no-figures", "--quiet"],
        "figures": ["figures", d, "--no-animation"],
        "claims": ["claims", d],
        "table": ["table", "claims", d],
    }[command]
    code, err, out = call(argv)
    if want == REPAIRED:
        if code != 0 or err:
            return f"exit {code!r}, stderr {err.strip()[-300:]!r}: no repair"
        if rows(d / "trials.csv") != rows(base / "trials.csv"):
            return "the repaired run differs from the undamaged one"
        for trial in range(1, 7):
            name = f"weights/trial_{trial:04d}.npy"
            if not np.array_equal(np.load(d / name), np.load(base / name)):
                return f"{name} differs from the undamaged run's"
        return None
    if isinstance(want, str):  # exit 0; OK or words of the output
        if code != 0 or err:
            return f"exit {code!r}, stderr {err.strip()[-300:]!r}"
        if want != OK and want not in out:
            return f"the output does not say {want!r}: {out[:200]!r}"
        if command == "claims" and want == OK and out != base_claims.replace(str(base), str(d)):
            return "claims differ from the undamaged directory's"
        return None
    problem = one_line_error(code, err, *want)
    if problem:
        return problem
    after = {p: p.read_bytes() for p in d.rglob("*") if p.is_file()}
    if after != before:
        return "a file was changed though the damage was not repaired"
    return None


@pytest.mark.parametrize("command", ["resume", "figures", "claims", "table"])
def test_damaged_results_directories(finished, tmp_path, monkeypatch, command):
    """figures: drawn but not rendered to files (save_figure stubbed: rendering is the slow
    part and reads nothing)."""
    import mm_drake.report.figures

    monkeypatch.setattr(mm_drake.report.figures, "save_figure", lambda fig, *args: [])
    if command == "table":  # table claims DIR: the claims' errors, through claims_table
        cases = [
            (what, damage, {"table": expected.get("claims", expected.get("all"))})
            for what, damage, expected in DAMAGES
            if isinstance(expected.get("claims", expected.get("all")), list)
        ]
    else:
        cases = [case for case in DAMAGES if _expectation(case[2], command) is not None]
    check_all(
        f"results dir ({command})",
        cases,
        lambda case: _attempt_damage(finished, tmp_path, case, command),
    )


def config_yaml_fields(finished) -> list:
    """Every field of the saved config.yaml, dotted, nested ones included."""
    data = load((finished[0] / "config.yaml").read_text())
    names = []

    def walk(node, prefix):
        for key, value in node.items():
            names.append(prefix + key)
            if isinstance(value, dict):
                walk(value, f"{prefix}{key}.")

    walk(data, "")
    return names


@pytest.mark.parametrize("command", ["resume", "figures", "claims"])
def test_every_field_left_out_of_a_saved_config(finished, tmp_path, command):
    """What a config.yaml cut at a line end leaves: valid YAML without some field. Loaded
    with the defaults in its place it would draw or resume another config without a word."""

    def leave_out(name):
        def edit(data):
            node, *path = [data, *name.split(".")]
            for part in path[:-1]:
                node = node[part]
            del node[path[-1]]

        return edit

    cases = [
        (
            f"config.yaml without {name}",
            _edit_config(leave_out(name)),
            {command: ["config.yaml is damaged", f"lacks the field {name}"]},
        )
        for name in config_yaml_fields(finished)
    ]
    check_all(
        f"saved config ({command})",
        cases,
        lambda case: _attempt_damage(finished, tmp_path, case, command),
    )


def test_a_directory_that_is_a_file_or_missing(tmp_path, nothing_runs):
    file = tmp_path / "a-file"
    file.write_text("x\n")
    cases = [
        ("figures FILE", ["figures", file], [str(file), "not a results directory"]),
        ("claims FILE", ["claims", file], [str(file), "not a results directory"]),
        ("table claims FILE", ["table", "claims", file], [str(file)]),
        ("figures MISSING", ["figures", tmp_path / "none"], ["none", "missing"]),
        ("claims MISSING", ["claims", tmp_path / "none"], ["none", "missing"]),
        ("resume into a file", ["run", *RUN, "--out", file, "--resume"], ["--out"]),
    ]

    def attempt(case):
        _, argv, words = case
        code, err, _ = call(argv)
        return one_line_error(code, err, *words)

    check_all("results dir (paths)", cases, attempt)
