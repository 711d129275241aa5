"""The results directory of a run: written as each trial finishes, read back, resumed.

  trials.csv              one row per finished trial (csv_columns), appended and synced per trial
  config.yaml             the fully resolved config, every field (read back: read_saved_config),
                          after its provenance section (mm_drake.experiment.provenance: the digests
                          of
                          the description, model files and factory source, the version)
  description.yaml        a copy of the team description the run used (not for system: paper)
  run.lock                held by the one process writing the directory (mm_drake.core.out_dir)
  weights/trial_NNNN.npy  what the compensator learned (Theta, the ILC table), end of every trial
  logs/trial_NNNN.npz     full logs of the kept trials (config.keep_logs and the last)
  tasks.csv               a task family's plan: every trial's phase and task (tasks_csv_text)
  transfer.csv            its held-out trials against the uncompensated loop on the same tasks
                          (mm_drake.experiment.transfer), once every trial is finished

A trial's weights and log reach the disk (synced and renamed) before its CSV row, so a row
means the trial is complete; config.yaml is written the same way. What reads the directory
back raises ResultsError, one line naming the file (and line) and the damage, on anything not
as written here; the one damage repaired is a last CSV line cut short (repair_trials_csv).
Reading runs no code: a config naming a factory (baseline.kind: custom) is read without
importing it (mm_drake.core.factories). Every write goes through mm_drake.core.out_dir: no link
inside
the directory is followed, and one process writes it at a time.
"""

from __future__ import annotations

import csv
import dataclasses as dc
import io
import math
import os
import pathlib
import re
import tokenize
import zipfile
import zlib

import numpy as np
import yaml

from ..config.schema import Config, ConfigError, apply_layer, field_types, read_yaml
from ..core.out_dir import (
    ResultsError,
    make_folder,
    open_for_writing,
    refuse_links,
    refuse_links_in,
    writer,
)
from . import provenance

__all__ = ["ResultsError", "writer"]  # defined in mm_drake.core.out_dir, used from here


def csv_columns(independent: int = 2, constraints: int = 3, limited: int = 0) -> tuple:
    """The columns of trials.csv for k independent joints and m constraints: the errors in total
    and per component (position_error_q21.., force_error_lambda1..); with `limited` joints (a
    real loop that saturates at the effort limits, docs/LOOP.md) the time at the limits, the
    longest (time_at_limit) and each joint's (time_at_limit_j1..)."""
    limits = ("time_at_limit", *(f"time_at_limit_j{i}" for i in range(1, limited + 1)))
    return (
        "trial",
        "mu",
        "position_error",
        "force_error",
        *(f"position_error_q2{i}" for i in range(1, independent + 1)),
        *(f"force_error_lambda{i}" for i in range(1, constraints + 1)),
        "peak_position_error_deg",
        "peak_force_error",
        "weight_norm",
        "max_weight_change",
        "peak_residual",
        *(limits if limited else ()),
        "wall_time",
    )


def config_columns(config: Config) -> tuple:
    """The trials.csv columns of `config`'s runs."""
    from ..config.loop import effort_limits

    team = config.team()
    sizes = team.sizes
    limited = sizes.joints if effort_limits(config, team) is not None else 0
    return csv_columns(sizes.independent, sizes.constraints, limited)


CSV_COLUMNS = csv_columns()  # the paper's pair


def read_trials_csv(path) -> list[dict]:
    """The finished trials of a trials.csv, as ResultsDirectory.record writes them. A last line
    without its line break (a write that a power loss or a full disk cut short) is not a
    finished trial and is left out (a resume cuts it off the file: repair_trials_csv); any
    other damage raises ResultsError naming the line."""
    path = pathlib.Path(path)
    if not path.exists():
        return []
    try:
        data = path.read_bytes()
    except OSError as error:
        raise ResultsError(f"{path}: cannot read it: {error.strerror}") from None
    data = data[: data.rfind(b"\n") + 1]  # whole lines only
    text = io.StringIO(data.decode(errors="replace"), newline="")
    header = next(csv.reader(text), None)
    if header is None:
        return []
    columns = _columns_of(header)
    text.seek(0)
    rows = []
    _check_lines(path, text, columns, rows)
    return rows


