"""Repeated trials on one Simulator: the plant, estimator and reference time are reset at each
trial, the network weights carry over (section 5.2). Results go to disk as each trial finishes.

Results directory:
  trials.csv           one row per finished trial (CSV_COLUMNS), appended and flushed per trial
  config.yaml          the fully resolved config (loadable with mm_drake.config.load_config)
  weights/trial_NNNN.npy  what the compensator learned (Theta, the ILC table), end of every trial
  logs/trial_NNNN.npz     full logs of the kept trials (config.keep_logs and the last)
"""
from __future__ import annotations

import csv
import dataclasses as dc
import math
import os
import pathlib
import time

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import EventStatus

from . import kinematics, reference, scenarios
from .config import Config, load_config
from .diagram import build_diagram

CSV_COLUMNS = (
    "trial", "mu", "position_error", "force_error", "position_error_q21", "position_error_q22",
    "force_error_lambda1", "force_error_lambda2", "force_error_lambda3",
    "peak_position_error_deg", "peak_force_error", "weight_norm", "max_weight_change",
    "peak_residual", "wall_time")


class TrialDiverged(RuntimeError):
    """A monitor stopped a trial: NaN, the constraint residual over its bound, a signal out of
    bounds, or a singular pose. Finished trials stay on disk."""

    def __init__(self, trial: int, time: float, reason: str):
        super().__init__(f"trial {trial} diverged at t = {time:.4f} s: {reason}")
        self.trial, self.time, self.reason = trial, time, reason


class ResultsError(RuntimeError):
    """The results directory cannot be used as asked (e.g. --resume with another config)."""


def l2_norm(times, samples) -> float:
    """sqrt(integral of |x(t)|^2 dt) by the trapezoid rule; samples (n, len(times))."""
    samples = np.atleast_2d(samples)
    return math.sqrt(np.trapezoid((samples * samples).sum(axis=0), times))


@dc.dataclass
class TrialLog:
    """The logged signals of one trial (sample times along the last axis)."""
    times: np.ndarray
    state: np.ndarray
    lambda_: np.ndarray
    lambda_desired: np.ndarray
    q2_desired: np.ndarray
    delta_v: np.ndarray
    residual: np.ndarray
    v: np.ndarray | None = None
    weights: np.ndarray | None = None

    def metrics(self) -> dict:
        t = self.times
        position = self.q2_desired - self.state[3:5]
        force = self.lambda_desired - self.lambda_
        return {
            "mu": l2_norm(t, self.delta_v),
            "position_error": l2_norm(t, position),
            "position_error_q21": l2_norm(t, position[0]),
            "position_error_q22": l2_norm(t, position[1]),
            "force_error": l2_norm(t, force),
            "force_error_lambda1": l2_norm(t, force[0]),
            "force_error_lambda2": l2_norm(t, force[1]),
            "force_error_lambda3": l2_norm(t, force[2]),
            "peak_position_error_deg": float(np.degrees(np.abs(position).max())),
            "peak_force_error": float(np.abs(force).max()),
            "peak_residual": float(np.abs(self.residual).max()),
        }

    def tips(self) -> np.ndarray:
        """Tip of robot 1 (x, y) at every sample, (2, n)."""
        return np.array([kinematics.tip_positions(q)[0] for q in self.state[:5].T]).T


