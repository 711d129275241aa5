"""Repeated trials on one Simulator: the plant, estimator and reference time are reset at each
trial, the network weights carry over (section 5.2). `TrialRunner` takes `compensator=` (a
system or a callable of the config) to put your own in the compensator's place
(mm_drake.systems.custom), and `preconditioner=` for a learning law that asks for the closed loop's
measured sensitivity (mm_drake.experiment.sensitivity.probe_preconditioner;
mm_drake.studies.run.run_experiment
measures it itself)."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.framework import EventStatus

from ..config.resolve import resolve
from ..config.schema import Config
from ..core.layout import reference_layout
from ..core.metrics import limit_time_metrics, trial_metrics
from ..diagram.closed_loop import (
    SAMPLERS,
    build_diagram,
    friction_coefficients,
    initial_pose,
    make_simulator,
    plant_parameters,
    reference_parameters,
    trial_payload,
    with_given_compensator,
)
from ..systems.custom import learned_state, set_learned_state
from ..systems.isolated import LawFailure
from ..systems.loop import LimitClock
from ..systems.reference import set_task
from ..teams.planar import Team

# The loggers a trial reads: TrialLog field -> logger subsystem.
LOGGERS = {
    "state": "state_log",
    "lambda_": "lambda_log",
    "reference": "reference_log",
    "delta_v": "delta_v_log",
    "residual": "residual_log",
    "tau": "tau_log",
    "v": "v_log",
    "weights": "weights_log",
}


class TrialDiverged(RuntimeError):
    """A trial stopped early: NaN, the constraint residual over its bound, a signal out of
    bounds, a singular pose, or any other error inside the simulation. Finished trials stay on
    disk."""

    def __init__(self, trial: int, time: float, reason: str):
        super().__init__(f"trial {trial} diverged at t = {time:.4f} s: {reason}")
        self.trial, self.time, self.reason = trial, time, reason
        self.log_path = None  # where run_experiment kept the trial's log up to the stop
        self.report = None  # what run_experiment wrote of the finished trials (trials.Report)


class LawFailed(TrialDiverged):
    """An isolated law stopped within trial `trial` (mm_drake.systems.isolated.LawFailure: it
    raised, answered NaN or another size, stayed silent past its timeout or flooded its output):
    not a divergence of the loop; a run or a bench task that ends so is "failed"."""

    def __init__(self, trial: int, time: float, reason: str):
        super().__init__(trial, time, reason)
        self.args = (f"trial {trial} failed at t = {time:.4f} s: {reason}",)


@dc.dataclass
class TrialLog:
    """The logged signals of one trial of `team` (sample times along the last axis)."""

    team: Team
    times: np.ndarray
    state: np.ndarray
    lambda_: np.ndarray
    reference: np.ndarray
    delta_v: np.ndarray
    residual: np.ndarray
    v: np.ndarray | None = None
    weights: np.ndarray | None = None
    tau: np.ndarray | None = None  # the controller's joint torques (not in the saved logs)
    # s each joint's torque was at its effort limit (a real loop with a saturation)
    time_at_limit: np.ndarray | None = None

    @property
    def q2_desired(self) -> np.ndarray:
        return self.reference[reference_layout(self.team.sizes).q2]

    @property
    def lambda_desired(self) -> np.ndarray:
        return self.reference[reference_layout(self.team.sizes).lambda_]

    def metrics(self) -> dict:
        """trial_metrics, and with a saturation the time at the effort limits
        (limit_time_metrics)."""
        metrics = trial_metrics(
            self.times,
            self.state[list(self.team.q2_state)],
            self.q2_desired,
            self.lambda_,
            self.lambda_desired,
            self.delta_v,
            self.residual,
        )
        if self.time_at_limit is not None:
            metrics.update(limit_time_metrics(self.time_at_limit))
        return metrics

    def tips(self) -> np.ndarray:
        """The held object's reference point (x, y) at every sample, (2, samples): the common
        tip of the paper's pair."""
        n = self.team.sizes.joints
        return np.array([self.team.object_point(q) for q in self.state[:n].T]).T

    def arrays(self) -> dict:
        """The arrays of logs/trial_NNNN.npz (docs/REFERENCE.md, the results directory)."""
        arrays = {
            "times": self.times,
            "state": self.state,
            "tips": self.tips(),
            "lambda": self.lambda_,
            "lambda_desired": self.lambda_desired,
            "q2_desired": self.q2_desired,
            "delta_v": self.delta_v,
            "residual": self.residual,
        }
        for name in ("v", "weights"):
            if getattr(self, name) is not None:
                arrays[name] = getattr(self, name)
        return arrays