def _columns_of(header) -> tuple:
    """The csv_columns a header names (the sizes counted from it), or the paper's."""
    independent = sum(1 for name in header if re.fullmatch(r"position_error_q2\d+", name))
    constraints = sum(1 for name in header if re.fullmatch(r"force_error_lambda\d+", name))
    limited = sum(1 for name in header if re.fullmatch(r"time_at_limit_j\d+", name))
    if not (independent and constraints):
        return CSV_COLUMNS
    return csv_columns(independent, constraints, limited)


def _check_lines(path, handle, columns, rows=None) -> None:
    """Every line of an open trials.csv as the CSV writer writes it (the header `columns`, then
    trial 1, 2, ... and numbers), else ResultsError naming the first damaged line; the rows are
    appended to `rows` (dicts) when given."""
    lines = csv.reader(handle)
    damaged = None
    try:
        for values in lines:
            if not _whole_line(lines.line_num, values, columns):
                damaged = (lines.line_num, values)
                break
            if rows is not None and lines.line_num > 1:
                rows.append(
                    {k: (int(v) if k == "trial" else float(v)) for k, v in zip(columns, values)}
                )
    except csv.Error as error:  # e.g. a line over the field size limit
        damaged = (lines.line_num + 1, [str(error)])
    if damaged is None:
        return
    number, values = damaged
    want = (
        "the header " + ",".join(columns)
        if number == 1
        else f"trial {number - 1} and {len(columns) - 1} more numbers (mu and the errors finite)"
    )
    raise ResultsError(
        f"{path} line {number} is damaged: want {want}, got {','.join(values)[:60]!r}"
    )


# The arrays of every logs/trial_NNNN.npz (TrialLog.arrays; v and weights where there is a
# compensator), samples along the last axis.
LOG_ARRAYS = (
    "times",
    "state",
    "tips",
    "lambda",
    "lambda_desired",
    "q2_desired",
    "delta_v",
    "residual",
)


# What numpy's .npy header parser raises on a damaged header besides ValueError: on Python 3.12
# and later its tokenizer's TokenError (e.g. NUL bytes in the header) and SyntaxError.
NPY_HEADER = (tokenize.TokenError, SyntaxError)


def load_log(path, required=LOG_ARRAYS) -> dict:
    """The arrays of a logs/trial_NNNN.npz; ResultsError when it is not an archive of numeric
    arrays sampled at its `times`, or lacks one of `required`."""
    path = pathlib.Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise ValueError("an .npy array, not an .npz archive")
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error, *NPY_HEADER) as error:
        raise ResultsError(
            f"{path} is damaged: not a log written by mm-drake run "
            f"({' '.join(str(error).split())[:80]})"
        ) from None
    missing = [name for name in ("times", *required) if name not in arrays]
    if missing:
        raise ResultsError(f"{path} is damaged: it lacks the arrays {', '.join(missing)}")
    samples = arrays["times"].shape
    for name, array in arrays.items():
        if (
            array.dtype.kind not in "fiu"
            or array.ndim < 1
            or array.shape[-1:] != samples
            or (name == "times" and array.ndim != 1)
        ):
            raise ResultsError(
                f"{path} is damaged: {name} has shape {array.shape} and dtype "
                f"{array.dtype}, want {samples[0] if samples else 0} samples "
                "of numbers along the last axis"
            )
    return arrays


# ---- the kept logs, as the recordings read them (mm_drake.viewer.meshcat_scene)


def kept_logs(results_dir) -> dict[int, pathlib.Path]:
    """The kept trials' logs: {trial: results_dir/logs/trial_NNNN.npz}, in trial order."""
    found = {}
    for path in sorted((pathlib.Path(results_dir) / "logs").glob("trial_*.npz")):
        if match := re.fullmatch(r"trial_(\d+)\.npz", path.name):
            found[int(match.group(1))] = path
    return dict(sorted(found.items()))


def read_log(path) -> dict:
    """The arrays of a kept log (load_log) whatever its compensator: what a recording draws
    (times, state, lambda, lambda_desired, q2_desired) is checked by the drawing."""
    return load_log(path, required=())


