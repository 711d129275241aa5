"""--spatial and --rounding: the spatial team's calculations, each system per evaluation, the
design's floor in parts, and how far mu moves when only rounding changes (scripts/benchmark.py
runs it; prints figures, asserts nothing)."""

from __future__ import annotations

import cProfile
import os
import time
from unittest import mock

import numpy as np
from bench_trial import (
    _add_integrator,
    _best_per_call,
    _EmptySystem,
    _integrator_steps,
    _net_cost,
    _patched,
    _standalone_context,
    _state_sizes,
    _steps_per_trial,
    diagram_cost,
    evaluation_costs,
    framework_floor,
    integrator_floor,
    trial_times,
)
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from mm_drake.chain import closed_chain
from mm_drake.config import load_config
from mm_drake.experiment.trial_loop import run_trials
from mm_drake.studies.run import TrialRunner
from mm_drake.systems import compensator as compensator_module
from mm_drake.systems.compensator import NeuralCompensator
from mm_drake.teams import spatial
from mm_drake.teams.spatial_calculator import CalculatorTeam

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
    costs, parts = evaluation_costs(runner, repetitions)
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
