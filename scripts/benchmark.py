"""How long the closed loop takes: per derivative evaluation (whole diagram and each system), per
trial, and N trials with their real-time factor, for the `working` config and wider networks.

    .venv/bin/python scripts/benchmark.py                 # N = 20 trials, widths 20 50 100
    .venv/bin/python scripts/benchmark.py --widths 20 --config working --config three-arms
    .venv/bin/python scripts/benchmark.py --trials 5 --widths 20 --set simulation.step=0.0025
    .venv/bin/python scripts/benchmark.py --profile       # + where one trial's time goes
    .venv/bin/python scripts/benchmark.py --floor         # + what the framework alone costs
    .venv/bin/python scripts/benchmark.py --accuracy 20   # + mu against a 10x smaller step
    .venv/bin/python scripts/benchmark.py --end-to-end 20 # only: the whole run vs plain numpy
    .venv/bin/python scripts/benchmark.py --spatial 5     # only: two 6-joint arms in 3D,
                                                          # before and compiled, three-arms
    .venv/bin/python scripts/benchmark.py --rounding 5    # only: spatial-pair's mu, rounding
    .venv/bin/python scripts/benchmark.py --cold          # only: numba's cold start per team kind
    .venv/bin/python scripts/benchmark.py --scale 3       # only: cost against joints and width
    .venv/bin/python scripts/benchmark.py --sweep 20      # only: a sweep with 1 and 2 workers

It prints figures and asserts nothing. Per-system costs are measured on a stand-alone context of
each system whose inputs are fixed to the values they have in the diagram at the end of a trial;
each repetition nudges that context (state, time or an input) so that every cache entry is
recomputed, and the cost of the nudge alone is subtracted.

--floor adds two lower bounds: the same diagram and simulator with every piece of math (the KKT
solve, the control law, the network, the residual) replaced by constants, which leaves Drake's
dispatch of the Python systems, the integrator, the loggers and the monitor; and the integrator
alone, stepping empty Python systems with the diagram's continuous-state sizes.

--spatial N also prints that floor for spatial-pair in parts (design_floor): the integrator's
arithmetic on the diagram's states in a Diagram and in one LeafSystem alone, Drake's Python
callbacks and Evals per evaluation (counted in a profile of a trial, priced on a two-system
diagram), the monitor's body, the loggers on C++ sources, and the compiled kernels' arithmetic
alone (each from a compiled loop); the floor plus that arithmetic is the lower bound of a trial
of this design on the machine.

--end-to-end N replaces the timings above with the whole run: the wall time of
`mm-drake run --config working --trials N` (the venv's command as a subprocess, into a temporary
--out), its phases measured in this process by calling the library functions in the order the
CLI's `run` calls them (load_config, then run_experiment's phases: trial_loop.run_trials,
claims.report, figures.make_figures; inside run_trials the build, the trials and the writing of
results, timed by wrapping
TrialRunner.__init__, TrialRunner.run_trial and ResultsDirectory.start / record; the imports
timed in a fresh interpreter), and next to them the plain numpy loop (mm_drake.testing.numpy_loop:
RK4
at the same step, no Drake) for the same N trials, and the ratio. --set overrides apply to both
loops; --widths is not used.

--cold runs `mm-drake run --trials 1 --no-figures` for each team kind in a fresh interpreter
with an empty numba cache (NUMBA_CACHE_DIR in a temporary directory), then again with the cache
that run filled, counting the kernels numba compiles and their CPU time (its compile events);
then `python -m mm_drake.studies.precompile` (what scripts/setup.sh runs) into an empty cache and
the
first `mm-drake run --trials 3` after it. --scale N times N trials of generated planar pairs
(4 to 14 joints), the shipped teams and the working config at widths 10 to 200, then a sweep of
4 tasks with --workers 1 and 2 (docs/PERFORMANCE_COLD.md shows the figures).
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import cProfile
import io
import json
import math
import os
import pathlib
import pstats
import re
import resource
import subprocess
import sys
import tempfile
import time
from unittest import mock

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, Integrator, LogVectorOutput

from mm_drake.chain import closed_chain
from mm_drake.config import load_config
from mm_drake.experiment.results import ResultsDirectory
from mm_drake.experiment.trial_loop import run_trials
from mm_drake.studies.run import TrialRunner
from mm_drake.systems import compensator as compensator_module
from mm_drake.systems.compensator import NeuralCompensator
from mm_drake.teams import spatial
from mm_drake.teams.spatial_calculator import CalculatorTeam

SYSTEMS = ("plant", "controller", "compensator", "estimator", "reference")


def _best_per_call(body, repetitions: int, rounds: int = 5) -> float:
    """The smallest mean time of `body(k)` over `rounds` rounds of `repetitions` calls, in s."""
    best = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        for k in range(repetitions):
            body(k)
        best = min(best, (time.perf_counter() - start) / repetitions)
    return best


def _net_cost(nudge, work, repetitions: int) -> float:
    """Per call cost of `work` after `nudge`, less the cost of the nudge alone, in µs."""
    with_work = _best_per_call(lambda k: (nudge(k), work()), repetitions)
    alone = _best_per_call(nudge, repetitions)
    return 1e6 * max(with_work - alone, 0.0)


def diagram_cost(runner: TrialRunner, repetitions: int) -> float:
    """µs per EvalTimeDerivatives of the whole diagram, with time and state nudged each call."""
    context = runner.context
    x0 = context.get_continuous_state_vector().CopyToVector()
    t0 = context.get_time()
    x1 = x0 * (1.0 + 1e-12)
    states = (x0, x1)
    diagram = runner.diagram

    def nudge(k):
        context.SetTime(t0 + (k & 1) * 1e-9)
        context.SetContinuousState(states[k & 1])

    return _net_cost(nudge, lambda: diagram.EvalTimeDerivatives(context), repetitions)


def _used_outputs(diagram, system):
    """The output ports of `system` that feed another system than a logger."""
    used = set()
    for (sink, _), (source, output) in diagram.connection_map().items():
        if source is system and not sink.get_name().endswith("_log"):
            used.add(int(output))
    return [system.get_output_port(i) for i in sorted(used)]


def _standalone_context(runner: TrialRunner, system):
    """(a context of `system` alone with the time, state and parameters it has in the
    diagram and each connected input fixed to its value there, [(port, value)] fixed)."""
    inside = system.GetMyContextFromRoot(runner.context)
    context = system.CreateDefaultContext()
    context.SetTimeStateAndParametersFrom(inside)
    fixed = []
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        if port.HasValue(inside):
            value = np.array(port.Eval(inside), dtype=float)
            fixed.append((port, value))
            port.FixValue(context, value)
    return context, fixed


def system_cost(runner: TrialRunner, name: str, repetitions: int) -> float | None:
    """µs per evaluation of one system: its derivatives (if it has state) and the outputs the
    diagram uses, on a stand-alone context whose inputs hold their values in the diagram."""
    diagram = runner.diagram
    if not diagram.HasSubsystemNamed(name):
        return None
    system = diagram.GetSubsystemByName(name)
    context, fixed = _standalone_context(runner, system)
    outputs = _used_outputs(diagram, system)
    has_state = context.num_continuous_states() > 0
    t0 = context.get_time()
    if has_state:
        x0 = context.get_continuous_state_vector().CopyToVector()
        states = (x0, x0 * (1.0 + 1e-12))

        def nudge(k):
            context.SetTime(t0 + (k & 1) * 1e-9)
            context.SetContinuousState(states[k & 1])
    elif fixed:
        port, value = fixed[0]
        values = (value, value * (1.0 + 1e-12))

        def nudge(k):
            context.SetTime(t0 + (k & 1) * 1e-9)
            port.FixValue(context, values[k & 1])
    else:

        def nudge(k):
            context.SetTime(t0 + (k & 1) * 1e-9)

    def work():
        if has_state:
            system.EvalTimeDerivatives(context)
        for port in outputs:
            port.Eval(context)

    return _net_cost(nudge, work, repetitions)


def trial_times(runner: TrialRunner, trials: int):
    """(per-trial wall times in s, total CPU time in s, derivative evaluations per trial, peak
    residual)."""
    integrator = runner.simulator.get_integrator()
    walls, evaluations, residual = [], [], 0.0
    cpu = time.process_time()
    for p in range(1, trials + 1):
        start = time.perf_counter()
        log = runner.run_trial(p)
        walls.append(time.perf_counter() - start)
        # Simulator.Initialize resets the integrator's statistics: this is the trial's count
        evaluations.append(integrator.get_num_derivative_evaluations())
        residual = max(residual, float(np.abs(log.residual).max()))
    return np.array(walls), time.process_time() - cpu, evaluations, residual


def _controller_model(runner: TrialRunner):
    """The controller, the context's state x and reference r, and what eq. (6) gives there with
    v = 0 (team.controller_model, by Newton from the initial pose): (controller, x, r, q
    closed, M~, J1, G)."""
    controller = runner.diagram.GetSubsystemByName("controller")
    x = runner.diagram.GetOutputPort("state").Eval(runner.context).copy()
    reference = runner.diagram.GetSubsystemByName("reference")
    r = reference.GetOutputPort("reference").Eval(reference.GetMyContextFromRoot(runner.context))
    q, _, G, Mr, J1 = runner.team.controller_model(
        x, r, np.zeros(runner.team.sizes.joints), runner.initial_pose, controller._params,
        controller._gains,
    )  # fmt: skip
    return controller, x, r, q, Mr, J1, G


def framework_floor(config, trials: int, statistic=np.median) -> float:
    """s per trial of the same diagram with its math replaced by constant results (the values
    at the start of trial 1), the monitor and loggers kept: what Drake's dispatch of the Python
    systems, the integrator and the logging cost on their own."""
    runner = TrialRunner(config)
    runner.plant.SetPose(
        runner.plant.GetMyMutableContextFromRoot(runner.context), runner.initial_pose
    )
    team = runner.team
    n, m = team.sizes.joints, team.sizes.constraints
    _, _, _, q, Mr, J1, G = _controller_model(runner)
    zeros_n, residual = np.zeros(n), np.zeros(m)
    solution = np.zeros(4 * n + m)
    control = (q, zeros_n, G, Mr, J1)
    kind = type(team)
    patches = [
        mock.patch.object(kind, "plant_outputs", lambda *a: solution),
        mock.patch.object(kind, "residual", lambda *a: residual),
        mock.patch.object(kind, "controller_model", lambda *a: control),
        mock.patch.object(closed_chain, "controller_error", lambda *a: zeros_n),
    ]
    if isinstance(runner.compensator, NeuralCompensator):
        count = runner.weights().size
        z = np.zeros(team.sizes.network_inputs)
        forward, rates = (np.zeros(n), z), np.zeros(count)
        patches += [
            mock.patch.object(compensator_module, "normalized_inputs", lambda *a: z),
            mock.patch.object(NeuralCompensator, "forward_pass", lambda *a: forward),
            mock.patch.object(NeuralCompensator, "weight_rates", lambda *a: rates),
        ]
    with _patched(patches):
        return float(statistic(trial_times(runner, trials)[0]))


@contextlib.contextmanager
def _patched(patches):
    """Every mock patch of `patches` on while inside (each undone on leaving, also on error)."""
    with contextlib.ExitStack() as stack:
        for patch in patches:
            stack.enter_context(patch)
        yield


class _EmptySystem(LeafSystem):
    """n continuous states with a zero derivative, set in one call."""

    def __init__(self, n: int):
        super().__init__()
        self.DeclareContinuousState(n)
        self._zero = np.zeros(n)

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.SetFromVector(self._zero)


def _integrator_steps(system, config, steps: int) -> float:
    """µs per step of config's integrator on `system` (a Diagram or a lone LeafSystem), over
    `steps` of its step (config's fixed step: the configs run without error control)."""
    simulator = Simulator(system)
    ApplySimulatorConfig(config.simulation.simulator, simulator)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(steps * config.simulation.step)
    return 1e6 * (time.perf_counter() - start) / steps


def _steps_per_trial(config) -> int:
    s = config.simulation
    return round(s.trial_duration / s.step)


def _state_sizes(runner: TrialRunner) -> list[int]:
    """The continuous-state sizes of the diagram's stateful subsystems."""
    sizes = [
        system.GetMyContextFromRoot(runner.context).num_continuous_states()
        for system in runner.diagram.GetSystems()
    ]
    return [n for n in sizes if n]


def _add_integrator(builder, n: int) -> None:
    """A C++ Integrator of n states fed a constant (no Python call when simulated)."""
    integrator = builder.AddSystem(Integrator(n))
    source = builder.AddSystem(ConstantVectorSource(np.ones(n)))
    builder.Connect(source.get_output_port(), integrator.get_input_port())


def integrator_floor(runner: TrialRunner, steps: int = 4000) -> float:
    """µs per step of the configured integrator on empty Python systems with the continuous
    state sizes of the diagram's subsystems, in a Diagram, without loggers or monitor."""
    builder = DiagramBuilder()
    for n in _state_sizes(runner):
        builder.AddSystem(_EmptySystem(n))
    return _integrator_steps(builder.Build(), runner.config, steps)


def math_cost(runner: TrialRunner, repetitions: int) -> float:
    """µs of the pure math behind one derivative evaluation (the closed pose and reduced model,
    G, eq. (6), the KKT solve, eq. (7), the network input, forward pass and rate), called
    directly at the context's values."""
    ctx, config, team = runner.context, runner.config, runner.team
    controller, xx, r, q, _, _, _ = _controller_model(runner)
    n = team.sizes.joints
    plant_params = runner.plant.parameters(runner.plant.GetMyContextFromRoot(ctx))
    c = controller
    zeros_n, lam = np.zeros(n), np.zeros(team.sizes.constraints)
    compensator = runner.compensator
    network = isinstance(compensator, NeuralCompensator)
    if network:
        comp_ctx = compensator.GetMyContextFromRoot(ctx)
        weights = runner.weights()
        delta_v = np.ones(n)

    gains = (c._kp, c._kv, c._kf)
    accel = np.zeros(team.sizes.independent)

    def work(_):
        _, tau, G, Mr, J1 = team.controller_model(xx, r, zeros_n, q, c._params, gains)
        team.plant_outputs(xx, tau, G, plant_params, config.simulation.baumgarte)
        closed_chain.controller_error(
            Mr, J1, c._independent, c._kp, c._kv, c._kf, xx, r, accel, lam
        )
        if network:
            _, trace = compensator.forward_pass(weights, compensator.inputs(comp_ctx))
            compensator.weight_rates(weights, trace, delta_v)

    return 1e6 * _best_per_call(work, repetitions)


def accuracy(config, trials: int) -> tuple[float, float]:
    """(worst relative difference of mu over the first `trials` trials, peak constraint
    residual) of `config` against the same config at a ten times smaller step (the check of
    tests/test_accuracy.py, for any integrator)."""
    reference = copy.deepcopy(config)
    reference.simulation.simulator.max_step_size = config.simulation.step / 10
    runs = []
    for c in (config, reference):
        runner = TrialRunner(c)
        logs = [runner.run_trial(p).metrics() for p in range(1, trials + 1)]
        runs.append((np.array([m["mu"] for m in logs]), max(m["peak_residual"] for m in logs)))
    (mu, residual), (mu_ref, _) = runs
    return float(np.max(np.abs(mu - mu_ref) / mu_ref)), residual


def benchmark(
    overrides,
    trials: int,
    repetitions: int,
    profile: bool,
    floor: bool,
    accuracy_trials: int,
    name: str = "working",
) -> None:
    config = load_config(name, overrides)
    build_start = time.perf_counter()
    runner = TrialRunner(config)
    built = time.perf_counter() - build_start
    s = config.simulation
    print(f"--- {name} {' '.join(overrides)}".rstrip())
    print(
        f"    network {config.network.hidden_sizes}, {s.integration_scheme} at "
        f"{1e3 * s.step:g} ms, trial {s.trial_duration:g} s; build {built:.2f} s"
    )
    # warm-up trial, and the context at its end for the per-evaluation costs
    first = time.perf_counter()
    runner.run_trial(1)
    first = time.perf_counter() - first
    costs = {"diagram": diagram_cost(runner, repetitions)}
    for name in SYSTEMS:
        costs[name] = system_cost(runner, name, repetitions)
    parts = ", ".join(
        f"{name} {cost:.1f}"
        for name, cost in costs.items()
        if cost is not None and name != "diagram"
    )
    print(f"    µs per derivative evaluation: diagram {costs['diagram']:.1f} ({parts})")
    walls, cpu, evaluations, residual = trial_times(runner, trials)
    total = walls.sum()
    simulated = trials * s.trial_duration
    per_trial = np.median(walls)
    derivatives = evaluations[0] * costs["diagram"] * 1e-6
    print(
        f"    first trial {first:.3f} s; {trials} trials: {total:.2f} s wall ({cpu:.2f} s CPU), "
        f"{total / trials:.4f} s per trial (min {walls.min():.4f}, median {per_trial:.4f}), "
        f"real-time factor {simulated / total:.2f}; peak residual {residual:.2e}"
    )
    steps = _steps_per_trial(config)
    print(
        f"    per trial: {evaluations[0]} derivative evaluations ~ {1e3 * derivatives:.1f} ms, "
        f"the rest (integrator, monitor, loggers: {steps} steps) ~ "
        f"{1e3 * (per_trial - derivatives):.1f} ms = "
        f"{1e6 * (per_trial - derivatives) / steps:.0f} µs per step; "
        f"250 trials ~ {250 * per_trial:.1f} s"
    )
    if floor:
        math = math_cost(runner, repetitions)
        stepping = integrator_floor(runner)
        bare = framework_floor(config, min(trials, 10))
        print(
            f"    floor: the math of one evaluation alone {math:.1f} µs "
            f"(x {evaluations[0]} = {1e-3 * math * evaluations[0]:.1f} ms per trial); "
            f"the integrator alone on these state sizes {stepping:.1f} µs per step "
            f"({1e-3 * stepping * steps:.1f} ms per trial); the diagram with its math "
            f"replaced by constants {1e3 * bare:.1f} ms per trial (250 trials ~ "
            f"{250 * bare:.1f} s)"
        )
    if accuracy_trials:
        worst, peak = accuracy(config, accuracy_trials)
        print(
            f"    accuracy: mu over {accuracy_trials} trials within {worst:.2e} (relative) of "
            f"the same run at a {1e3 * s.step / 10:g} ms step; peak residual {peak:.2e}"
        )
    if profile:
        profiler = cProfile.Profile()
        profiler.enable()
        runner.run_trial(trials + 1)
        profiler.disable()
        stream = io.StringIO()
        pstats.Stats(profiler, stream=stream).sort_stats("tottime").print_stats(18)
        print("    profile of one trial (by own time):")
        print(
            "\n".join(
                "      " + line for line in stream.getvalue().splitlines()[6:] if line.strip()
            )
        )


# ---------------------------------------------------------------- --spatial


def _spatial_path(config, team, label: str, trials: int, repetitions: int):
    """Times one spatial team (a path) in the config's diagram: its calculations, each system
    per evaluation, `trials` trials. Returns (µs per derivative evaluation, s per trial, the
    trials' mu)."""
    with mock.patch.object(spatial, "load_spatial_team", lambda name: team):
        runner = TrialRunner(config)
    first = time.perf_counter()
    runner.run_trial(1)
    first = time.perf_counter() - first
    state = runner.plant.GetMyContextFromRoot(runner.context).get_continuous_state_vector()
    x = state.CopyToVector()
    n = team.sizes.joints
    q, qdot = x[:n], x[n:]
    q2dot = qdot[list(team.independent)]
    tau, G = np.zeros(n), np.zeros((n, team.sizes.constraints))
    true, nominal = team.true_parameters, team.nominal_parameters
    guess = q + 1e-4  # Newton from a pose one step away, as the controller's warm start
    q2 = q[list(team.independent)]
    kernels = {
        "terms (M, h, phi, J, Jdot v)": lambda: team.terms(q, qdot, true),
        "plant_solution (+ KKT)": lambda: team.plant_solution(q, qdot, tau, G, true, 20.0),
        "manifold_model (eq. 3)": lambda: team.manifold_model(q, q2dot, nominal),
        "solve_closure (Newton, warm)": lambda: team.solve_closure(q2, guess),
        "residual_and_jacobian": lambda: team.residual_and_jacobian(q),
    }
    timed = ", ".join(
        f"{name} {1e6 * _best_per_call(lambda _, b=body: b(), repetitions):.1f}"
        for name, body in kernels.items()
    )
    costs = {"diagram": diagram_cost(runner, repetitions)}
    for name in SYSTEMS:
        costs[name] = system_cost(runner, name, repetitions)
    parts = ", ".join(
        f"{name} {cost:.1f}"
        for name, cost in costs.items()
        if cost is not None and name != "diagram"
    )
    walls, cpu, mus, evaluations = [], time.process_time(), [], 0
    integrator = runner.simulator.get_integrator()
    for p in range(1, trials + 1):
        started = time.perf_counter()
        log = runner.run_trial(p)
        walls.append(time.perf_counter() - started)
        evaluations = integrator.get_num_derivative_evaluations()
        mus.append(log.metrics()["mu"])
    cpu = time.process_time() - cpu
    walls = np.array(walls)
    print(f"    {label}:")
    print(f"      µs per call: {timed}")
    print(f"      µs per derivative evaluation: diagram {costs['diagram']:.1f} ({parts})")
    print(
        f"      first trial {first:.3f} s (compiles on a cold cache); {trials} trials: "
        f"{walls.sum():.2f} s wall ({cpu:.2f} s CPU), {np.median(walls):.3f} s per trial "
        f"(median; min {walls.min():.3f}), {evaluations} derivative evaluations per trial"
    )
    return costs["diagram"], float(np.median(walls)), np.array(mus)


def kernels_in_trial(config, trials: int) -> tuple[dict, float]:
    """µs per derivative evaluation that each compiled call of a spatial team's systems takes
    inside its trials (its numba dispatch, the boxing of its results and its arithmetic, with
    the caches as the diagram leaves them), each call timed by a wrapper (~0.2 µs of its own);
    and the trials' median s per trial with the wrappers on."""
    from mm_drake.chain import network

    runner = TrialRunner(config)
    runner.run_trial(1)
    spent: dict[str, float] = {}
    calls = {
        "controller: Newton + eq. 3 + eq. 6 (_controller_model)": (spatial, "_controller_model"),
        "plant: M, h, J, Jdot v + KKT (_plant_outputs)": (spatial, "_plant_outputs"),
        "controller: eq. 7 (controller_error)": (closed_chain, "controller_error"),
        "network forward": (network, "network_forward"),
        "network weight rate (eq. 16)": (network, "network_rate"),
        "network inputs (normalized_inputs)": (compensator_module, "normalized_inputs"),
        "plant: residual output (_call_residual_and_jacobian)": (
            spatial,
            "_call_residual_and_jacobian",
        ),
    }

    def timed(label, body):
        def call(*args):
            started = time.perf_counter()
            out = body(*args)
            spent[label] = spent.get(label, 0.0) + time.perf_counter() - started
            return out

        return call

    patches = [
        mock.patch.object(module, name, timed(label, getattr(module, name)))
        for label, (module, name) in calls.items()
    ]
    with _patched(patches):
        walls, _, evaluations, _ = trial_times(runner, trials)
    total = sum(evaluations)
    return {label: 1e6 * spent.get(label, 0.0) / total for label in calls}, float(np.median(walls))


def spatial_benchmark(overrides, trials: int, repetitions: int, name: str = "spatial-pair"):
    """A spatial config (default spatial-pair: two 6-joint arms from arm6.urdf holding a box)
    on both paths in one run: its team as it was (mm_drake.teams.spatial_calculator: MultibodyPlant
    from Python at each evaluation) and compiled (mm_drake.chain.spatial_kernel), then three-arms'
    derivative evaluation for scale. Both paths run the same trials (a warm-up trial 1, then
    trials 1..N from the weights it learned): their mu agree as far as the problem's
    conditioning keeps rounding differences small."""
    config = load_config(name, overrides)
    compiled = config.team()
    calculator = CalculatorTeam(compiled.description)
    s = config.simulation
    print(f"--- {name} {' '.join(overrides)}".rstrip())
    print(
        f"    {compiled.sizes.joints} joints, {compiled.sizes.constraints} constraints, network "
        f"{config.network.hidden_sizes}, {s.integration_scheme} at {1e3 * s.step:g} ms, "
        f"trial {s.trial_duration:g} s; load average "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores"
    )
    before = _spatial_path(
        config, calculator, "MultibodyPlant from Python (before)", trials, repetitions
    )
    after = _spatial_path(config, compiled, "compiled (spatial_kernel)", trials, repetitions)
    three = TrialRunner(load_config("three-arms", overrides))
    three.run_trial(1)
    three_cost = diagram_cost(three, repetitions)
    three_trial = float(np.median(trial_times(three, max(trials, 1))[0]))
    relative = np.abs(after[2] - before[2]) / np.abs(before[2]) if trials else np.zeros(1)
    print(
        f"    three-arms: diagram {three_cost:.1f} µs per derivative evaluation, "
        f"{three_trial:.3f} s per trial (median)"
    )
    floors = {
        label: framework_floor(load_config(label, overrides), max(min(trials, 10), 1))
        for label in (name, "three-arms")
    }
    print(
        "    with the math free (framework_floor: the team's kernels, eq. 7 and the network "
        "replaced by constants; Drake's dispatch, the integrator, monitor and loggers kept): "
        + ", ".join(f"{label} {floor:.3f} s per trial" for label, floor in floors.items())
    )
    design_floor(config, name, max(min(trials, 10), 1), repetitions)
    inside, per_trial = kernels_in_trial(config, max(min(trials, 10), 1))
    print(
        f"    the compiled calls inside {name}'s trials (kernels_in_trial), µs per derivative "
        f"evaluation: {'; '.join(f'{label} {cost:.1f}' for label, cost in inside.items())}; "
        f"together {sum(inside.values()):.1f} ({per_trial:.3f} s per trial with the timers on)"
    )
    print(
        f"    compiled / before: diagram {after[0] / before[0]:.3f}, per trial "
        f"{after[1] / before[1]:.3f}; compiled / three-arms: diagram "
        f"{after[0] / three_cost:.2f}; mu of {trials} trials: largest relative difference "
        f"{relative.max():.2e} (per trial: "
        f"{' '.join(f'{x:.1e}' for x in relative)})"
    )


# ---------------------------------------------------------------- --spatial: the design's floor
# What the five Python systems cost when their math is free, in parts: the integrator's own
# arithmetic on the Diagram's state, Drake's dispatch of the Python callbacks, and the compiled
# kernels' arithmetic alone; together a lower bound of this design's trial on this machine.


def integrator_parts(
    runner: TrialRunner, steps: int = 2000, repeats: int = 5
) -> tuple[dict[str, float], int]:
    """µs per step of the configured integrator on the diagram's continuous states, three ways:
    in a Diagram of C++ systems (an Integrator per stateful subsystem, fed a constant: no
    Python call at all), in a Diagram of empty Python systems (integrator_floor), and all of the
    states in one LeafSystem simulated alone (no Diagram: its state is one BasicVector rather
    than the Diagram's Supervector of the subsystems' states). Each the best of `repeats`;
    with the number of states."""
    sizes = _state_sizes(runner)
    builder = DiagramBuilder()
    for n in sizes:
        _add_integrator(builder, n)
    diagram, leaf = builder.Build(), _EmptySystem(sum(sizes))
    measures = {
        "C++ systems in a Diagram": lambda: _integrator_steps(diagram, runner.config, steps),
        "empty Python systems in a Diagram": lambda: integrator_floor(runner, steps),
        "one LeafSystem alone": lambda: _integrator_steps(leaf, runner.config, steps),
    }
    # in rounds, each of the three once a round: a slow stretch of the host falls on all three
    rounds = [{name: measure() for name, measure in measures.items()} for _ in range(repeats)]
    return {name: min(r[name] for r in rounds) for name in measures}, sum(sizes)


def monitor_cost(runner: TrialRunner, repetitions: int) -> float:
    """µs per call of the runner's monitor on its context as a trial leaves it (the ports it
    reads cached, as after a step): its Python body; Drake's call of it is a callback."""
    return 1e6 * _best_per_call(lambda _: runner._monitor(runner.context), repetitions)


def logger_cost(runner: TrialRunner, steps: int = 2000, repeats: int = 5) -> float:
    """µs per step that the diagram's loggers cost on their own: the same loggers (sizes and
    publish period) on C++ sources beside an Integrator, less the Integrator alone, each the
    best of `repeats` taken in turn. What they log is computed anyway: the state after a step,
    where the loggers read it, is where the integrator's next step evaluates first, from the
    same cache."""
    config = runner.config
    sizes = [
        system.get_input_port(0).size()
        for system in runner.diagram.GetSystems()
        if system.get_name().endswith("_log")
    ]

    def diagram(logged: bool):
        builder = DiagramBuilder()
        _add_integrator(builder, 1)
        for n in sizes if logged else ():
            source = builder.AddSystem(ConstantVectorSource(np.ones(n)))
            LogVectorOutput(source.get_output_port(), builder, config.simulation.publish_period)
        return builder.Build()

    logged, bare = diagram(True), diagram(False)
    rounds = [
        (_integrator_steps(logged, config, steps), _integrator_steps(bare, config, steps))
        for _ in range(repeats)
    ]
    return min(r[0] for r in rounds) - min(r[1] for r in rounds)


class _Source(_EmptySystem):
    """An empty system with one output whose Python calc does nothing (the callback alone: the
    calls a real one makes, such as SetFromVector, are priced apart)."""

    def __init__(self, n: int):
        super().__init__(n)
        self.DeclareVectorOutputPort(
            "y", n, lambda context, out: None, prerequisites_of_calc={self.xc_ticket()}
        )


class _Reader(_EmptySystem):
    """An empty system that evaluates `inputs` input ports in its derivatives."""

    def __init__(self, n: int, inputs: int):
        super().__init__(1)
        self._ports = [self.DeclareVectorInputPort(f"u{i}", n) for i in range(inputs)]

    def DoCalcTimeDerivatives(self, context, derivatives):
        for port in self._ports:
            port.Eval(context)
        derivatives.SetFromVector(self._zero)


def dispatch_unit_costs(repetitions: int, n: int = 12) -> tuple[float, float]:
    """(µs per Python output callback that Drake calls, µs per Eval from Python of an input
    whose value is cached), from the derivatives of a Python source feeding a Python reader
    with 0, 1 and 4 input ports (all on the one output)."""

    def cost(inputs: int) -> float:
        builder = DiagramBuilder()
        source = builder.AddSystem(_Source(n))
        reader = builder.AddSystem(_Reader(n, inputs))
        for i in range(inputs):
            builder.Connect(source.get_output_port(), reader.get_input_port(i))
        diagram = builder.Build()
        context = diagram.CreateDefaultContext()
        states = (np.zeros(n + 1), np.full(n + 1, 1e-9))
        return _net_cost(
            lambda k: context.SetContinuousState(states[k & 1]),
            lambda: diagram.EvalTimeDerivatives(context),
            repetitions,
        )

    none, one, four = cost(0), cost(1), cost(4)
    per_eval = max(four - one, 0.0) / 3
    return max(one - none - per_eval, 0.0), per_eval


def dispatch_counts(runner: TrialRunner) -> tuple[float, float, float] | None:
    """(Python callbacks Drake makes, Evals the Python systems make, their other calls of
    pydrake: SetFromVector, get_value, context accessors, ...) per derivative evaluation in one
    trial, from a cProfile of it: a callback is a call of a Python function by one of
    pydrake's built-ins (AdvanceTo, Eval, ...). The monitor's own calls are left out (its body
    is timed whole: monitor_cost). Read from the profiler's raw entries: pstats merges the
    three Evals (of an input port, an output port, a cache entry), which share one name. None
    where the profiler does not see pydrake's built-ins at all (Python 3.12 with drake 1.58's
    pybind11: its functions are no C functions to cProfile)."""
    profile = cProfile.Profile()
    profile.enable()
    runner.run_trial(2)
    profile.disable()
    evaluations = runner.simulator.get_integrator().get_num_derivative_evaluations()
    callbacks = evals = others = 0

    def pydrake_calls(entry):
        """(Evals, other pydrake calls) among the direct calls of a profiler entry."""
        subs = [sub for sub in entry.calls or () if isinstance(sub.code, str)]
        subs = [sub for sub in subs if "pydrake" in sub.code]
        eval_calls = sum(sub.callcount for sub in subs if _is_eval(sub.code))
        return eval_calls, sum(sub.callcount for sub in subs) - eval_calls

    for entry in profile.getstats():
        code = entry.code
        if isinstance(code, str) and "pydrake" in code:
            if _is_eval(code):
                evals += entry.callcount
            elif "AdvanceTo" not in code:
                others += entry.callcount
            callbacks += sum(
                sub.callcount for sub in entry.calls or () if not isinstance(sub.code, str)
            )
        elif not isinstance(code, str) and code.co_name == "_monitor":
            monitor_evals, monitor_others = pydrake_calls(entry)
            evals -= monitor_evals
            others -= monitor_others
    if not evals:
        return None
    return callbacks / evaluations, evals / evaluations, others / evaluations


def _is_eval(name: str) -> bool:
    return name.endswith("pydrake.systems.framework.Eval>")


def accessor_cost(repetitions: int, n: int = 12) -> float:
    """µs per call of pydrake's small accessors, the mean of three the systems make at every
    evaluation: a leaf context's get_continuous_state_vector, the vector's get_value, and an
    output's SetFromVector."""
    system = _Source(n)
    context = system.CreateDefaultContext()
    output = system.get_output_port().Allocate().get_mutable_value()
    value = np.zeros(n)
    calls = (
        lambda _: context.get_continuous_state_vector(),
        lambda _: context.get_continuous_state_vector().get_value(),
        lambda _: output.SetFromVector(value),
    )
    _, both, setting = (_best_per_call(call, repetitions) for call in calls)
    # the second timing holds the first call too: (first + (both - first) + setting) / 3
    return 1e6 * (both + setting) / 3


def _kernel_loop(kernel):
    """A compiled loop calling `kernel(*arguments)` `count` times: the kernel's arithmetic with
    no numba dispatch, no boxing of its results and no Python between the calls. Valid for
    kernels that allocate their results, as every kernel here does (an allocation is a call
    LLVM keeps): the call of a pure kernel that allocates nothing could be hoisted out of the
    loop."""
    import numba

    @numba.njit
    def loop(count, arguments):
        for _ in range(count):
            kernel(*arguments)

    return loop


def _eq7_arguments(runner: TrialRunner) -> tuple:
    """closed_chain.controller_error's arguments as the controller passes them, at the
    runner's context: its cached control (M~, J1, x, r), gains, the estimate and the force."""
    controller = runner.controller
    inside = controller.GetMyContextFromRoot(runner.context)
    control = controller._control.Eval(inside)
    measured = [controller.GetInputPort(name).Eval(inside) for name in ("acceleration", "lambda")]
    return tuple(
        np.array(a)
        for a in (control.M_reduced, control.J1, controller._independent, controller._kp,
                  controller._kv, controller._kf, control.x, control.r, *measured)
    )  # fmt: skip


def kernel_arithmetic(runner: TrialRunner, repetitions: int) -> dict[str, tuple[float, float]]:
    """label -> (µs per call of a spatial team's compiled kernel from a compiled loop, calls
    per derivative evaluation), at the values its system has at the end of the runner's last
    trial (Newton from a pose 1e-4 rad away, as the controller's warm start)."""
    from mm_drake.chain import network

    team, root = runner.team, runner.context
    plant, controller = runner.plant, runner.controller
    compensator = runner.compensator
    n = team.sizes.joints

    def inputs(system, *names):
        """The ports' values in the diagram; zeros for one left unconnected (v without a
        compensator: the controller reads zeros then)."""
        context = system.GetMyContextFromRoot(root)
        ports = [system.GetInputPort(name) for name in names]
        return [
            np.array(port.Eval(context), float) if port.HasValue(context) else np.zeros(port.size())
            for port in ports
        ]

    x, r, v = inputs(controller, "state", "reference", "v")
    (acceleration,) = inputs(controller, "acceleration")
    tau, gain = inputs(plant, "tau", "force_gain")
    kp, kv, kf = controller._gains
    true = np.array(plant.parameters(plant.GetMyContextFromRoot(root)), float)
    q = team.controller_model(x, r, v, x[:n], controller._params, controller._gains)[0]
    control = (team._tree, x, r, v, q + 1e-4, controller._params, kp, kv, kf,
               team._dependent, team._independent, team._tolerance, team._iterations)  # fmt: skip
    # the residual output: once per step (the evaluations of the last trial)
    evaluations = runner.simulator.get_integrator().get_num_derivative_evaluations()
    steps_per_evaluation = _steps_per_trial(runner.config) / evaluations
    calls = {
        "controller: Newton + eq. 3 + eq. 6": (spatial._controller_model, control, 1.0),
        "plant: M, h, J, Jdot v + KKT": (
            spatial._plant_outputs,
            (team._tree, x, tau, gain.reshape(n, -1), true, plant._stabilization),
            1.0,
        ),
        "controller: eq. 7": (closed_chain.controller_error, _eq7_arguments(runner), 1.0),
        "plant: residual": (
            spatial._call_residual_and_jacobian,
            (team._tree, x[:n].copy(), team.sizes.constraints),
            steps_per_evaluation,
        ),
    }
    if isinstance(compensator, NeuralCompensator):
        fast = compensator._fast
        weights = np.array(runner.weights(), float)
        input_arguments = (x, acceleration, compensator._q2, compensator._q2dot,
                           compensator._centre, compensator._scale)  # fmt: skip
        z = network.normalized_inputs(*input_arguments)
        _, trace = fast.forward(weights, z)
        context = compensator.GetMyContextFromRoot(root)
        (delta_v,) = inputs(compensator, "delta_v")
        shape = (fast._sizes, fast._unit_scale, fast._biases)
        calls["network inputs"] = (network.normalized_inputs, input_arguments, 1.0)
        calls["network forward"] = (network.network_forward, (weights, z, *shape), 1.0)
        calls["network weight rate"] = (
            network.network_rate,
            (weights, trace, delta_v, compensator.trial_rate(context), *shape),
            1.0,
        )
    costs = {}
    for label, (kernel, arguments, per) in calls.items():
        loop = _kernel_loop(kernel)
        loop(1, arguments)  # compiles the loop
        seconds = _best_per_call(lambda _, f=loop, a=arguments: f(repetitions, a), 1, rounds=20)
        costs[label] = (1e6 * seconds / repetitions, per)
    return costs


def call_overhead(runner: TrialRunner, repetitions: int) -> tuple[float, float, float]:
    """µs per call of eq. (7)'s kernel (closed_chain.controller_error, one small compiled call
    of every evaluation) at the controller's values: from a compiled loop (its arithmetic),
    from Python in a loop (+ numba's dispatch and the boxing of its result), and from Python
    with the plant's evaluation (its own context, inputs fixed) between the calls, as in a
    trial (+ the caches that other code leaves cold)."""
    plant = runner.plant
    arguments = _eq7_arguments(runner)
    kernel = closed_chain.controller_error
    loop = _kernel_loop(kernel)
    loop(1, arguments)
    alone = _best_per_call(lambda _: loop(repetitions, arguments), 1, rounds=20) / repetitions
    hot = _best_per_call(lambda _: kernel(*arguments), repetitions)
    context, _ = _standalone_context(runner, plant)
    x0 = context.get_continuous_state_vector().CopyToVector()
    states = (x0, x0 * (1.0 + 1e-12))
    spent = []

    def between(k):
        context.SetContinuousState(states[k & 1])
        plant.EvalTimeDerivatives(context)
        started = time.perf_counter()
        kernel(*arguments)
        spent.append(time.perf_counter() - started)

    for k in range(repetitions):
        between(k)
    return 1e6 * alone, 1e6 * hot, 1e6 * float(np.median(spent))


def design_floor(config, name: str, trials: int, repetitions: int) -> None:
    """Prints where the time of a trial goes when the math is free, and the lower bound of a
    trial of this design (the floor plus the kernels' arithmetic alone) on this machine."""
    runner = TrialRunner(config)
    runner.run_trial(1)
    steps = _steps_per_trial(config)
    # the fastest of the trials, here and in every part: what the machine gives without
    # interference (a shared host slows some stretches of a run down by 2x)
    floor = framework_floor(config, max(trials, 3), statistic=np.min)
    walls, _, counts, _ = trial_times(runner, max(trials, 3))
    trial, evaluations = float(np.min(walls)), counts[-1]
    monitor = monitor_cost(runner, repetitions)
    loggers = logger_cost(runner)
    integrator, states = integrator_parts(runner)
    callback, per_eval = dispatch_unit_costs(repetitions)
    dispatch_counted = dispatch_counts(runner)
    accessor = accessor_cost(repetitions)
    arithmetic = kernel_arithmetic(runner, repetitions)
    compute = sum(cost * per for cost, per in arithmetic.values())
    overhead = call_overhead(runner, repetitions)
    # again at the end, some 30 s later: a slow stretch of the host can outlast one batch
    floor = min(floor, framework_floor(config, max(trials, 3), statistic=np.min))
    print(
        f"    where {name}'s trial goes with its math free ({steps} steps, {evaluations} "
        "derivative evaluations per trial; each figure the fastest of its repeats):"
    )
    print(
        f"      the integrator's arithmetic on the {states} continuous "
        f"states, µs per step: {integrator['C++ systems in a Diagram']:.1f} in a Diagram of "
        f"C++ systems ({integrator['C++ systems in a Diagram'] * steps / 1e3:.1f} ms per "
        f"trial), {integrator['empty Python systems in a Diagram']:.1f} with empty Python "
        f"systems, {integrator['one LeafSystem alone']:.1f} in one LeafSystem alone (no "
        "Diagram)"
    )
    callbacks, evals, others = dispatch_counted or (0.0, 0.0, 0.0)
    dispatch = callbacks * callback + evals * per_eval
    if dispatch_counted is None:
        print(
            "      Drake's dispatch and the other pydrake calls: not counted on this Python "
            "(its profiler does not see pydrake's functions); a Python callback costs "
            f"{callback:.2f} µs, an Eval {per_eval:.2f}, an accessor about {accessor:.2f}"
        )
    else:
        print(
            f"      Drake's dispatch: {callbacks:.1f} Python callbacks and {evals:.1f} Evals per "
            f"derivative evaluation, at {callback:.2f} and {per_eval:.2f} µs each: "
            f"{dispatch:.1f} µs per evaluation ({dispatch * evaluations / 1e3:.1f} ms per trial)"
        )
    print(
        f"      the monitor's Python body: {monitor:.1f} µs per step ({monitor * steps / 1e3:.1f} "
        f"ms per trial; Drake's call of it is one of the callbacks); the loggers on their own: "
        f"{loggers:.1f} µs per step ({loggers * steps / 1e3:.1f} ms per trial)"
    )
    if dispatch_counted is not None:
        print(
            f"      the Python systems' other calls of pydrake: {others:.1f} per derivative "
            f"evaluation (SetFromVector, get_value, context accessors, ...), at about "
            f"{accessor:.2f} µs each: {others * accessor * evaluations / 1e3:.1f} ms per trial"
        )
    known = integrator["C++ systems in a Diagram"] * steps
    known += (dispatch + others * accessor) * evaluations
    rest = floor - (known + (monitor + loggers) * steps) / 1e6
    print(
        f"      the whole diagram with its math replaced by constants (framework_floor): "
        f"{floor:.3f} s per trial; of it, besides the above, {1e3 * rest:.1f} ms (the systems' "
        f"Python code itself, the Simulator's steps"
        f"{', the dispatch and the other pydrake calls' if dispatch_counted is None else ''})"
    )
    print(
        "      the compiled kernels' arithmetic alone (called from a compiled loop: no "
        "dispatch, no boxing), µs per call: "
        + "; ".join(f"{label} {cost:.1f}" for label, (cost, _) in arithmetic.items())
        + f"; {compute:.1f} µs per derivative evaluation ({compute * evaluations / 1e3:.1f} ms "
        "per trial)"
    )
    print(
        "      one small compiled call (eq. 7, closed_chain.controller_error), µs: "
        f"{overhead[0]:.2f} from a compiled loop, {overhead[1]:.2f} from Python in a loop, "
        f"{overhead[2]:.2f} from Python with the plant's evaluation between the calls"
    )
    print(
        f"      lower bound of a trial of this design here: {floor:.3f} + "
        f"{compute * evaluations / 1e6:.3f} = {floor + compute * evaluations / 1e6:.3f} s "
        f"(the fastest trial took {trial:.3f} s)"
    )


def rounding_sensitivity(overrides, trials: int, name: str = "spatial-pair") -> None:
    """How far a spatial config's mu moves when only rounding changes: the MultibodyPlant path
    (spatial_calculator) as it is, and with its true inertial values scaled by (1 + 1e-15),
    the same `trials` trials from the same initial weights."""
    config = load_config(name, [*overrides, f"trials={trials}"])
    description = config.team().description
    runs = []
    for scale in (1.0, 1.0 + 1e-15):
        team = CalculatorTeam(description)
        team.true_parameters = team.true_parameters * scale
        with mock.patch.object(spatial, "load_spatial_team", lambda name, t=team: t):
            runs.append(np.array([row["mu"] for row in run_trials(config)]))
    relative = np.abs(runs[1] - runs[0]) / np.abs(runs[0])
    print(f"--- rounding: {name} {' '.join(overrides)}".rstrip())
    print(
        f"    mu of trials 1..{trials}, the true inertial values x (1 + 1e-15) against as they "
        f"are (MultibodyPlant path), relative: {' '.join(f'{x:.1e}' for x in relative)}"
    )


# ---------------------------------------------------------------- --end-to-end


class _Stopwatch:
    """Wraps methods of a class to add their wall and CPU times to a named phase while in
    use."""

    def __init__(self):
        self.totals: dict[str, float] = {}
        self.cpu: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self._patches = []

    def wrap(self, owner, method: str, phase: str) -> None:
        original = getattr(owner, method)

        def timed(*args, **kwargs):
            started, cpu = time.perf_counter(), time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                self.totals[phase] = self.totals.get(phase, 0.0) + time.perf_counter() - started
                self.cpu[phase] = self.cpu.get(phase, 0.0) + time.process_time() - cpu
                self.calls[phase] = self.calls.get(phase, 0) + 1

        self._patches.append(mock.patch.object(owner, method, timed))

    def __enter__(self):
        for patch in self._patches:
            patch.start()
        return self

    def __exit__(self, *exc):
        for patch in self._patches:
            patch.stop()


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed_subprocess(command, repeat: int = 1, env=None) -> tuple[float, float, str]:
    """(the smallest wall time over `repeat` runs in s, the CPU time of that run in s, the last
    run's stdout); raises on a non-zero exit with the command's stderr."""
    best, best_cpu, out = float("inf"), 0.0, ""
    for _ in range(repeat):
        started, cpu = time.perf_counter(), _children_cpu()
        done = subprocess.run(command, check=False, capture_output=True, text=True, env=env)
        wall = time.perf_counter() - started
        if wall < best:
            best, best_cpu = wall, _children_cpu() - cpu
        if done.returncode:
            raise SystemExit(
                f"benchmark: {' '.join(map(str, command))} exited "
                f"{done.returncode}: {done.stderr.strip()}"
            )
        out = done.stdout
    return best, best_cpu, out


# What the CLI's `run` imports before its first trial (mm_drake.cli, then in _run config and
# trials), timed inside a fresh interpreter.
_IMPORTS = (
    "import time; t = time.perf_counter(); import mm_drake.cli; "
    "from mm_drake.config.schema import load_config; from mm_drake.studies.run import "
    "run_experiment; "
    "print(time.perf_counter() - t)"
)


def end_to_end(overrides, trials: int) -> None:
    from mm_drake.testing.numpy_loop import run_numpy_loop

    python = sys.executable
    command = pathlib.Path(python).with_name("mm-drake")
    sets = [item for o in overrides for item in ("--set", o)]
    print(
        f"--- end to end: mm-drake run --config working --trials {trials} {' '.join(sets)}".rstrip()
    )
    print(
        f"    load average (1, 5, 15 min) {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
        f"on {os.cpu_count()} cores (a shared machine: other jobs change these figures)"
    )
    with tempfile.TemporaryDirectory(prefix="mm_drake_benchmark_") as tmp:
        tmp = pathlib.Path(tmp)
        # the real command, as a user runs it
        wall, wall_cpu, out = _timed_subprocess(
            [
                command,
                "run",
                "--config",
                "working",
                "--trials",
                str(trials),
                "--out",
                tmp / "cli",
                *sets,
            ]
        )
        found = re.search(r"([\d.]+) s of trials", out)
        own = f"; it reports {found.group(1)} s of trials" if found else ""
        print(f"    the command: {wall:.2f} s wall ({wall_cpu:.2f} s CPU{own})")

        # its phases, in this process, in the CLI's order
        interpreter = _timed_subprocess([python, "-c", "pass"], repeat=3)[0]
        imports = min(float(_timed_subprocess([python, "-c", _IMPORTS])[2]) for _ in range(3))
        out_dir = tmp / "phases"
        started = time.perf_counter()
        config = load_config("working", [*overrides, f"trials={trials}"])
        configured = time.perf_counter() - started
        watch = _Stopwatch()
        watch.wrap(ResultsDirectory, "start", "results")
        watch.wrap(TrialRunner, "__init__", "build")
        watch.wrap(TrialRunner, "run_trial", "trials")
        watch.wrap(ResultsDirectory, "record", "results")
        started = time.perf_counter()
        with watch:
            rows = run_trials(config, out_dir, progress=lambda row, total: None)
        experiment = time.perf_counter() - started
        figures_imported = "matplotlib" in sys.modules
        started = time.perf_counter()
        from mm_drake.report.claims import report

        (out_dir / "claims.md").write_text(report(out_dir) + "\n")
        claims = time.perf_counter() - started
        started = time.perf_counter()
        from mm_drake.report import animation
        from mm_drake.report.figures import make_figures

        drawing = _Stopwatch()  # make_figures imports animate_trial when it animates
        drawing.wrap(animation, "animate_trial", "animations")
        with drawing:
            written = make_figures(out_dir, animate=True)
        figures = time.perf_counter() - started
        animations = drawing.totals.get("animations", 0.0)

        # the plain numpy loop, the same trials
        cpu = time.process_time()
        numpy = run_numpy_loop(config, trials)
        numpy_cpu = time.process_time() - cpu

    t = watch.totals
    simulated = t["trials"]
    rest = experiment - t["build"] - simulated - t["results"]
    startup = interpreter + imports + configured + t["build"]
    phases = startup + simulated + t["results"] + rest + claims + figures
    print(
        f"    phases (in process): start-up {startup:.2f} s (interpreter {interpreter:.2f}, "
        f"imports {imports:.2f}, load_config {configured:.3f}, build {t['build']:.2f}); "
        f"trials {simulated:.2f} s ({watch.cpu['trials']:.2f} s CPU; "
        f"{simulated / trials:.3f} s each, {len(rows)} run); "
        f"writing results {t['results']:.3f} s ({watch.calls['results'] - 1} records); "
        f"metrics and bookkeeping {rest:.3f} s; "
        f"claims {claims:.2f} s; figures {figures:.2f} s ({len(written)} files, of which "
        f"{drawing.calls.get('animations', 0)} animations {animations:.2f} s"
        f"{'' if figures_imported else '; the import of matplotlib included'}); "
        f"sum {phases:.2f} s"
    )
    per_trial = np.array([r["wall_time"] for r in numpy.rows])
    print(
        f"    plain numpy loop (RK4 at {1e3 * config.simulation.step:g} ms): "
        f"{numpy.wall_time:.2f} s for {trials} trials ({numpy_cpu:.2f} s CPU; "
        f"{np.median(per_trial):.3f} s per trial, "
        f"median; 250 trials ~ {250 * np.median(per_trial):.0f} s); last mu "
        f"{numpy.rows[-1]['mu']:.4f} (diagram {rows[-1]['mu']:.4f})"
    )
    print(
        f"    ratio numpy loop / the command {numpy.wall_time / wall:.2f} wall, "
        f"{numpy_cpu / wall_cpu:.2f} CPU; numpy loop / the diagram's trials alone "
        f"{numpy.wall_time / simulated:.2f} wall, {numpy_cpu / watch.cpu['trials']:.2f} CPU"
    )


# ---------------------------------------------------------------- --cold

COLD_CONFIGS = ("working", "three-arms", "spatial-pair")

# Runs `mm-drake ARGS` (mm_drake.cli.main) in this fresh interpreter with a listener on numba's
# compile events, then writes to argv[1] (JSON): the CPU time of the top-level compiles, the
# kernels compiled (every nested compile counted), the own compile CPU of the costliest ones and
# the command's exit code.
_COLD_PROBE = """
import json, sys, time
from numba.core import event
stack, own, count = [], {}, 0
class Listener(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        stack.append([f"{f.__module__}.{f.__qualname__}", time.process_time(), 0.0])
    def on_end(self, ev):
        global count
        name, started, nested = stack.pop()
        spent = time.process_time() - started
        own[name] = own.get(name, 0.0) + spent - nested
        count += 1
        if stack:
            stack[-1][2] += spent
event.register("numba:compile", Listener())
from mm_drake.cli import main
code = main(sys.argv[2:])
top = sorted(own.items(), key=lambda item: -item[1])
with open(sys.argv[1], "w") as out:
    json.dump({"compile_cpu": sum(own.values()), "compiled": count, "top": top[:6],
               "code": code}, out)
"""


def _probe_run(args, cache: str, tmp: pathlib.Path, label: str) -> dict:
    """`mm-drake ARGS` in a fresh interpreter (NUMBA_CACHE_DIR=cache if given): wall and CPU time
    (s) and _COLD_PROBE's figures."""
    report = tmp / f"{label}.json"
    env = {**os.environ, **({"NUMBA_CACHE_DIR": cache} if cache else {})}
    started, cpu = time.perf_counter(), _children_cpu()
    done = subprocess.run(
        [sys.executable, "-c", _COLD_PROBE, str(report), *map(str, args)],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    wall, cpu = time.perf_counter() - started, _children_cpu() - cpu
    if done.returncode or not report.exists():
        raise SystemExit(f"benchmark: mm-drake {' '.join(map(str, args))}: {done.stderr.strip()}")
    return {**json.loads(report.read_text()), "wall": wall, "cpu": cpu}


def _cold_row(label: str, run: dict) -> str:
    top = ", ".join(f"{name.split('.', 1)[1]} {spent:.1f}" for name, spent in run["top"][:4])
    return (
        f"    {label}: {run['wall']:.1f} s wall, {run['cpu']:.1f} s CPU; "
        f"{run['compiled']} kernels compiled in "
        f"{run['compile_cpu']:.1f} s CPU" + (f" (most: {top})" if top else "")
    )


def _import_costs() -> str:
    """The start-up pieces, each the best of 2 fresh interpreters (its start included): s of
    wall time."""
    pieces = {
        "python": "pass",
        "numba": "import numba",
        "pydrake (systems, multibody)": "import pydrake.systems.framework, pydrake.multibody.plant",
        "torch (not imported by a run)": "import torch",
        "mm_drake's run path": "import mm_drake.cli, mm_drake.config.schema, mm_drake.studies.run",
    }
    costs = []
    for name, code in pieces.items():
        wall = _timed_subprocess([sys.executable, "-c", code], repeat=2)[0]
        costs.append(f"{name} {wall:.2f}")
    return ", ".join(costs)


def cold_start(configs) -> None:
    """Per team kind: `mm-drake run --trials 1 --no-figures` with an empty numba cache, then
    again with the cache it filled; then what scripts/setup.sh does (python -m
    mm_drake.studies.precompile into an empty cache) and the first `mm-drake run --trials 3` after
    it."""
    print(
        f"--- cold start: load average (1, 5, 15 min) "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores (a shared "
        "machine: CPU time is the steadier figure)"
    )
    print(f"    start-up imports, s wall: {_import_costs()}")
    with tempfile.TemporaryDirectory(prefix="mm_drake_cold_") as tmp:
        tmp = pathlib.Path(tmp)
        for name in configs:
            cache = tempfile.mkdtemp(dir=tmp, prefix="numba_")
            args = ["run", "--config", name, "--trials", "1", "--no-figures", "--quiet"]
            print(f"--- {name}: mm-drake {' '.join(args)} --out DIR")
            cold = _probe_run([*args, "--out", tmp / f"{name}-cold"], cache, tmp, f"{name}-c")
            print(_cold_row("empty numba cache", cold))
            warm = _probe_run([*args, "--out", tmp / f"{name}-warm"], cache, tmp, f"{name}-w")
            print(_cold_row("again, with that cache", warm))
        cache = tempfile.mkdtemp(dir=tmp, prefix="numba_")
        print(
            "--- after the set-up: python -m mm_drake.studies.precompile into an empty cache, then"
        )
        print("    mm-drake run --trials 3 --out DIR")
        wall, cpu, out = _timed_subprocess(
            [sys.executable, "-m", "mm_drake.studies.precompile"],
            env={**os.environ, "NUMBA_CACHE_DIR": cache},
        )
        print(f"    precompile: {wall:.1f} s wall, {cpu:.1f} s CPU")
        for line in out.splitlines():
            print(f"      {line}")
        first = _probe_run(["run", "--trials", "3", "--out", tmp / "first"], cache, tmp, "first")
        print(_cold_row("the first run", first))


# ---------------------------------------------------------------- --scale


def _chain_angles(links: int) -> list[float]:
    """A bent start pose whose joint angles sum to 90 deg (the tip points up)."""
    angles = [60.0] + [35.0 * (-1) ** j for j in range(links - 1)]
    angles[-1] += 90.0 - sum(angles)
    return angles


def _tip(base, angles, length):
    x, y, theta = base[0], base[1], 0.0
    for angle in angles:
        theta += math.radians(angle)
        x, y = x + length * math.cos(theta), y + length * math.sin(theta)
    return x, y


def planar_pair(links_left: int, links_right: int) -> dict:
    """A planar description of two arms (links_left + links_right joints, each arm 1.2 m long)
    holding a 0.6 m bar at right angles, closed at its start pose; the first n - 3 joints are
    independent."""
    half = 0.3
    arms = []
    left_base = [-0.6, 0.0]
    for name, links, base in (("left", links_left, left_base), ("right", links_right, None)):
        angles, length = _chain_angles(links), 1.2 / links
        if base is None:  # its tip at the bar's right end: 2 * half right of the left tip
            tip = _tip(left_base, _chain_angles(links_left), 1.2 / links_left)
            reach = _tip([0.0, 0.0], angles, length)
            base = [tip[0] + 2 * half - reach[0], tip[1] - reach[1]]
        link = {"length": length, "mass": 2.0 / links, "com": [length / 2, 0.0]}
        arms.append(
            {
                "name": name,
                "base": base,
                "start_deg": angles,
                "links": [{**link, "inertia": link["mass"] * length**2 / 12}] * links,
            }
        )
    n = links_left + links_right
    joints = [f"left.{j}" for j in range(links_left)] + [f"right.{j}" for j in range(links_right)]
    return {
        "name": f"pair-{links_left}+{links_right}",
        "arms": arms,
        "object": {
            "mass": 0.5,
            "inertia": 0.015,
            "grasps": [
                {"arm": "left", "position": [-half, 0.0], "angle_deg": 90.0},
                {"arm": "right", "position": [half, 0.0], "angle_deg": 90.0},
            ],
        },
        "independent": joints[: n - 3],
    }


def _pair_config(description: dict, path: pathlib.Path) -> pathlib.Path:
    """A config for the description (saved beside it): three-arms' settings sized to it, the
    first two independent joints moving by 5 and -5 deg in the trial."""
    import yaml

    team = path.with_suffix(".team.yaml")
    team.write_text(yaml.safe_dump(description))
    start = [a for arm in description["arms"] for a in arm["start_deg"]]
    k, n = len(description["independent"]), len(start)
    config = {
        "base": "three-arms",
        "system": str(team),
        "gains": {"kp": [50.0] * k, "kv": [15.0] * k, "kf": [10.0] * 3},
        "trajectory": {
            "q2_initial_deg": start[:k],
            "q2_final_deg": [a + (5.0, -5.0)[j] if j < 2 else a for j, a in enumerate(start[:k])],
            "lambda_initial": [0.0] * 3,
            "lambda_final": [5.0, 0.0, 0.0],
        },
        "network": {"output_scale": [5.0] * n},
    }
    path.write_text(yaml.safe_dump(config))
    return path


def _trial_cost(config, trials: int, repetitions: int) -> tuple:
    """(joints n, constraints m, independent k, weights, µs per derivative evaluation, median
    s per trial) after a warm-up trial."""
    runner = TrialRunner(config)
    runner.run_trial(1)
    cost = diagram_cost(runner, repetitions)
    walls = trial_times(runner, trials)[0]
    sizes = runner.team.sizes
    weights = runner.weights().size if isinstance(runner.compensator, NeuralCompensator) else 0
    return sizes.joints, sizes.constraints, sizes.independent, weights, cost, np.median(walls)


def _scale_row(label, figures) -> str:
    n, m, k, weights, cost, per_trial = figures
    return (
        f"    {label:<28} n {n:2d}, m {m:2d}, k {k:2d}, {weights:5d} weights: "
        f"{cost:6.1f} µs per derivative evaluation, {per_trial:.3f} s per trial"
    )


def _sweep_speedup(trials: int, tmp: pathlib.Path) -> None:
    sweep = tmp / "sweep.yaml"
    sweep.write_text(
        f"trials: {trials}\n"
        "variants:\n  - {name: working, config: working}\n"
        "grid:\n  network.learning_rate: [0.002, 0.004, 0.008, 0.016]\n"
    )
    command = pathlib.Path(sys.executable).with_name("mm-drake")
    print(f"--- sweeps: 4 tasks of {trials} trials of working (a grid of learning rates)")
    walls = {}
    for workers in (1, 2):
        wall, cpu, _ = _timed_subprocess(
            [command, "sweep", sweep, "--out", tmp / f"w{workers}", "--workers", str(workers)]
        )
        walls[workers] = wall
        print(
            f"    mm-drake sweep FILE --out DIR --workers {workers}: {wall:.1f} s wall "
            f"({cpu:.1f} s CPU of its processes); load average {os.getloadavg()[0]:.2f}"
        )
    print(f"    speed-up from 1 to 2 workers: {walls[1] / walls[2]:.2f}")
    wall = _scheduler_sweep(command, sweep, tmp / "cluster", workers=2)
    print(
        f"    mm-drake sweep FILE --out DIR --scheduler tcp://127.0.0.1:PORT (a Dask scheduler "
        f"and 2 single-threaded worker processes started before, on this machine): {wall:.1f} "
        f"s wall; against --workers 1: {walls[1] / wall:.2f}, against --workers 2: "
        f"{walls[2] / wall:.2f}"
    )


def _free_port() -> int:
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _scheduler_sweep(command, sweep: pathlib.Path, out: pathlib.Path, workers: int) -> float:
    """Wall s of `mm-drake sweep --scheduler` on a Dask cluster started beforehand (`dask
    scheduler`, `dask worker --nworkers N --nthreads 1`, as on a cluster's nodes; their start
    is not timed: the sweep waits for the workers as it would for a cluster's)."""
    dask = pathlib.Path(sys.executable).with_name("dask")
    address = f"tcp://127.0.0.1:{_free_port()}"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    port = address.rsplit(":", 1)[1]
    processes = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"], **quiet
        )
    ]
    try:
        time.sleep(3.0)
        processes.append(
            subprocess.Popen(
                [
                    dask,
                    "worker",
                    address,
                    "--nworkers",
                    str(workers),
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                ],
                **quiet,
            )  # fmt: skip
        )
        time.sleep(8.0)  # the workers start and import nothing of the sweep's yet
        wall, _, _ = _timed_subprocess(
            [command, "sweep", sweep, "--out", out, "--scheduler", address]
        )
        return wall
    finally:
        for process in reversed(processes):
            process.terminate()
            process.wait(timeout=30)


SCALE_PAIRS = ((2, 2), (3, 2), (5, 4), (6, 6), (7, 7))
SCALE_WIDTHS = (10, 20, 50, 100, 200)


def scale(overrides, trials: int, repetitions: int, sweep: bool = True) -> None:
    """Cost of one trial against the joint count (generated two-arm planar teams, the spatial
    pair) and against the network's width (working), then a small sweep with 1 and 2 workers."""
    print(
        f"--- scale: median of {trials} trials after a warm-up trial; load average "
        f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"
    )
    with tempfile.TemporaryDirectory(prefix="mm_drake_scale_") as tmp:
        tmp = pathlib.Path(tmp)
        print("    joints (planar pairs from generated descriptions; the spatial pair):")
        for left, right in SCALE_PAIRS:
            path = _pair_config(planar_pair(left, right), tmp / f"pair-{left}-{right}.yaml")
            config = load_config(str(path), overrides)
            print(
                _scale_row(f"planar pair {left}+{right}", _trial_cost(config, trials, repetitions))
            )
        for name in ("working", "three-arms", "spatial-pair"):
            config = load_config(name, overrides)
            print(_scale_row(name, _trial_cost(config, trials, repetitions)))
        print("    width (working, network.hidden_sizes=[w, w]):")
        for width in SCALE_WIDTHS:
            config = load_config(
                "working", [*overrides, f"network.hidden_sizes=[{width}, {width}]"]
            )
            print(_scale_row(f"w = {width}", _trial_cost(config, trials, repetitions)))
        if sweep:
            _sweep_speedup(trials, tmp)


def add_cold_and_scale_arguments(parser) -> None:
    parser.add_argument(
        "--cold",
        action="store_true",
        help="instead: per team kind (--config, default working, three-arms, spatial-pair) "
        "`mm-drake run --trials 1` from an empty numba cache and again from the cache it "
        "filled; then the set-up's precompile and the first `mm-drake run --trials 3` after it",
    )
    parser.add_argument(
        "--scale",
        type=int,
        default=0,
        metavar="N",
        help="instead: s per trial (median of N) against the joint count and the network's "
        "width, and a small sweep with 1 and 2 workers",
    )
    parser.add_argument("--no-sweep", action="store_true", help="--scale without the sweep")
    parser.add_argument(
        "--sweep",
        type=int,
        default=0,
        metavar="N",
        help="instead: only --scale's sweep (4 tasks of N trials) with 1 and 2 workers",
    )


def cold_and_scale(args) -> bool:
    """Runs --cold or --scale when asked; True when it did."""
    if args.cold:
        cold_start(args.config or COLD_CONFIGS)
    elif args.scale:
        scale(args.overrides, args.scale, args.repetitions, sweep=not args.no_sweep)
    elif args.sweep:
        with tempfile.TemporaryDirectory(prefix="mm_drake_sweep_") as tmp:
            _sweep_speedup(args.sweep, pathlib.Path(tmp))
    return bool(args.cold or args.scale or args.sweep)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--config",
        action="append",
        default=None,
        metavar="NAME",
        help="config(s) to time, repeatable (default: working); e.g. "
        "--config working --config three-arms",
    )
    parser.add_argument("--trials", type=int, default=20, help="N trials timed (default 20)")
    parser.add_argument(
        "--widths",
        type=int,
        nargs="*",
        default=[20, 50, 100],
        help="hidden widths to time (network.hidden_sizes=[w, w])",
    )
    parser.add_argument(
        "--repetitions", type=int, default=300, help="calls per round of each per-evaluation timing"
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="config override, repeatable",
    )
    parser.add_argument(
        "--profile", action="store_true", help="print a cProfile of one trial at each width"
    )
    parser.add_argument(
        "--floor",
        action="store_true",
        help="print lower bounds: the math alone, the integrator alone, and "
        "the diagram with its math replaced by constants",
    )
    parser.add_argument(
        "--accuracy",
        type=int,
        default=0,
        metavar="N",
        help="also compare mu over N trials with a run at a 10x smaller step",
    )
    parser.add_argument(
        "--end-to-end",
        type=int,
        default=0,
        metavar="N",
        help="instead: the whole `mm-drake run --config working --trials N`, "
        "its phases, and the plain numpy loop for the same N trials",
    )
    parser.add_argument(
        "--spatial",
        type=int,
        default=0,
        metavar="N",
        help="instead: the spatial-pair config (two 6-joint arms in 3D): the "
        "team's calculations and each system per evaluation, N trials",
    )
    parser.add_argument(
        "--rounding",
        type=int,
        default=0,
        metavar="N",
        help="instead: how far spatial-pair's mu over N trials moves when only rounding "
        "changes (true inertias x (1 + 1e-15), MultibodyPlant path)",
    )
    parser.add_argument(
        "--loop",
        type=int,
        default=0,
        metavar="N",
        help="instead: the real control loop's cost (scripts/benchmark_loop.py): the first "
        "--config (default ur5-pair) continuous and sampled at 1 kHz, N trials each",
    )
    add_cold_and_scale_arguments(parser)
    args = parser.parse_args(argv)
    if args.loop:
        import benchmark_loop  # scripts/, beside this file

        benchmark_loop.main(
            ["--config", (args.config or ["ur5-pair"])[0], "--trials", str(args.loop)]
        )
        return
    if cold_and_scale(args):
        return
    if args.rounding:
        rounding_sensitivity(args.overrides, args.rounding)
        return
    if args.spatial:
        spatial_benchmark(args.overrides, args.spatial, args.repetitions)
        return
    if args.end_to_end:
        end_to_end(args.overrides, args.end_to_end)
        return
    for name in args.config or ["working"]:
        for width in args.widths:
            overrides = list(args.overrides) + [f"network.hidden_sizes=[{width}, {width}]"]
            benchmark(
                overrides,
                args.trials,
                args.repetitions,
                args.profile,
                args.floor,
                args.accuracy,
                name,
            )


if __name__ == "__main__":
    main()