def read_saved_config(path) -> Config:
    """The config.yaml of a results directory (the whole config as Config.to_yaml wrote it),
    validated, its `system` the description copy kept in the directory (so it reads from any
    working directory); ResultsError naming what is wrong: missing, unreadable, not YAML, a
    field missing (a write cut short), a value that no longer passes the checks. A factory it
    names is not imported (its file need not exist)."""
    return read_saved(path)[0]


def read_saved(path) -> tuple[Config, dict]:
    """(the config as read_saved_config reads it, its provenance section)."""
    path = pathlib.Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ResultsError(
            f"{path}: missing; not a results directory written by mm-drake run"
        ) from None
    except OSError as error:
        raise ResultsError(f"{path}: cannot read it: {error.strerror}") from None
    except UnicodeDecodeError:
        raise ResultsError(f"{path} is damaged: not UTF-8 text") from None
    try:
        data = read_yaml(text, "the file")
    except ConfigError as error:
        raise ResultsError(f"{path} is damaged: {error}") from None
    if not isinstance(data, dict):
        raise ResultsError(
            f"{path} is damaged: it holds {type(data).__name__}, not the config's mapping of fields"
        )
    section = data.pop(provenance.SECTION, None)
    missing = _missing_field(Config, data, "") or provenance.check_section(section)
    if missing:
        raise ResultsError(
            f"{path} is damaged: it lacks the field {missing} (every field is written; cut "
            f"short? or written by an mm_drake before the field existed"
            + (
                f": its default, {_default_text(missing)}, is what such runs did)"
                if not missing.startswith(provenance.SECTION)
                else ")"
            )
        )
    if section["description"] is not None:
        copy = path.parent.resolve() / section["description"]["copy"]
        if not copy.is_file():
            raise ResultsError(f"{copy}: missing; the run's description is kept there")
        data["system"] = str(copy)
    try:
        config = apply_layer(Config(), data).validate()
    except ConfigError as error:
        raise ResultsError(f"{path}: {error}") from None
    return config, section


def _default_text(dotted: str) -> str:
    """The default of a Config field as YAML would write it (`network.leakage` -> 0.0)."""
    value = Config()
    for name in dotted.split("."):
        value = getattr(value, name, None)
    try:
        text = yaml.safe_dump(value, default_flow_style=True)
    except yaml.YAMLError:  # a section (Drake's SimulatorConfig among them)
        return "its section's defaults"
    return text.removesuffix("\n").removesuffix("\n...")


def _missing_field(schema, data, prefix: str) -> str | None:
    """The first field of `schema` (recursively) that the mapping `data` lacks."""
    for name, kind in field_types(schema).items():
        if name not in data:
            return prefix + name
        if isinstance(data[name], dict) and (
            hasattr(kind, "__dataclass_fields__") or hasattr(kind, "__fields__")
        ):
            missing = _missing_field(kind, data[name], f"{prefix}{name}.")
            if missing:
                return missing
    return None