class TrialRunner:
    """One diagram, one Simulator, trials run one after the other."""

    def __init__(self, config: Config, initial_weights: np.ndarray | None = None):
        self.config = config.validate()
        self.diagram = build_diagram(config)
        self.simulator = Simulator(self.diagram)
        s = config.simulation
        ApplySimulatorConfig(SimulatorConfig(
            integration_scheme=s.integration_scheme, max_step_size=s.step,
            use_error_control=False, publish_every_time_step=False), self.simulator)
        self.context = self.simulator.get_mutable_context()
        self.plant = self.diagram.GetSubsystemByName("plant")
        self.compensator = (self.diagram.GetSubsystemByName("compensator")
                            if self.diagram.HasSubsystemNamed("compensator") else None)
        self._loggers = {name: self.diagram.GetSubsystemByName(name)
                         for name in ("state_log", "lambda_log", "reference_log",
                                      "delta_v_log", "residual_log", "v_log", "weights_log")
                         if self.diagram.HasSubsystemNamed(name)}
        if initial_weights is not None:
            self.set_weights(initial_weights)
        t, sc = config.trajectory, config.scenario
        self.initial_pose = kinematics.closed_chain_pose(
            np.radians(np.add(t.q2_initial_deg, sc.initial_offset_deg)))
        self._trial = 0
        self._residual_port = self.diagram.GetOutputPort("constraint_residual")
        self._state_port = self.diagram.GetOutputPort("state")
        self._lambda_port = self.diagram.GetOutputPort("lambda")
        self._residual_bound = config.simulation.residual_bound
        self._signal_bound = config.simulation.signal_bound
        self.simulator.set_monitor(self._monitor)

    # ---- what the compensator has learned: the network's weights, the ILC table
    def _compensator_context(self):
        return self.compensator.GetMyMutableContextFromRoot(self.context)

    def weights(self) -> np.ndarray | None:
        if self.compensator is None:
            return None
        if hasattr(self.compensator, "learned_state"):
            return self.compensator.learned_state(self._compensator_context())
        return self._compensator_context().get_continuous_state_vector().CopyToVector()

    def set_weights(self, theta) -> None:
        if hasattr(self.compensator, "set_learned_state"):
            self.compensator.set_learned_state(self._compensator_context(), theta)
        else:
            self._compensator_context().SetContinuousState(theta)

    # ---- one trial
    def _reset(self) -> None:
        self._apply_scenario(max(self._trial, 1))
        self.context.SetTime(0.0)
        self.plant.SetPose(self.plant.GetMyMutableContextFromRoot(self.context),
                           self.initial_pose)
        for name in ("estimator", "force_sensor"):
            if self.diagram.HasSubsystemNamed(name):
                system = self.diagram.GetSubsystemByName(name)
                sub = system.GetMyMutableContextFromRoot(self.context)
                if sub.num_continuous_states():
                    sub.SetContinuousState(np.zeros(sub.num_continuous_states()))
        for logger in self._loggers.values():
            logger.FindMutableLog(self.context).Clear()

    def _apply_scenario(self, trial: int) -> None:
        """What the scenario changes from trial to trial: friction, payload, noise draws."""
        sc = self.config.scenario
        if self.diagram.HasSubsystemNamed("friction"):
            friction = self.diagram.GetSubsystemByName("friction")
            k = scenarios.friction_scale(trial, sc.friction_growth)
            friction.set_coefficients(friction.GetMyMutableContextFromRoot(self.context),
                                      np.multiply(k, sc.friction_viscous),
                                      np.multiply(k, sc.friction_coulomb))
        if sc.payload_trial:
            params = self.config.plant_parameters.build()
            if trial >= sc.payload_trial:
                params = scenarios.with_payload(params, sc.payload_mass)
            self.plant.set_parameters(params)
        for name in ("state_noise", "lambda_noise"):
            if self.diagram.HasSubsystemNamed(name):
                source = self.diagram.GetSubsystemByName(name)
                source.SetRandomContext(source.GetMyMutableContextFromRoot(self.context),
                                        RandomGenerator(sc.noise_seed * 100003 + trial))

    def _monitor(self, root_context):
        """Stops the trial (TrialDiverged) on NaN, a constraint residual over its bound or a
        signal over its bound; cheap when all is well (it runs after every step: plain Python
        comparisons on the ports' values, which the loggers have already computed)."""
        residual = self._residual_port.Eval(root_context).tolist()
        signals = (self._state_port.Eval(root_context).tolist()
                   + self._lambda_port.Eval(root_context).tolist())
        r, s = self._residual_bound, self._signal_bound
        # NaN fails every comparison and falls through
        if all(-r <= e <= r for e in residual) and all(-s <= e <= s for e in signals):
            return EventStatus.Succeeded()
        residual, signals = np.abs(residual).max(), np.abs(signals).max()
        if not (np.isfinite(residual) and np.isfinite(signals)):
            reason = "a signal is NaN or infinite"
        elif residual > r:
            reason = f"constraint residual {residual:.3g} over the bound {r:g}"
        else:
            reason = f"a signal exceeds the bound {s:g}"
        raise TrialDiverged(self._trial, root_context.get_time(), reason)

    def run_trial(self, trial: int) -> TrialLog:
        self._trial = trial
        self._reset()
        try:
            self.simulator.Initialize()
            self.simulator.AdvanceTo(self.config.simulation.trial_duration)
        except TrialDiverged:
            raise
        except (RuntimeError, ValueError, np.linalg.LinAlgError) as error:
            reason = " ".join(str(error).split()) or type(error).__name__
            raise TrialDiverged(trial, self.context.get_time(), reason) from None
        log = self._collect()
        if hasattr(self.compensator, "end_trial"):  # learning between trials (ILC)
            self.compensator.end_trial(self._compensator_context(), log.times, log.delta_v)
        return log

    def _collect(self) -> TrialLog:
        logs = {name: logger.FindLog(self.context) for name, logger in self._loggers.items()}
        data = {name: log.data().copy() for name, log in logs.items()}
        return TrialLog(
            times=logs["state_log"].sample_times().copy(), state=data["state_log"],
            lambda_=data["lambda_log"], lambda_desired=data["reference_log"][reference.LAMBDA],
            q2_desired=data["reference_log"][reference.Q2], delta_v=data["delta_v_log"],
            residual=data["residual_log"], v=data.get("v_log"), weights=data.get("weights_log"))


