"""the per-trial cost of a config: per evaluation (the diagram, each system), per trial, the
framework's floor and the accuracy against a smaller step (benchmark.py's default mode)
(scripts/benchmark.py runs it; prints figures, asserts nothing)."""

from __future__ import annotations

import contextlib
import copy
import cProfile
import io
import pstats
import time
from unittest import mock

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, Integrator

from mm_drake.chain import closed_chain
from mm_drake.config import load_config
from mm_drake.studies.run import TrialRunner
from mm_drake.systems import compensator as compensator_module
from mm_drake.systems.compensator import NeuralCompensator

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


def evaluation_costs(runner: TrialRunner, repetitions: int) -> tuple[dict, str]:
    """(µs per derivative evaluation of the whole diagram, "diagram", and of each of SYSTEMS
    alone, None where the diagram lacks it; those of the systems it has as one line)."""
    costs = {"diagram": diagram_cost(runner, repetitions)}
    for name in SYSTEMS:
        costs[name] = system_cost(runner, name, repetitions)
    parts = ", ".join(
        f"{name} {cost:.1f}"
        for name, cost in costs.items()
        if cost is not None and name != "diagram"
    )
    return costs, parts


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
    costs, parts = evaluation_costs(runner, repetitions)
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
