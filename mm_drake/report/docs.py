"""The reference, generated from the code: every config field (unit, default, allowed values,
meaning), config files and their bases, the named configs and scenarios, the sweep file, the
results directory (files, CSV columns, npz keys, state order, reference layout), your own
compensator and the exit codes.

`mm-drake docs` prints it; the committed copy is docs/REFERENCE.md (regenerate:
`mm-drake docs > docs/REFERENCE.md`; tests/test_readme.py fails when it is stale).
"""

from __future__ import annotations

import dataclasses as dc
import pathlib
import re
import typing

from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from ..config.schema import (
    CONFIG_DIR,
    REMOVED_SIMULATOR_FIELDS,
    SIMULATION_ALIASES,
    Config,
    named_configs,
)
from ..core.checks import range_text
from ..core.layout import PAPER, network_input_layout, reference_layout

REFERENCE_PATH = pathlib.Path(__file__).parents[2] / "docs" / "REFERENCE.md"  # in the repository

# Drake's SimulatorConfig fields as the config checks them (config._check_simulator).
SIMULATOR_FIELDS = {
    "integration_scheme": (
        "",
        "one of " + ", ".join(GetIntegrationSchemes()),
        "Drake's integrator (alias: simulation.integration_scheme)",
    ),
    "max_step_size": (
        "s",
        "in (0, 0.05]",
        "the fixed step, or the largest with error control (alias: simulation.step)",
    ),
    "accuracy": ("", "in (0, 1]", "the target accuracy with use_error_control"),
    "use_error_control": ("", "", "false: fixed steps of max_step_size"),
    "start_time": ("s", "0", "every trial starts at 0"),
    "target_realtime_rate": ("", ">= 0", "0: as fast as possible"),
    "publish_every_time_step": (
        "",
        "false with drake 1.58 and later",
        "Drake's forced publish at every step (drake 1.51; a later drake has none and "
        "takes only false)",
    ),
}

# logs/trial_NNNN.npz: key -> (shape, meaning); sizes n joints, m constraints, k independent.
NPZ_KEYS = {
    "times": ("(samples,)", "sample times within the trial, s (every simulation.publish_period)"),
    "state": ("(2 n, samples)", "the true (q, qdot) of the plant, rad and rad/s, joint order"),
    "tips": (
        "(2, samples)",
        "the held object's reference point (x, y), m (the paper's: the common tip)",
    ),
    "lambda": ("(m, samples)", "the constraint forces, N (N m for moments)"),
    "lambda_desired": ("(m, samples)", "lambda^d"),
    "q2_desired": ("(k, samples)", "q2^d, rad"),
    "delta_v": ("(n, samples)", "the control error Delta_v of eq. (7), rad/s^2, x order"),
    "residual": ("(1, samples)", "the constraint residual |phi| (m, rad)"),
    "v": ("(n, samples)", "the compensator's output, rad/s^2, x order (with a compensator)"),
    "weights": (
        "(size, samples)",
        "the compensator's `weights` output (the network's Theta, "
        "(V, W) of the adaptive network), where it has one",
    ),
}
DIVERGED_KEYS = {
    "stop_time": ("()", "when the trial stopped, s"),
    "reason": ("()", "why (a string)"),
}


def markdown(doc: str, skip_first: bool = True) -> str:
    """A docstring as markdown: its paragraphs (the first, the summary, left out with
    skip_first), indented blocks as fenced code, a `.. pydrake_system::` directive dropped."""
    paragraphs = doc.strip("\n").split("\n\n")
    if skip_first:
        paragraphs = paragraphs[1:]
    out = []
    for block in paragraphs:
        lines = [line for line in block.splitlines() if line.strip() != ".. pydrake_system::"]
        if not lines:
            continue
        if all(line.startswith("    ") or not line.strip() for line in lines):
            out.append("```\n" + "\n".join(line[4:] for line in lines) + "\n```")
        else:
            out.append("\n".join(lines))
    return "\n\n".join(out)