class ResultsDirectory:
    def __init__(self, root, columns=CSV_COLUMNS):
        self.root = pathlib.Path(root)
        self.csv = self.root / "trials.csv"
        self.config_path = self.root / "config.yaml"
        self.columns = tuple(columns)

    def weights_path(self, trial: int) -> pathlib.Path:
        return self.root / "weights" / f"trial_{trial:04d}.npy"

    def log_path(self, trial: int) -> pathlib.Path:
        return self.root / "logs" / f"trial_{trial:04d}.npz"

    def start(
        self, config: Config, resume: bool, origin: str = "", accept_changed: bool = False
    ) -> int:
        """Prepares the directory; returns the number of trials already finished. A fresh
        start records where the config came from (`origin`) and the digests of its inputs
        (mm_drake.experiment.provenance) and clears what an earlier run left (`leftovers`); a resume
        refuses another config, and inputs changed since the run unless `accept_changed`."""
        self.columns = config_columns(config)
        if self.root.exists() and not self.root.is_dir():
            raise ResultsError(f"--out: {self.root} is a file, not a directory")
        self.refuse_links()
        if resume and self.csv.exists():
            return self._resume(config, accept_changed)
        if self.csv.exists() and read_trials_csv(self.csv):
            raise ResultsError(
                f"{self.csv} already holds trials: pass --resume to continue "
                "that run, or choose another --out directory"
            )
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            for path in leftovers(self.root):
                refuse_links(self.root, path).unlink()
            self.save_config(config, origin or "given from Python")
            self.save_tasks(config)
            with open_for_writing(self.root, self.csv, "wb") as handle:
                handle.write((",".join(self.columns) + "\r\n").encode())
        except OSError as error:
            raise ResultsError(
                f"--out: cannot write {error.filename or self.root}: {error.strerror}"
            ) from None
        return 0

    def save_tasks(self, config: Config) -> None:
        """tasks.csv, the task of every trial (a task family's: resolve(config).tasks)."""
        path = self.root / TASKS_CSV
        if config.tasks.kind == "fixed":
            return
        text = tasks_csv_text(config)
        atomic_save(path, lambda f: f.write(text.encode()), self.root)

    def check_tasks(self, config: Config) -> None:
        """On resume: the trials tasks.csv lists ran the tasks (and phases) this config draws
        for them, to the digit; then tasks.csv is written for the config's trials (a run
        extended with --trials lists its new trials too)."""
        path = self.root / TASKS_CSV
        if config.tasks.kind == "fixed":
            return
        if not path.is_file():
            raise ResultsError(f"--resume: {path} is missing (the run's task family's plan)")
        written, drawn = path.read_text().splitlines(), tasks_csv_text(config).splitlines()
        for line, (a, b) in enumerate(zip(written, drawn), start=1):
            if a != b:
                raise ResultsError(
                    f"--resume: {path} line {line}: not the task and phase this config draws "
                    "for that trial (the file edited, another version's draw, or another "
                    "--trials that moves the held-out trials); resume into a new --out"
                )
        self.save_tasks(config)

    def refuse_links(self) -> None:
        """Before anything is run or written: no link where a run writes (ResultsError)."""
        if not self.root.is_dir():
            return
        for name in (
            "config.yaml",
            "trials.csv",
            TASKS_CSV,
            provenance.COPY_NAME,
            "weights",
            "logs",
        ):
            refuse_links(self.root, self.root / name)
        for folder in ("weights", "logs"):
            refuse_links_in(self.root, self.root / folder)
        for path in sorted(self.root.glob("*.partial")):
            refuse_links(self.root, path)

    def _save_config(self, config: Config, section: dict) -> None:
        text = provenance.to_yaml(section) + config.to_yaml()
        atomic_save(self.config_path, lambda f: f.write(text.encode()), self.root)

    def save_config(self, config: Config, origin: str = "given from Python") -> None:
        """config.yaml (and description.yaml) as a fresh run of `config` writes them."""
        section, copy = provenance.record(config, origin)
        if copy is not None:
            atomic_save(self.root / provenance.COPY_NAME, lambda f: f.write(copy), self.root)
        self._save_config(config, section)

    def _resume(self, config: Config, accept_changed: bool) -> int:
        try:
            saved, section = read_saved(self.config_path)
        except ResultsError as error:
            raise ResultsError(
                f"--resume: {error}; cannot tell whether {self.csv.name} "
                "is this config's: use a new --out directory"
            ) from None
        changes = check_resume(self.root, saved, section, config, accept_changed)
        try:
            repair_trials_csv(self.csv, self.columns, self.root)
        except ResultsError as error:
            raise ResultsError(f"--resume: {error}; resume into a new --out") from None
        self.check_tasks(config)
        rows = read_trials_csv(self.csv)
        done = rows[-1]["trial"] if rows else 0
        if done > config.trials:
            raise ResultsError(
                f"--trials {config.trials}: the run in {self.root} already has {done} "
                "finished trials; extend it with a larger --trials"
            )
        if changes:  # accepted: the record says what the trials from here were made from
            section, copy = provenance.refresh(section, config)
            if copy is not None:
                atomic_save(self.root / provenance.COPY_NAME, lambda f: f.write(copy), self.root)
        raw = read_yaml(self.config_path.read_text(), "the file")
        self._save_config(dc.replace(config, system=raw["system"]), section)
        learns = config.network.enabled or config.baseline.kind != "none"
        if done and learns and not self.weights_path(done).exists():
            raise ResultsError(f"--resume: {self.weights_path(done)} is missing")
        self.initial_weights(done)  # whole, else ResultsError
        self.last_row = rows[-1] if rows else None
        return done

    def check_weights(self, done: int, theta) -> None:
        """weights/trial_NNNN.npy of the last finished trial is the one that trial wrote: its
        norm is the row's weight_norm (bit for bit: the same numbers, the same sum)."""
        row = getattr(self, "last_row", None)
        if row is None or theta is None or row["trial"] != done:
            return
        norm = float(np.linalg.norm(theta))
        if norm != row["weight_norm"]:
            raise ResultsError(
                f"--resume: {self.weights_path(done)} is not what trial {done} wrote: its norm "
                f"{norm!r} is not the weight_norm {row['weight_norm']!r} of its row in "
                f"{self.csv.name} (another trial's weights?); resume into a new --out"
            )

    def initial_weights(self, done: int) -> np.ndarray | None:
        """What the compensator had learned after trial `done` (a 1-D array of finite numbers),
        None when nothing was saved (no compensator); ResultsError when it is damaged."""
        path = self.weights_path(done)
        if not done or not path.exists():
            return None
        try:
            theta = np.load(path, allow_pickle=False)
        except (OSError, ValueError, EOFError, *NPY_HEADER) as error:
            raise ResultsError(
                f"--resume: {path} is damaged: not a NumPy array "
                f"({' '.join(str(error).split())[:80]})"
            ) from None
        if theta.ndim != 1 or theta.dtype.kind != "f" or not np.isfinite(theta).all():
            raise ResultsError(
                f"--resume: {path} is damaged: want a 1-D array of finite "
                f"numbers, got shape {theta.shape}, dtype {theta.dtype}"
            )
        return theta

    def record(self, row: dict, theta, arrays: dict | None) -> None:
        """Writes the trial's weights and log (`arrays`, saved as logs/trial_NNNN.npz) first,
        then its row: a row means the trial is complete."""
        trial = row["trial"]
        if theta is not None:
            atomic_save(self.weights_path(trial), lambda f: np.save(f, theta), self.root)
        if arrays is not None:
            atomic_save(self.log_path(trial), lambda f: np.savez_compressed(f, **arrays), self.root)
        try:
            with open_for_writing(self.root, self.csv, "a", newline="") as handle:
                csv.writer(handle).writerow([_format(row[c]) for c in self.columns])
                handle.flush()
                os.fsync(handle.fileno())
        except OSError as error:  # a row cut short is cut back by repair_trials_csv on resume
            if error.filename is None:
                error.filename = str(self.csv)
            raise


