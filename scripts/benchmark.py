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
import pathlib
import sys
import tempfile

# its modules lie beside it: importable when it is run as a file and by runpy (the tests)
sys.path.insert(0, str(pathlib.Path(__file__).parent))

from bench_cold import COLD_CONFIGS, cold_start
from bench_end_to_end import end_to_end
from bench_scale import _sweep_speedup, scale
from bench_spatial import rounding_sensitivity, spatial_benchmark
from bench_trial import benchmark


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
