"""scripts/benchmark.py runs on the systems as they are (it reaches into them: a renamed
attribute breaks it). Nothing is timed or compared here: the figures are only printed."""

import math
import pathlib
import re
import runpy
import sys

import numpy as np
import pytest

SCRIPT = pathlib.Path(__file__).parents[1] / "scripts" / "benchmark.py"


PARTS = ("bench_trial", "bench_spatial", "bench_end_to_end", "bench_cold", "bench_scale")


@pytest.fixture(scope="module")
def benchmark():
    """benchmark.py's names and those of the modules it is split into (by what each measures)."""
    import importlib

    names = runpy.run_path(str(SCRIPT), run_name="benchmark")  # puts scripts/ on sys.path
    for part in PARTS:
        names = {**vars(importlib.import_module(part)), **names}
    return names


def test_the_benchmark_runs_with_its_floor_on_two_teams(benchmark, capsys):
    benchmark["main"](
        ["--trials", "1", "--widths", "20", "--floor", "--repetitions", "2",
         "--config", "working", "--config", "three-arms"]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert out.count("floor: the math of one evaluation alone") == 2, out
    numbers = [float(x) for x in re.findall(r"diagram (\S+) \(plant", out)]
    assert len(numbers) == 2 and all(math.isfinite(x) and x > 0 for x in numbers)


def test_the_spatial_benchmark_runs(benchmark, capsys):
    benchmark["main"](["--spatial", "1", "--repetitions", "2"])
    out = capsys.readouterr().out
    assert "manifold_model (eq. 3)" in out and "per derivative evaluation" in out, out
    # every compiled call the systems make was timed inside the trials (a wrapper that is
    # never called, e.g. patched on a module the systems do not read it from, gives 0.0)
    (inside,) = re.findall(r"\(kernels_in_trial\), µs per derivative evaluation: (.*); tog", out)
    costs = [float(part.rsplit(" ", 1)[1]) for part in inside.split("; ")]
    assert len(costs) == 7 and all(cost > 0 for cost in costs), inside
    # the design's floor: its parts, and the lower bound as their sum
    (arithmetic,) = re.findall(r"no boxing\), µs per call: (.*); (\S+) µs per derivative", out)
    costs = [float(part.rsplit(" ", 1)[1]) for part in arithmetic[0].split("; ")]
    assert len(costs) == 7 and all(cost > 0 for cost in costs), arithmetic
    ((floor, compute, bound),) = re.findall(
        r"lower bound of a trial of this design here: (\S+) \+ (\S+) = (\S+) s", out
    )
    assert float(floor) > 0 and float(compute) > 0, out
    assert abs(float(floor) + float(compute) - float(bound)) <= 0.0015, out
    (calls,) = re.findall(
        r"µs: (\S+) from a compiled loop, (\S+) from Python in a loop, (\S+) from Python with",
        out,
    )
    assert all(float(cost) > 0 for cost in calls), calls


@pytest.fixture(scope="module")
def spatial_runner(benchmark):
    runner = benchmark["TrialRunner"](benchmark["load_config"]("spatial-pair", []))
    runner.run_trial(1)
    return runner


def test_the_integrator_floor_steps_every_continuous_state_of_the_diagram(
    benchmark, spatial_runner
):
    parts, states = benchmark["integrator_parts"](spatial_runner, steps=50, repeats=2)
    assert states == spatial_runner.context.num_continuous_states() > 1000
    assert len(parts) == 3 and all(cost > 0 for cost in parts.values()), parts


def test_the_dispatch_count_sees_each_python_system_at_every_evaluation(benchmark, spatial_runner):
    """Every derivative evaluation calls the derivatives of the plant and of the network (two
    Python callbacks at least) and their Evals of their inputs."""
    assert benchmark["accessor_cost"](repetitions=50) > 0
    callback, per_eval = benchmark["dispatch_unit_costs"](repetitions=50)
    assert callback >= 0 and per_eval >= 0, (callback, per_eval)  # differences of timings
    counts = benchmark["dispatch_counts"](spatial_runner)
    if counts is None and sys.version_info >= (3, 12):
        pytest.skip("cProfile does not see drake 1.58's pybind11 functions (no counts there)")
    callbacks, evals, others = counts
    assert callbacks >= 2 and evals >= 2 and others >= 2, (callbacks, evals, others)


def test_the_compiled_loop_calls_its_kernel_count_times(benchmark):
    """kernel_arithmetic's loop runs the kernel `count` times (a kernel with an effect; a pure
    one that allocates nothing could be hoisted: _kernel_loop's docstring)."""
    import numba

    @numba.njit
    def kernel(counter, step):
        counter[0] += step

    counter = np.zeros(1)
    benchmark["_kernel_loop"](kernel)(7, (counter, 1.5))
    assert counter[0] == 10.5


def test_the_scale_teams_are_valid_closed_planar_pairs(benchmark, tmp_path):
    """--scale's generated descriptions: n = left + right joints, 3 constraints, closed at the
    start pose, accepted by the config's checks (a reachable path)."""
    for left, right in benchmark["SCALE_PAIRS"]:
        description = benchmark["planar_pair"](left, right)
        path = benchmark["_pair_config"](description, tmp_path / f"pair-{left}-{right}.yaml")
        team = benchmark["load_config"](str(path), []).team()
        assert (team.sizes.joints, team.sizes.constraints) == (left + right, 3)
        assert np.abs(team.residual(team.start)).max() < 1e-12


def test_the_cold_probe_reports_a_command(benchmark, tmp_path):
    """--cold's probe runs the command in a fresh interpreter and reads numba's compile events
    (nothing is compiled for --version)."""
    run = benchmark["_probe_run"](["--version"], None, tmp_path, "version")
    assert run["code"] == 0 and run["compiled"] == 0 and run["wall"] > 0, run


@pytest.mark.slow
def test_the_kernel_arithmetic_runs_without_a_network(benchmark):
    """The uncompensated loop leaves the controller's v unconnected: its kernels read zeros."""
    config = benchmark["load_config"]("spatial-pair", ["network.enabled=false"])
    runner = benchmark["TrialRunner"](config)
    runner.run_trial(1)
    costs = benchmark["kernel_arithmetic"](runner, repetitions=5)
    assert sorted(costs) == sorted(
        ["controller: Newton + eq. 3 + eq. 6", "plant: M, h, J, Jdot v + KKT",
         "controller: eq. 7", "plant: residual"]
    )  # fmt: skip
    assert all(cost > 0 for cost, _ in costs.values()), costs