def config_summary(name: str) -> str:
    """The first sentence of a named config's leading comment."""
    lines = []
    for line in (CONFIG_DIR / f"{name}.yaml").read_text().splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("# ").strip())
    return re.split(r"\.\s+(?=[A-Z])", " ".join(lines))[0].rstrip(".")


def _type_name(kind) -> str:
    origin = typing.get_origin(kind)
    if origin is list:
        return f"list of {typing.get_args(kind)[0].__name__}"
    if origin is dict:
        return f"map of str to {typing.get_args(kind)[1].__name__}"
    return kind.__name__


def _yaml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"'{value}'" if value == "" else value
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_yaml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_yaml_value(v) for v in value) + "]"
    return str(value)


def _allowed(meta: dict) -> str:
    parts = []
    if meta.get("choices"):
        parts.append("one of " + ", ".join(meta["choices"]))
    bounds = range_text(
        meta.get("low"), meta.get("high"), meta.get("low_open", False), meta.get("high_open", False)
    )
    if bounds:
        parts.append(bounds)
    size = meta.get("size")
    if size is not None:
        parts.append(
            f"{size} values"
            if isinstance(size, int)
            else f"one per {_singular(size)}" + ("" if size == "layers" else " (from the system)")
        )
    return "; ".join(parts)


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def config_fields() -> str:
    """Markdown tables of every field of Config, section by section."""
    default = Config()
    top, sections = [], []
    hints = typing.get_type_hints(Config)
    for field in dc.fields(Config):
        value = getattr(default, field.name)
        if dc.is_dataclass(value):
            sections.append((field.name, hints[field.name], value))
        else:
            top.append((field.name, hints[field.name], value, field.metadata))
    header = ["| key | type | unit | default | allowed | meaning |", "|---|---|---|---|---|---|"]
    lines = ["### Top level", "", *header]
    lines.append(
        "| base | str | | (none: the defaults, = paper) | a named config or a YAML "
        "file (relative to this file) | in a config file only: the config it builds "
        "on |"
    )
    for name, kind, value, meta in top:
        lines.append(_row(name, kind, value, meta))
    for section, schema, value in sections:
        doc = (schema.__doc__ or "").strip().splitlines()[0]
        lines += ["", f"### `{section}`: {doc}", "", *header]
        section_hints = typing.get_type_hints(schema)
        for field in dc.fields(schema):
            entry = getattr(value, field.name)
            if isinstance(entry, SimulatorConfig):
                lines.append(
                    f"| {section}.{field.name} | Drake SimulatorConfig | | | | "
                    f"{_cell(field.metadata.get('doc', ''))} |"
                )
                fields = {
                    sub.name: (sub.type, getattr(entry, sub.name)) for sub in entry.__fields__
                }
                for name, only in REMOVED_SIMULATOR_FIELDS.items():  # the same on every drake
                    fields.setdefault(name, (type(only), only))
                for name, (kind, shown) in fields.items():
                    unit, allowed, meaning = SIMULATOR_FIELDS[name]
                    lines.append(
                        f"| {section}.{field.name}.{name} | {kind.__name__} | "
                        f"{unit} | {_yaml_value(shown)} | "
                        f"{_cell(allowed)} | {_cell(meaning)} |"
                    )
                continue
            lines.append(
                _row(f"{section}.{field.name}", section_hints[field.name], entry, field.metadata)
            )
        if schema is type(default.simulation):
            aliases = ", ".join(
                f"`{section}.{a}` = `{section}.simulator.{f}`"
                for a, f in SIMULATION_ALIASES.items()
            )
            lines += ["", f"Aliases: {aliases}."]
    return "\n".join(lines)


def _row(name, kind, value, meta) -> str:
    return (
        f"| {name} | {_type_name(kind)} | {_cell(meta.get('unit', ''))} | "
        f"{_cell(_yaml_value(value))} | {_cell(_allowed(meta))} | "
        f"{_cell(meta.get('doc', ''))} |"
    )


def _named_configs() -> str:
    return "\n".join(f"- `{name}`: {config_summary(name)}." for name in named_configs())


