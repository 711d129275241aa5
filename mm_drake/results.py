"""The results directory of a run: written as each trial finishes, read back, resumed.

  trials.csv              one row per finished trial (csv_columns), appended and synced per trial
  config.yaml             the fully resolved config (loadable with mm_drake.config.load_config)
  weights/trial_NNNN.npy  what the compensator learned (Theta, the ILC table), end of every trial
  logs/trial_NNNN.npz     full logs of the kept trials (config.keep_logs and the last)

A trial's weights and log reach the disk (synced and renamed) before its CSV row, so a row
means the trial is complete.
"""

from __future__ import annotations

import csv
import os
import pathlib
import re

import numpy as np

from .config import Config, ConfigError, config_from_yaml


def csv_columns(independent: int = 2, constraints: int = 3) -> tuple:
    """The columns of trials.csv for k independent joints and m constraints: the errors in total
    and per component (position_error_q21.., force_error_lambda1..)."""
    return ("trial", "mu", "position_error", "force_error",
            *(f"position_error_q2{i}" for i in range(1, independent + 1)),
            *(f"force_error_lambda{i}" for i in range(1, constraints + 1)),
            "peak_position_error_deg", "peak_force_error", "weight_norm", "max_weight_change",
            "peak_residual", "wall_time")


CSV_COLUMNS = csv_columns()  # the paper's pair


class ResultsError(RuntimeError):
    """The results directory cannot be used as asked (e.g. --resume with another config)."""


def read_trials_csv(path) -> list[dict]:
    path = pathlib.Path(path)
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return [{k: (int(v) if k == "trial" else float(v)) for k, v in row.items()}
                for row in csv.DictReader(handle)]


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

    def start(self, config: Config, resume: bool) -> int:
        """Prepares the directory; returns the number of trials already finished."""
        text = config.to_yaml()
        sizes = config.team().sizes
        self.columns = csv_columns(sizes.independent, sizes.constraints)
        if resume and self.csv.exists():
            if self.config_path.exists() and not _same_run(self.config_path.read_text(), config):
                raise ResultsError(f"--resume: {self.config_path} holds another config; resume "
                                   "with the same config (only `trials` may differ), or use a "
                                   "new --out directory")
            self.config_path.write_text(text)
            repair_trials_csv(self.csv, self.columns)
            rows = read_trials_csv(self.csv)
            done = rows[-1]["trial"] if rows else 0
            learns = config.network.enabled or config.baseline.kind != "none"
            if done and learns and not self.weights_path(done).exists():
                raise ResultsError(f"--resume: {self.weights_path(done)} is missing")
            return done
        if self.csv.exists() and read_trials_csv(self.csv):
            raise ResultsError(f"{self.csv} already holds trials: pass --resume to continue "
                               "that run, or choose another --out directory")
        self.root.mkdir(parents=True, exist_ok=True)
        self.config_path.write_text(text)
        with self.csv.open("w", newline="") as handle:
            csv.writer(handle).writerow(self.columns)
        return 0

    def initial_weights(self, done: int) -> np.ndarray | None:
        """What the compensator had learned after trial `done`, None when nothing was saved."""
        path = self.weights_path(done)
        return np.load(path) if done and path.exists() else None

    def record(self, row: dict, theta, arrays: dict | None) -> None:
        """Writes the trial's weights and log (`arrays`, saved as logs/trial_NNNN.npz) first,
        then its row: a row means the trial is complete."""
        trial = row["trial"]
        if theta is not None:
            atomic_save(self.weights_path(trial), lambda f: np.save(f, theta))
        if arrays is not None:
            atomic_save(self.log_path(trial), lambda f: np.savez_compressed(f, **arrays))
        with self.csv.open("a", newline="") as handle:
            csv.writer(handle).writerow([_format(row[c]) for c in self.columns])
            handle.flush()
            os.fsync(handle.fileno())


def repair_trials_csv(path, columns=CSV_COLUMNS) -> bool:
    """Checks a trials.csv before a resume appends to it. A last write cut short (power loss, a
    full disk: the file does not end in a line break) is repaired: the file is cut back to its
    last whole line (the header rewritten if it was cut), so resume reruns that trial from the
    weights written before the last whole row. Other damage (a header of other columns, a row
    that is not the next trial's number and all numbers) raises ResultsError naming the line.
    Returns whether it cut anything."""
    path = pathlib.Path(path)
    data = path.read_bytes()
    cut = not data.endswith(b"\n")
    if cut:
        keep = data.rfind(b"\n") + 1
        with path.open("r+b") as handle:
            handle.truncate(keep)
            if keep == 0:
                handle.write((",".join(columns) + "\r\n").encode())
            handle.flush()
            os.fsync(handle.fileno())
    with path.open(newline="", errors="replace") as handle:
        lines = csv.reader(handle)
        try:
            damaged = next(((lines.line_num, values) for values in lines
                            if not _whole_line(lines.line_num, values, columns)), None)
        except csv.Error as error:  # e.g. a line over the field size limit
            damaged = (lines.line_num + 1, [str(error)])
    if damaged is None:
        return cut
    number, values = damaged
    want = ("the header " + ",".join(columns) if number == 1 else
            f"trial {number - 1} and {len(columns) - 1} more numbers")
    raise ResultsError(f"--resume: {path} line {number} is damaged: want {want}, got "
                       f"{','.join(values)[:60]!r}; resume into a new --out")


def _whole_line(number: int, values: list, columns) -> bool:
    """Whether line `number` (1: the header) of a trials.csv is as the CSV writer writes it."""
    if number == 1:
        return tuple(values) == tuple(columns)
    try:
        numbers = [float(v) for v in values]
    except ValueError:
        return False
    return len(numbers) == len(columns) and values[0] == str(number - 1)


def _same_run(saved_yaml: str, config: Config) -> bool:
    """Whether a saved config is this one, but for the number of trials (a run may be extended)."""
    try:
        saved = config_from_yaml(saved_yaml)
    except ConfigError:
        return False
    saved.trials = config.trials
    return saved == config


def _format(value) -> str:
    return str(value) if isinstance(value, int) else repr(float(value))


def atomic_save(path: pathlib.Path, write) -> None:
    """Writes through a temporary file, synced and renamed (and the rename synced), so that the
    file is whole and on disk before the trial's CSV row says it is."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".partial")
    with temporary.open("wb") as handle:
        write(handle)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)


def load_results(out_dir):
    """(config, rows) of a results directory."""
    from .config import load_config
    results = ResultsDirectory(out_dir)
    return load_config(str(results.config_path)), read_trials_csv(results.csv)


class Results:
    """A results directory read back: config, rows of trials.csv, the kept trials' logs."""

    def __init__(self, root):
        self.root = pathlib.Path(root)
        directory = ResultsDirectory(self.root)
        if not directory.config_path.exists():
            raise FileNotFoundError(f"{directory.config_path}: no config.yaml, not a results "
                                    "directory written by mm_drake.trials.run_experiment")
        from .config import load_config
        self.config: Config = load_config(str(directory.config_path))
        self.rows = read_trials_csv(directory.csv)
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
            with np.load(path) as data:
                self._logs[trial] = {name: data[name] for name in data.files}
        return self._logs[trial]

    def row(self, trial: int) -> dict | None:
        """The trials.csv row of a trial, None when it is not there."""
        return next((r for r in self.rows if r["trial"] == trial), None)