class TrialRunner:
    """One diagram, one Simulator, trials run one after the other. `compensator` (a system or
    a callable of the config) takes the compensator's place (mm_drake.systems.custom); `self.config`
    then says baseline.kind: custom. `initial_weights`: what the compensator starts from (as
    `set_weights`).

    Public attributes (read them; change the simulation through the methods):

    - ``config``: the resolved Config (validated, its task's poses set, frozen) the diagram was
      built from; ``resolved``: what mm_drake.config.resolve.resolve made of it (the team, the
      tasks, the loop, the start pose).
    - ``team``: the cooperative system (``config.team()``): sizes, joint names, poses.
    - ``diagram``: the closed loop (mm_drake.diagram.closed_loop.build_diagram); subsystems by name
      (``plant``, ``controller``, ``compensator``, ``reference``, ``estimator``, the loggers).
    - ``simulator``: the one Drake Simulator of every trial, with config.simulation.simulator
      applied and the monitor that stops a diverging trial set.
    - ``context``: the simulator's (root) context: after `run_trial` it holds the trial's
      end, and the compensator's state in it carries over to the next trial.
    - ``plant``, ``controller``: the CooperativePlant and CooperativeController subsystems;
      ``compensator``: the system in the compensator's place, None without one.
    - ``initial_pose``: q (rad) where each trial starts, at rest (mm_drake.diagram.closed_loop
      .initial_pose: q2^d(0) plus scenario.initial_offset_deg, closed).
    - ``plan``: the task of every trial (mm_drake.config.tasks.TaskPlan): the trajectory
      section's in each (tasks.kind fixed), or a task family's draws, the last tasks.held_out
      of them held out with learning frozen.

    `run_trial(p)` resets time, the plant, the estimator and the force sensor, applies trial
    p's scenario (friction, payload, noise draws) and its task (the reference's path and force,
    the task's payload), runs config.simulation.trial_duration and returns the TrialLog. In a
    held-out trial the learning is frozen: the compensator starts from its state at the end of
    training, its `set_learning(context, False)` is called where it has one (the networks:
    their weights' rate is 0), `end_trial` is not called (ILC's table stays) and its state is
    set back to that at the end of the trial (whatever a custom law changed within it).
    `collect()` the logs of the last trial; `weights()` /
    `set_weights(theta)` what the compensator has learned."""

    def __init__(
        self,
        config: Config,
        initial_weights: np.ndarray | None = None,
        compensator=None,
        preconditioner=None,
    ):
        # the task's poses, tasks and loop, once
        self.resolved = resolved = resolve(with_given_compensator(config, compensator))
        self.config = config = resolved.config
        self.team = resolved.team
        self._loop = resolved.loop
        self.diagram = build_diagram(resolved, compensator, preconditioner)
        self.simulator = make_simulator(self.diagram, config.simulation.simulator)
        self.context = self.simulator.get_mutable_context()
        self.plant = self.diagram.GetSubsystemByName("plant")
        self.controller = self.diagram.GetSubsystemByName("controller")
        self.compensator = (
            self.diagram.GetSubsystemByName("compensator")
            if self.diagram.HasSubsystemNamed("compensator")
            else None
        )
        self._loggers = {
            field: self.diagram.GetSubsystemByName(name)
            for field, name in LOGGERS.items()
            if self.diagram.HasSubsystemNamed(name)
        }
        if initial_weights is not None:
            self.set_weights(initial_weights)
        self.initial_pose = initial_pose(resolved)
        self.plan = resolved.tasks
        self._family = config.tasks.kind == "family"
        self._reference = self.diagram.GetSubsystemByName("reference")
        self._default_task = reference_parameters(resolved)
        self._frozen = None  # the compensator's state at the end of training
        self._trial = 0
        self._stop = None  # (time, reason) when the monitor stopped the trial
        self._residual_port = self.diagram.GetOutputPort("constraint_residual")
        self._state_port = self.diagram.GetOutputPort("state")
        self._lambda_port = self.diagram.GetOutputPort("lambda")
        # A sampled loop's monitor leaves lambda out: evaluating it after each step would solve
        # the plant once more per step (the sample that follows changes the torque), a third
        # of a 1 kHz loop's cost; the logged lambda is checked at the trial's end instead, and
        # a force out of bounds shows in the state within a sample.
        self._monitor_lambda = not self._loop.sampled
        self._residual_bound = config.simulation.residual_bound
        self._signal_bound = config.simulation.signal_bound
        self.simulator.set_monitor(self._monitor)

    # ---- what the compensator has learned: the network's weights, the ILC table, a custom
    # compensator's state (mm_drake.systems.custom.learned_state)
    def _compensator_context(self):
        return self.compensator.GetMyMutableContextFromRoot(self.context)

    def weights(self) -> np.ndarray | None:
        """What the compensator has learned (1-D, empty for one without state); None without a
        compensator."""
        if self.compensator is None:
            return None
        try:
            return learned_state(self.compensator, self._compensator_context())
        except LawFailure as error:
            raise LawFailed(max(self._trial, 1), self.context.get_time(), error.reason) from None

    def set_weights(self, theta) -> None:
        """Sets what the compensator has learned (e.g. resumed from a results directory)."""
        if np.shape(theta) != np.shape(self.weights()):
            raise ValueError(
                f"set_weights: {np.size(theta)} values given, the compensator holds "
                f"{np.size(self.weights())}"
            )
        set_learned_state(self.compensator, self._compensator_context(), theta)

    # ---- one trial
    def _reset(self) -> None:
        self._apply_scenario(max(self._trial, 1))
        self._apply_task(max(self._trial, 1))
        self.context.SetTime(0.0)
        self.plant.SetPose(self.plant.GetMyMutableContextFromRoot(self.context), self.initial_pose)
        if hasattr(self.controller, "reset_guess"):  # Newton's warm start, trial by trial
            self.controller.reset_guess(self.initial_pose)
        for name in ("estimator", "force_sensor"):
            if self.diagram.HasSubsystemNamed(name):
                system = self.diagram.GetSubsystemByName(name)
                sub = system.GetMyMutableContextFromRoot(self.context)
                if sub.num_continuous_states():
                    sub.SetContinuousState(np.zeros(sub.num_continuous_states()))
                if sub.num_discrete_state_groups():  # a sampled loop's digital estimator
                    sub.SetDiscreteState(np.zeros(sub.get_discrete_state_vector().size()))
        if self.diagram.HasSubsystemNamed("time_at_limit"):
            clock = self.diagram.GetSubsystemByName("time_at_limit")
            sub = clock.GetMyMutableContextFromRoot(self.context)
            if isinstance(clock, LimitClock):
                clock.reset(sub)
            else:
                sub.SetContinuousState(np.zeros(self.team.sizes.joints))
        self._fill_samplers()
        for logger in self._loggers.values():
            logger.FindMutableLog(self.context).Clear()

    def _fill_samplers(self) -> None:
        """A sampled loop's holds and delays at a trial's start, as if the arms had rested at the
        start for a while: each filled with its input's value now, in SAMPLERS' order (the
        sensors, the reference, the compensator's held output, the actuation delay), twice,
        starting from zeros (the torque held in the actuation delay and the measured force
        depend on each other), so that it never depends on what the trial before left."""
        samplers = [
            self.diagram.GetSubsystemByName(name)
            for name in SAMPLERS
            if self.diagram.HasSubsystemNamed(name)
        ]
        if not samplers:
            return
        contexts = [s.GetMyMutableContextFromRoot(self.context) for s in samplers]
        for sub in contexts:
            sub.SetDiscreteState(np.zeros(sub.get_discrete_state_vector().size()))
        for _ in range(2):
            for system, sub in zip(samplers, contexts):
                value = system.get_input_port().Eval(sub)
                size = sub.get_discrete_state_vector().size()
                sub.SetDiscreteState(np.tile(value, size // len(value)))

    def _apply_scenario(self, trial: int) -> None:
        """What the scenario changes from trial to trial: friction, payload, noise draws."""
        sc = self.config.scenario
        if self.diagram.HasSubsystemNamed("friction"):
            friction = self.diagram.GetSubsystemByName("friction")
            friction.set_coefficients(
                friction.GetMyMutableContextFromRoot(self.context),
                *friction_coefficients(self.resolved, trial),
            )
        if sc.payload_trial or self._family:
            self.plant.set_parameters(
                self.plant.GetMyMutableContextFromRoot(self.context),
                plant_parameters(self.config, payload=trial_payload(self.resolved, trial)),
            )
        for name in ("state_noise", "lambda_noise"):
            if self.diagram.HasSubsystemNamed(name):
                source = self.diagram.GetSubsystemByName(name)
                source.SetRandomContext(
                    source.GetMyMutableContextFromRoot(self.context),
                    RandomGenerator(sc.noise_seed * 100003 + trial),
                )

    def _apply_task(self, trial: int) -> None:
        """Trial `trial`'s task (config.tasks.task_plan) into the reference; the learning
        frozen in a held-out trial, from the state it had at the end of training."""
        plan = self.plan
        set_task(
            self._reference,
            self.context,
            self._default_task,
            reference_parameters(self.resolved, plan.task(trial)),
        )
        held_out = plan.phase(trial) == "held_out"
        if self.compensator is None:
            return
        if held_out and self._frozen is None:  # the first held-out trial: training is over
            self._frozen = self.weights()
        elif held_out:  # each held-out task starts from what training left
            self.set_weights(self._frozen)
        if hasattr(self.compensator, "set_learning"):
            self.compensator.set_learning(self._compensator_context(), not held_out)

    @property
    def learning(self) -> bool:
        """Whether the trial run last (or next) learns: False in a held-out trial."""
        return self.plan.phase(max(self._trial, 1)) != "held_out"

    def _monitor(self, root_context):
        """Fails the simulation (EventStatus.Failed, through the Diagram) on NaN, a constraint
        residual over its bound or a signal over its bound; cheap when all is well (it runs after
        every step: plain Python comparisons on the ports' values, which the loggers have
        already computed)."""
        residual = self._residual_port.Eval(root_context).tolist()
        signals = self._state_port.Eval(root_context).tolist() + (
            self._lambda_port.Eval(root_context).tolist() if self._monitor_lambda else []
        )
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
        self._stop = (root_context.get_time(), reason)
        return EventStatus.Failed(self.diagram, reason)  # never a Python leaf: it segfaults

    def _check_logged_force(self, trial: int, log: TrialLog) -> None:
        """TrialDiverged where the logged lambda is NaN or over the signal bound (the sampled
        loop's monitor does not read it)."""
        bad = ~(np.abs(log.lambda_) <= self._signal_bound).all(axis=0)
        if bad.any():
            first = int(np.argmax(bad))
            reason = (
                "a signal is NaN or infinite"
                if not np.isfinite(log.lambda_[:, first]).all()
                else f"a signal exceeds the bound {self._signal_bound:g}"
            )
            raise TrialDiverged(trial, float(log.times[first]), reason)

    def run_trial(self, trial: int) -> TrialLog:
        """Runs trial `trial` (1-based); raises TrialDiverged when it stops early (LawFailed
        when an isolated law stopped)."""
        try:
            return self._run_trial(trial)
        except LawFailure as error:
            raise LawFailed(trial, self.context.get_time(), error.reason) from None

    def _run_trial(self, trial: int) -> TrialLog:
        self._trial = trial
        self._stop = None
        self._reset()
        if hasattr(self.compensator, "start_trial"):  # what changes with the trial number
            self.compensator.start_trial(self._compensator_context(), trial)
        try:
            self.simulator.Initialize()
            self.simulator.AdvanceTo(self.config.simulation.trial_duration)
        except Exception as error:  # the monitor's stop, a singular pose, any other error
            if getattr(self.compensator, "failure", None):  # an isolated law stopped
                raise LawFailure(self.compensator.failure) from None
            if self._stop is not None:
                raise TrialDiverged(trial, *self._stop) from None
            reason = " ".join(str(error).split()) or type(error).__name__
            raise TrialDiverged(trial, self.context.get_time(), reason) from None
        log = self.collect()
        if not self._monitor_lambda:
            self._check_logged_force(trial, log)
        if self.compensator is not None and not self.learning:  # held out: nothing learned
            self.set_weights(self._frozen)
        elif hasattr(self.compensator, "end_trial"):  # learning between trials (ILC)
            self.compensator.end_trial(self._compensator_context(), log.times, log.delta_v)
        return log

    def collect(self) -> TrialLog:
        """The logs of the trial run last (up to where it stopped)."""
        logs = {field: logger.FindLog(self.context) for field, logger in self._loggers.items()}
        data = {field: log.data().copy() for field, log in logs.items()}
        if self.diagram.HasSubsystemNamed("time_at_limit"):
            clock = self.diagram.GetSubsystemByName("time_at_limit")
            sub = clock.GetMyContextFromRoot(self.context)
            data["time_at_limit"] = (
                clock.time_at_limit(sub)
                if isinstance(clock, LimitClock)
                else sub.get_continuous_state_vector().CopyToVector()
            )
        return TrialLog(team=self.team, times=logs["state"].sample_times().copy(), **data)
