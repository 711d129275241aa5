"""scripts/benchmark.py runs on the systems as they are (it reaches into them: a renamed
attribute breaks it). Nothing is timed or compared here: the figures are only printed."""

import math
import pathlib
import re
import runpy

import pytest

SCRIPT = pathlib.Path(__file__).parents[1] / "scripts" / "benchmark.py"


@pytest.fixture(scope="module")
def benchmark():
    return runpy.run_path(str(SCRIPT), run_name="benchmark")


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