TASKS_CSV = "tasks.csv"


def tasks_csv_text(config: Config) -> str:
    """tasks.csv of a task family: one row per trial (config.tasks.TaskPlan.rows), numbers in
    full (repr)."""
    from ..config.resolve import resolve

    rows = resolve(config).tasks.rows()
    lines = [",".join(rows[0])]
    for row in rows:
        lines.append(",".join(v if isinstance(v, str) else repr(v) for v in row.values()))
    return "\r\n".join(lines) + "\r\n"


def read_tasks_csv(root) -> list[dict] | None:
    """tasks.csv of a results directory as rows (numbers as floats, trial and task as ints),
    None where the run had a fixed task; ResultsError when it is not as written."""
    path = pathlib.Path(root) / TASKS_CSV
    if not path.is_file():
        return None
    rows = []
    with open(path, newline="") as handle:
        for number, row in enumerate(csv.DictReader(handle), start=2):
            try:
                rows.append(
                    {
                        k: (v if k == "phase" else int(v) if k in ("trial", "task") else float(v))
                        for k, v in row.items()
                    }
                )
            except (TypeError, ValueError):
                raise ResultsError(f"{path} line {number}: not a row of numbers") from None
            if rows[-1]["phase"] not in ("train", "held_out"):
                raise ResultsError(
                    f"{path} line {number}: phase must be train or held_out, "
                    f"got {rows[-1]['phase']!r}"
                )
    return rows


# What a run writes, as globs in a results directory: a fresh run clears these (`leftovers`).
OWNED = (
    "claims.md",
    TASKS_CSV,
    "transfer.csv",  # mm_drake.experiment.transfer
    "*.partial",
    "weights/trial_*.npy",
    "weights/*.partial",
    "logs/trial_*.npz",
    "logs/diverged_trial_*.npz",
    "logs/*.partial",
    "figures/*.png",
    "figures/*.svg",
    "figures/*.gif",
    "figures/*.html",
    "figures/*.partial",
)