def _scenarios() -> str:
    from ..config.scenarios import SCENARIOS, scenario_overrides

    lines = []
    for name, (what, _) in SCENARIOS.items():
        overrides = " ".join(f"`{o}`" for o in scenario_overrides(name)) or "(none)"
        lines.append(f"- `{name}`: {what}. The paper's pair: {overrides}")
    return "\n".join(lines)


def results_directory() -> str:
    from ..experiment import results
    from ..experiment.results import CSV_COLUMNS

    results_doc = results.__doc__
    from ..teams.planar import PAPER_TEAM

    team = PAPER_TEAM
    n, m, k = PAPER.joints, PAPER.constraints, PAPER.independent
    names = list(team.joint_names)
    state = names + [f"{q}dot" for q in names]
    layout = reference_layout(PAPER)
    q2 = [names[j] for j in team.independent]
    entries = [""] * PAPER.reference
    for index, name in zip(range(*layout.q2.indices(PAPER.reference)), q2):
        entries[index] = f"{name}^d"
    for index, name in zip(range(*layout.q2dot.indices(PAPER.reference)), q2):
        entries[index] = f"{name}dot^d"
    for index, name in zip(range(*layout.q2ddot.indices(PAPER.reference)), q2):
        entries[index] = f"{name}ddot^d"
    for i, index in enumerate(range(*layout.lambda_.indices(PAPER.reference))):
        entries[index] = f"lambda{i + 1}^d"
    z = network_input_layout(PAPER)
    z_names = [""] * PAPER.network_inputs
    for part, suffix in ((z.q2, ""), (z.q2dot, "dot"), (z.q2ddot, "ddot")):
        for index, name in zip(range(*part.indices(PAPER.network_inputs)), q2):
            z_names[index] = f"{name}{suffix}"
    x_order = [names[j] for j in (*team.dependent, *team.independent)]
    files = "\n".join(line[2:] for line in results_doc.split("\n\n")[1].splitlines())
    lines = [
        "```",
        files,
        "```",
        "",
        "plus `claims.md` (the claims measured: `mm-drake claims DIR`), `figures/` (PNG and SVG "
        "of the paper's figures; with `--animation` `arms_trial_NNNN.gif` of the first and last "
        "logged trial and a Meshcat recording `trial_NNNN.html` of every logged trial) and, "
        "after a divergence, `logs/diverged_trial_NNNN.npz`: the diverging trial's log up to "
        "the stop (the keys below and "
        + ", ".join(f"`{key}` {shape}: {what}" for key, (shape, what) in DIVERGED_KEYS.items())
        + ").",
        "",
        f"**trials.csv**, one row per finished trial (the paper's pair: n = {n} joints, m = {m} "
        f"constraints, k = {k} independent joints; a team has one position_error_q2I per "
        f"independent joint and one force_error_lambdaJ per constraint): "
        + ", ".join(f"`{c}`" for c in CSV_COLUMNS)
        + ". mu is the L2 norm over the trial of "
        "Delta_v (rad s^-2 s^0.5); position_error of q2^d - q2 (rad s^0.5), force_error of "
        "lambda^d - lambda (N s^0.5); peak_position_error_deg the largest |q2^d - q2| (deg); "
        "weight_norm the 2-norm of what the compensator learned at the trial's end, "
        "max_weight_change the largest change of one of its entries within the trial; "
        "peak_residual the largest constraint residual; wall_time s. A real loop that "
        "saturates at the effort limits (loop.saturation, docs/LOOP.md) adds, before "
        "wall_time, `time_at_limit` (s: the longest any joint's commanded torque spent at or "
        "beyond its limit in the trial) and `time_at_limit_j1` .. `time_at_limit_jN` (each "
        "joint's, in the team's joint order).",
        "",
        "**logs/trial_NNNN.npz** (numpy `np.load`), for the trials in `keep_logs` and the last:",
        "",
        "| key | shape | meaning |",
        "|---|---|---|",
        *(f"| {key} | {shape} | {_cell(what)} |" for key, (shape, what) in NPZ_KEYS.items()),
        "",
        f"**State order** (`state`, the plant's and the compensator's `state` input): "
        f"(q, qdot) in joint order, {', '.join(state)} for the paper's pair (team: "
        "`config.team().joint_names`).",
        "",
        f"**x order** (`delta_v`, `v`): the m dependent joints first, then the k independent "
        f"ones: {', '.join(x_order)} for the paper's pair (mm_drake.chain.closed_chain).",
        "",
        f"**Reference layout** (the `reference` port, {PAPER.reference} entries for the paper's "
        f"pair, 3 k + m in general: mm_drake.core.layout.reference_layout): "
        + ", ".join(f"{i}: {e}" for i, e in enumerate(entries))
        + ".",
        "",
        "**Network input** Z (3 k): "
        + ", ".join(f"{i}: {e}" for i, e in enumerate(z_names))
        + " (normalised with `network.normalize_inputs`).",
        "",
        "**OUT of a sweep**: `tasks/NAME/` (a results directory per task), `sweep.csv` (every "
        "trial of every task: task, variant, scenario, the swept keys, trial, mu, "
        "position_error, force_error), `summary.csv` (one row per task: task, variant, "
        "scenario, status, reason, trials, wall_time, the swept keys, then METRIC_first, "
        "METRIC_last, METRIC_half_at for mu, position_error, force_error, and mu_rises) and "
        "`figures/`.",
    ]
    return "\n".join(lines)


