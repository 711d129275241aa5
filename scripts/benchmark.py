"""How long the closed loop takes: per derivative evaluation (whole diagram and each system), per
trial, and N trials with their real-time factor, for the `working` config and wider networks.

    .venv/bin/python scripts/benchmark.py                 # N = 20 trials, widths 20 50 100
    .venv/bin/python scripts/benchmark.py --trials 5 --widths 20 --set simulation.step=0.0025
    .venv/bin/python scripts/benchmark.py --profile       # + where one trial's time goes

It prints figures and asserts nothing. Per-system costs are measured on a stand-alone context of
each system whose inputs are fixed to the values they have in the diagram at the end of a trial;
each repetition nudges that context (state, time or an input) so that every cache entry is
recomputed, and the cost of the nudge alone is subtracted.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time

import numpy as np

from mm_drake.config import load_config
from mm_drake.trials import TrialRunner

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


def system_cost(runner: TrialRunner, name: str, repetitions: int) -> float | None:
    """µs per evaluation of one system: its derivatives (if it has state) and the outputs the
    diagram uses, on a stand-alone context whose inputs hold their values in the diagram."""
    diagram = runner.diagram
    if not diagram.HasSubsystemNamed(name):
        return None
    system = diagram.GetSubsystemByName(name)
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


def benchmark(overrides, trials: int, repetitions: int, profile: bool) -> None:
    config = load_config("working", overrides)
    build_start = time.perf_counter()
    runner = TrialRunner(config)
    built = time.perf_counter() - build_start
    s = config.simulation
    print(f"--- working {' '.join(overrides)}".rstrip())
    print(f"    network {config.network.hidden_sizes}, {s.integration_scheme} at "
          f"{1e3 * s.step:g} ms, trial {s.trial_duration:g} s; build {built:.2f} s")
    # warm-up trial, and the context at its end for the per-evaluation costs
    first = time.perf_counter()
    runner.run_trial(1)
    first = time.perf_counter() - first
    costs = {"diagram": diagram_cost(runner, repetitions)}
    for name in SYSTEMS:
        costs[name] = system_cost(runner, name, repetitions)
    parts = ", ".join(f"{name} {cost:.1f}" for name, cost in costs.items()
                      if cost is not None and name != "diagram")
    print(f"    µs per derivative evaluation: diagram {costs['diagram']:.1f} ({parts})")
    walls, cpu, evaluations, residual = trial_times(runner, trials)
    total = walls.sum()
    simulated = trials * s.trial_duration
    per_trial = np.median(walls)
    derivatives = evaluations[0] * costs["diagram"] * 1e-6
    print(f"    first trial {first:.3f} s; {trials} trials: {total:.2f} s wall ({cpu:.2f} s CPU), "
          f"{total / trials:.4f} s per trial (min {walls.min():.4f}, median {per_trial:.4f}), "
          f"real-time factor {simulated / total:.2f}; peak residual {residual:.2e}")
    steps = round(s.trial_duration / s.step)
    print(f"    per trial: {evaluations[0]} derivative evaluations ~ {1e3 * derivatives:.1f} ms, "
          f"the rest (integrator, monitor, loggers: {steps} steps) ~ "
          f"{1e3 * (per_trial - derivatives):.1f} ms = "
          f"{1e6 * (per_trial - derivatives) / steps:.0f} µs per step; "
          f"250 trials ~ {250 * per_trial:.1f} s")
    if profile:
        profiler = cProfile.Profile()
        profiler.enable()
        runner.run_trial(trials + 1)
        profiler.disable()
        stream = io.StringIO()
        pstats.Stats(profiler, stream=stream).sort_stats("tottime").print_stats(18)
        print("    profile of one trial (by own time):")
        print("\n".join("      " + line for line in stream.getvalue().splitlines()[6:]
                        if line.strip()))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="N trials timed (default 20)")
    parser.add_argument("--widths", type=int, nargs="*", default=[20, 50, 100],
                        help="hidden widths to time (network.hidden_sizes=[w, w])")
    parser.add_argument("--repetitions", type=int, default=300,
                        help="calls per round of each per-evaluation timing")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="config override, repeatable")
    parser.add_argument("--profile", action="store_true",
                        help="print a cProfile of one trial at each width")
    args = parser.parse_args(argv)
    for width in args.widths:
        overrides = list(args.overrides) + [f"network.hidden_sizes=[{width}, {width}]"]
        benchmark(overrides, args.trials, args.repetitions, args.profile)


if __name__ == "__main__":
    main()