def leftovers(root) -> list[pathlib.Path]:
    """What an earlier run left in a directory (files of the kinds a run writes, OWNED) that a
    fresh run into it clears; config.yaml, trials.csv and description.yaml it writes anew."""
    root = pathlib.Path(root)
    if not root.is_dir():
        return []
    found = {path for pattern in OWNED for path in root.glob(pattern)}
    return sorted(path for path in found if path.is_file() or path.is_symlink())


def _differences(saved: Config, config: Config, section: dict) -> str:
    """The first fields in which a saved config and the one given differ, as 'field: saved
    here, given' phrases."""

    def flat(value, prefix=""):
        if isinstance(value, dict):
            return {k: v for key in value for k, v in flat(value[key], f"{prefix}{key}.").items()}
        return {prefix.rstrip("."): value}

    here = flat(yaml.safe_load(saved.to_yaml()))
    given = flat(yaml.safe_load(config.to_yaml()))
    names = [name for name in {**here, **given} if here.get(name) != given.get(name)]
    described = section.get("description")
    if described and "system" in names:  # the copy stands for the description it was made of
        here["system"] = described["source"]
        if str(provenance.description_source(config)) == described["source"]:
            here["system"] = given["system"] = "the description as it was at the start"
            given["system"] = f"{described['source']} changed since"
    shown = [f"{name}: {here.get(name)!r} here, {given.get(name)!r} given" for name in names[:3]]
    return "; ".join(shown) + (f" (and {len(names) - 3} more)" if len(names) > 3 else "")


def repair_trials_csv(path, columns=CSV_COLUMNS, root=None) -> bool:
    """Checks a trials.csv before a resume appends to it. A last write cut short (power loss, a
    full disk: the file does not end in a line break) is repaired: the file is cut back to its
    last whole line (the header rewritten if it was cut), so resume reruns that trial from the
    weights written before the last whole row. Other damage (a header of other columns, a row
    that is not the next trial's number and all numbers) raises ResultsError naming the line.
    Returns whether it cut anything (`root`: the results directory, where no link is
    followed; default the file's folder)."""
    path = pathlib.Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise ResultsError(f"{path}: cannot read it: {error.strerror}") from None
    cut = not data.endswith(b"\n")
    if cut:
        keep = data.rfind(b"\n") + 1
        with open_for_writing(path.parent if root is None else root, path, "r+b") as handle:
            handle.truncate(keep)
            if keep == 0:
                handle.write((",".join(columns) + "\r\n").encode())
            handle.flush()
            os.fsync(handle.fileno())
    with path.open(newline="", errors="replace") as handle:
        _check_lines(path, handle, columns)
    return cut


def _whole_line(number: int, values: list, columns) -> bool:
    """Whether line `number` (1: the header) of a trials.csv is as the CSV writer writes it."""
    if number == 1:
        return tuple(values) == tuple(columns)
    try:
        numbers = [float(v) for v in values]
    except ValueError:
        return False
    return (
        len(numbers) == len(columns)
        and values[0] == str(number - 1)
        and all(math.isfinite(x) for x, c in zip(numbers, columns) if c not in MAY_BE_INFINITE)
    )


# The columns a row may hold inf or NaN in: the claims read them as a verdict (Theorem 1 fails
# on a peak that is not finite, Corollary 3 on such a weight norm). The L2 norms (mu and the
# errors) are finite for a trial that finished (the monitor stops one on NaN); a NaN there
# would pass every comparison unseen (Theorem 2 "holds"), so it is damage.
MAY_BE_INFINITE = (
    "peak_position_error_deg",
    "peak_force_error",
    "peak_residual",
    "weight_norm",
    "max_weight_change",
)


def _format(value) -> str:
    return str(value) if isinstance(value, int) else repr(float(value))