def reference() -> str:
    """The whole reference as markdown."""
    from ..core.exits import EXIT_CODES, SEEDS
    from ..experiment import sweep
    from ..systems import custom

    sections = [
        "# mm_drake reference",
        "",
        "Generated from the code by `mm-drake docs` (mm_drake/report/docs.py); do not edit: a test "
        "fails when this file is stale. The README is the introduction.",
        "",
        "## Config files",
        "",
        "A config is built in layers: the defaults (`Config()`, which are the paper's literal "
        "settings, the named config `paper`), then the file's bases in turn, then the file, "
        "then each `--set key.path=value` (and `--scenario NAME`'s overrides before them, "
        "`--trials N` and `--seed S` after). A file starts from another with `base: NAME` (a "
        "named config) or `base: other.yaml` (relative to the file); a file without `base:` "
        "starts from the defaults, i.e. from `paper` (which learns nothing: start from "
        "`working` to learn). Every layer is checked before it is applied: an unknown field, "
        "a wrong type, a value out of range or a size that does not fit the system is one "
        "line naming the field, the value and what is allowed (exit code 2). `mm-drake config "
        "NAME_OR_YAML [--set ...]` prints the result. `--seed S` sets "
        + ", ".join(f"`{key}`" for key in SEEDS)
        + ".",
        "",
        'Sizes: lists marked "one per joint / constraint / independent" have n, m or k '
        "entries for the config's `system` (the paper's pair: 5, 3, 2).",
        "",
        config_fields(),
        "",
        "## Named configs",
        "",
        _named_configs(),
        "",
        "## Named scenarios",
        "",
        "`mm-drake run --scenario NAME` (before `--set`); in a sweep file `scenarios: [NAME, "
        "...]` (crossed with every variant) or a variant's own `scenario: NAME`. Lists are "
        "sized from the system.",
        "",
        _scenarios(),
        "",
        "## The sweep file",
        "",
        "`mm-drake sweep SWEEP.yaml --out DIR` (`--check`: load and resolve every task's config, "
        "run nothing).",
        "",
        markdown(sweep.__doc__),
        "",
        "## The results directory",
        "",
        results_directory(),
        "",
        "## Your own compensator",
        "",
        markdown(custom.__doc__),
        "",
        "## Exit codes",
        "",
        "```",
        EXIT_CODES.split("\n", 1)[1],
        "```",
        "",
    ]
    return "\n".join(sections)


def _singular(size: str) -> str:
    """'layer' for 'layers', 'joint' for 'joints', ..."""
    return size[:-1] if size.endswith("s") else size