# ---------------------------------------------------------------- results on disk

def read_trials_csv(path) -> list[dict]:
    path = pathlib.Path(path)
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return [{k: (int(v) if k == "trial" else float(v)) for k, v in row.items()}
                for row in csv.DictReader(handle)]


class ResultsDirectory:
    def __init__(self, root):
        self.root = pathlib.Path(root)
        self.csv = self.root / "trials.csv"
        self.config_path = self.root / "config.yaml"

    def weights_path(self, trial: int) -> pathlib.Path:
        return self.root / "weights" / f"trial_{trial:04d}.npy"

    def log_path(self, trial: int) -> pathlib.Path:
        return self.root / "logs" / f"trial_{trial:04d}.npz"

    def start(self, config: Config, resume: bool) -> int:
        """Prepares the directory; returns the number of trials already finished."""
        text = config.to_yaml()
        if resume and self.csv.exists():
            if self.config_path.exists() and not _same_run(self.config_path.read_text(), config):
                raise ResultsError(f"--resume: {self.config_path} holds another config; resume "
                                   "with the same config (only `trials` may differ), or use a "
                                   "new --out directory")
            self.config_path.write_text(text)
            repair_trials_csv(self.csv)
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
            csv.writer(handle).writerow(CSV_COLUMNS)
        return 0

    def record(self, row: dict, theta, log: TrialLog | None, spec=None) -> None:
        """Writes the trial's weights and log first, then its row: a row means it is complete."""
        trial = row["trial"]
        if theta is not None:
            _atomic_save(self.weights_path(trial), lambda f: np.save(f, theta))
        if log is not None:
            arrays = dict(times=log.times, state=log.state, tips=log.tips(), **{
                "lambda": log.lambda_, "lambda_desired": log.lambda_desired,
                "q2_desired": log.q2_desired, "delta_v": log.delta_v, "residual": log.residual})
            if log.v is not None:
                arrays["v"] = log.v
            if log.weights is not None:
                arrays["weights"] = log.weights
            _atomic_save(self.log_path(trial), lambda f: np.savez_compressed(f, **arrays))
        with self.csv.open("a", newline="") as handle:
            csv.writer(handle).writerow([_format(row[c]) for c in CSV_COLUMNS])
            handle.flush()
            os.fsync(handle.fileno())