def atomic_save(path: pathlib.Path, write, root=None) -> None:
    """Writes through a temporary file, synced and renamed (and the rename synced), so that the
    file is whole and on disk before the trial's CSV row says it is. No link is followed
    inside `root` (the results directory; default the file's folder): ResultsError."""
    root = path.parent if root is None else pathlib.Path(root)
    make_folder(root, path.parent)
    temporary = path.with_name(path.name + ".partial")
    refuse_links(root, path)
    try:
        with open_for_writing(root, temporary, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except OSError as error:  # a full disk: leave no partial file, name the one not written
        temporary.unlink(missing_ok=True)
        if error.filename is None:
            error.filename = str(path)
        raise
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)


def check_resume(root, saved: Config, section: dict, config: Config, accept_changed: bool):
    """A resume of the run in `root` (its saved config and provenance section) with `config`:
    ResultsError when it is another config (but for `trials`), or when an input changed since
    the run (the description, a model file, a custom compensator's factory source, the
    mm_drake version) and not `accept_changed`. Returns the changes accepted."""
    root = pathlib.Path(root)
    saved = dc.replace(saved, trials=config.trials)
    same_description = provenance.same_description(section, config)
    if same_description or accept_changed:
        saved.system = config.system
    if saved != config:
        raise ResultsError(
            f"--resume: {root / 'config.yaml'} holds another config ({section['config']}): "
            f"{_differences(saved, config, section)}; resume with that config (without "
            "--config and --set, or only --trials N to extend it), or use a new --out"
        )
    changes = provenance.changed(section, root, config.compensator_kind() == "custom")
    if not same_description:
        changes.insert(0, f"the description {section['description']['source']}")
    if changes and not accept_changed:
        raise ResultsError(
            f"--resume: {changes[0]} changed since the run"
            + (f" (and {len(changes) - 1} more)" if len(changes) > 1 else "")
            + "; its trials would mix two setups: pass --accept-changed to go on anyway, "
            "or use a new --out"
        )
    return changes


def check_inputs(out_dir, accept_changed: bool = False) -> None:
    """Before a read (claims, figures, tables): the run's description copy and model files
    are as they were (mm_drake.experiment.provenance); else ResultsError naming the first changed,
    unless
    `accept_changed`."""
    root = pathlib.Path(out_dir)
    _check_root(root)
    _, section = read_saved(root / "config.yaml")
    changes = provenance.changed(section, root, factory=False, package=False)
    if changes and not accept_changed:
        raise ResultsError(
            f"{root}: {changes[0]} changed since the run"
            + (f" (and {len(changes) - 1} more)" if len(changes) > 1 else "")
            + ": what is read would not be what ran; pass --accept-changed to read it anyway"
        )


def load_results(out_dir):
    """(config, rows) of a results directory; ResultsError when it is not one or is damaged."""
    results = ResultsDirectory(out_dir)
    _check_root(results.root)
    return read_saved_config(results.config_path), read_trials_csv(results.csv)


def _check_root(root: pathlib.Path) -> None:
    if root.exists() and not root.is_dir():
        raise ResultsError(f"{root}: a file, not a results directory")


class Results:
    """A results directory read back: config, rows of trials.csv, the kept trials' logs."""

    def __init__(self, root):
        self.root = pathlib.Path(root)
        self.config, self.rows = load_results(self.root)
        self.log_paths = {}
        for path in sorted((self.root / "logs").glob("trial_*.npz")):
            match = re.fullmatch(r"trial_(\d+)\.npz", path.name)
            if match:
                self.log_paths[int(match.group(1))] = path
        self.figures_dir = self.root / "figures"
        self._logs = {}

    @property
    def logged_trials(self) -> list[int]:
        return sorted(self.log_paths)

    @property
    def first_trial(self) -> int | None:
        """Trial 1 when its log is there, else the first logged trial."""
        return self.logged_trials[0] if self.log_paths else None

    @property
    def last_trial(self) -> int | None:
        return self.logged_trials[-1] if self.log_paths else None

    def log(self, trial: int) -> dict | None:
        """The arrays of logs/trial_NNNN.npz (read once), None when that trial has no log."""
        if trial not in self._logs:
            path = self.log_paths.get(trial)
            if path is None:
                return None
            network = ("weights",) if self.config.network.enabled else ()  # its weights
            self._logs[trial] = load_log(path, LOG_ARRAYS + network)
        return self._logs[trial]

    def row(self, trial: int) -> dict | None:
        """The trials.csv row of a trial, None when it is not there."""
        return next((r for r in self.rows if r["trial"] == trial), None)