def repair_trials_csv(path) -> bool:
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
                handle.write((",".join(CSV_COLUMNS) + "\r\n").encode())
            handle.flush()
            os.fsync(handle.fileno())
    with path.open(newline="", errors="replace") as handle:
        lines = csv.reader(handle)
        try:
            damaged = next(((lines.line_num, values) for values in lines
                            if not _whole_line(lines.line_num, values)), None)
        except csv.Error as error:  # e.g. a line over the field size limit
            damaged = (lines.line_num + 1, [str(error)])
    if damaged is None:
        return cut
    number, values = damaged
    want = ("the header " + ",".join(CSV_COLUMNS) if number == 1 else
            f"trial {number - 1} and {len(CSV_COLUMNS) - 1} more numbers")
    raise ResultsError(f"--resume: {path} line {number} is damaged: want {want}, got "
                       f"{','.join(values)[:60]!r}; resume into a new --out")


def _whole_line(number: int, values: list) -> bool:
    """Whether line `number` (1: the header) of a trials.csv is as the CSV writer writes it."""
    if number == 1:
        return tuple(values) == CSV_COLUMNS
    try:
        numbers = [float(v) for v in values]
    except ValueError:
        return False
    return len(numbers) == len(CSV_COLUMNS) and values[0] == str(number - 1)


def _same_run(saved_yaml: str, config: Config) -> bool:
    """Whether a saved config is this one, but for the number of trials (a run may be extended)."""
    saved = load_config_text(saved_yaml)
    return dc.replace(saved, trials=config.trials) == config


def load_config_text(text: str) -> Config:
    from .config import config_from_data, parse_yaml
    return config_from_data(parse_yaml(text) or {})


def _format(value) -> str:
    return str(value) if isinstance(value, int) else repr(float(value))


def _atomic_save(path: pathlib.Path, write) -> None:
    """Writes through a temporary file, synced and renamed (and the rename synced), so that the
    file is whole and on disk before the trial's CSV row says it is (~0.5 ms per file)."""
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


def run_experiment(config: Config, out_dir=None, resume: bool = False, progress=None,
                   keep_last: bool = True) -> list[dict]:
    """Runs config.trials trials (continuing a run in out_dir with resume); returns the rows of
    the trials run now. Each finished trial is on disk before the next starts."""
    results = ResultsDirectory(out_dir) if out_dir is not None else None
    done = results.start(config, resume) if results else 0
    initial = None
    if done and results.weights_path(done).exists():
        initial = np.load(results.weights_path(done))
    runner = TrialRunner(config, initial_weights=initial)
    keep = set(config.keep_logs) | ({config.trials} if keep_last else set())
    rows = []
    for trial in range(done + 1, config.trials + 1):
        start_weights = runner.weights()
        started = time.perf_counter()
        log = runner.run_trial(trial)
        wall = time.perf_counter() - started
        theta = runner.weights()
        row = {"trial": trial, **log.metrics(),
               "weight_norm": float(np.linalg.norm(theta)) if theta is not None else 0.0,
               "max_weight_change": (float(np.abs(theta - start_weights).max())
                                     if theta is not None else 0.0),
               "wall_time": wall}
        if results:
            results.record(row, theta, log if trial in keep else None)
        rows.append(row)
        if progress:
            progress(row, config.trials)
    return rows


def load_results(out_dir):
    """(config, rows) of a results directory."""
    results = ResultsDirectory(out_dir)
    return load_config(str(results.config_path)), read_trials_csv(results.csv)
