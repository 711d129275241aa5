"""The Python API as a Drake user tries it (docs/PYTHON_API.md): a built diagram's default
context is the task's start, so a plain Simulator runs trial 1 as the runner does; the runner's
public attributes are the documented ones; run_experiment writes what `mm-drake run` writes;
the page's Python blocks run and print what it shows."""

import pathlib
import re

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import LeafSystem

from mm_drake import cli
from mm_drake.config import load_config
from mm_drake.diagram.closed_loop import (
    build_diagram,
    initial_pose,
    make_simulator,
    plant_parameters,
)
from mm_drake.experiment.trial_runner import TrialRunner
from mm_drake.studies.run import TrialDiverged, run_experiment

PAGE = pathlib.Path(__file__).parents[1] / "docs" / "PYTHON_API.md"
SHORT = ["simulation.trial_duration=0.2", "trials=2"]


def plant_state(diagram, context) -> np.ndarray:
    plant = diagram.GetSubsystemByName("plant")
    return plant.GetMyContextFromRoot(context).get_continuous_state_vector().CopyToVector()


def test_the_default_context_is_the_tasks_start_and_a_plain_simulator_runs():
    config = load_config("working", [*SHORT, "scenario.initial_offset_deg=[1.5, -1.0]"])
    diagram = build_diagram(config)
    context = diagram.CreateDefaultContext()
    start = initial_pose(config)
    n = config.team().sizes.joints
    np.testing.assert_array_equal(plant_state(diagram, context), np.concatenate([start, [0] * n]))
    residual = diagram.GetOutputPort("constraint_residual").Eval(context)
    assert np.abs(residual).max() < 1e-12
    assert np.degrees(start[3:]) == pytest.approx([91.5, 29.0])  # q2^d(0) + the offset
    simulator = Simulator(diagram)  # Drake's defaults: error-controlled RK3
    simulator.AdvanceTo(0.2)  # raised a PoseError when the default context had q = 0
    assert simulator.get_context().get_time() == 0.2


def test_a_plain_simulator_of_the_default_context_is_the_runners_trial_1():
    config = load_config("working", SHORT)
    diagram = build_diagram(config)
    simulator = make_simulator(diagram, config.simulation.simulator)
    simulator.AdvanceTo(config.simulation.trial_duration)
    runner = TrialRunner(config)
    runner.run_trial(1)
    mine, theirs = simulator.get_context(), runner.context
    np.testing.assert_array_equal(
        mine.get_continuous_state_vector().CopyToVector(),  # plant, estimator, the weights
        theirs.get_continuous_state_vector().CopyToVector(),
    )
    assert np.abs(plant_state(diagram, mine)[:5] - runner.initial_pose).max() > 1e-3  # it moved


def test_the_default_context_holds_trial_1s_payload():
    config = load_config(
        "working", [*SHORT, "scenario.payload_mass=2.0", "scenario.payload_trial=1"]
    )
    diagram = build_diagram(config)
    plant = diagram.GetSubsystemByName("plant")
    params = plant.parameters(plant.GetMyContextFromRoot(diagram.CreateDefaultContext()))
    np.testing.assert_array_equal(params, plant_parameters(config, payload=2.0))
    assert not np.array_equal(params, plant_parameters(config))


def test_the_runners_public_attributes_are_documented():
    runner = TrialRunner(load_config("working", SHORT))
    public = sorted(name for name in vars(runner) if not name.startswith("_"))
    assert public == sorted(
        [
            "config",
            "resolved",
            "team",
            "diagram",
            "simulator",
            "context",
            "plant",
            "controller",
            "compensator",
            "initial_pose",
            "plan",
        ]
    )
    page = PAGE.read_text()
    for name in public:
        assert f"``{name}``" in TrialRunner.__doc__, name
        assert f"`{name}`" in page, name
    assert runner.config.validated


def _files(root: pathlib.Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()}


def _claims_without_the_first_line(root: pathlib.Path) -> str:
    return (root / "claims.md").read_text().split("\n", 1)[1]  # (its path, its wall time)


def test_run_experiment_writes_what_mm_drake_run_writes(tmp_path, capsys):
    rows = run_experiment(load_config("working", SHORT), tmp_path / "api")
    argv = ["run", "--config", "working", "--no-figures", "--out", str(tmp_path / "cli")]
    assert cli.main(argv + [f"--set={s}" for s in SHORT]) == 0
    assert _files(tmp_path / "api") == _files(tmp_path / "cli")
    assert "claims.md" in _files(tmp_path / "api")
    assert _claims_without_the_first_line(tmp_path / "api") == _claims_without_the_first_line(
        tmp_path / "cli"
    )
    assert rows.report.claims + "\n" == (tmp_path / "api" / "claims.md").read_text()
    assert rows.report.figures == [] and [r["trial"] for r in rows] == [1, 2]


class BreaksAt(LeafSystem):
    """v = 0 before trial `trial`, NaN from it (the runner's start_trial hook tells the
    trial)."""

    def __init__(self, n: int, trial: int):
        super().__init__()
        self.breaks_at, self.trial = trial, 1
        self.DeclareVectorOutputPort("v", n, self._v, prerequisites_of_calc={self.time_ticket()})

    def start_trial(self, context, trial: int) -> None:
        self.trial = trial

    def _v(self, context, output) -> None:
        output.SetFromVector(np.full(output.size(), np.nan if self.trial >= self.breaks_at else 0))


@pytest.mark.parametrize("breaks_at", [1, 2])
def test_a_diverged_run_writes_the_report_of_the_trials_before_it(tmp_path, breaks_at):
    config = load_config("working", [*SHORT, "trials=3"])
    with pytest.raises(TrialDiverged, match="a signal is NaN") as caught:
        run_experiment(config, tmp_path / "run", compensator=BreaksAt(5, breaks_at))
    assert caught.value.trial == breaks_at
    claims = caught.value.report.claims
    if breaks_at == 1:  # no trial finished: no claims.md
        assert claims is None and not (tmp_path / "run" / "claims.md").exists()
    else:
        assert claims.startswith(f"{tmp_path / 'run'}: 1 trials")
        assert (tmp_path / "run" / "claims.md").read_text() == claims + "\n"


@pytest.mark.slow
def test_run_experiment_draws_the_figures_mm_drake_run_draws(tmp_path, capsys):
    rows = run_experiment(load_config("working", SHORT), tmp_path / "api", figures=True)
    argv = ["run", "--config", "working", "--out", str(tmp_path / "cli")]
    assert cli.main(argv + [f"--set={s}" for s in SHORT]) == 0
    drawn = {str(p.relative_to(tmp_path / "api")) for p in rows.report.figures}
    assert drawn and all(name.startswith("figures/") for name in drawn)
    assert _files(tmp_path / "api") == _files(tmp_path / "cli")


def python_blocks(text: str) -> list[tuple[str, str | None]]:
    """(code, the output shown after it or None) of each ```python block of the page."""
    parts = re.split(r"^```(\w*)\n(.*?)^```\n", text, flags=re.M | re.S)
    blocks = []
    for index in range(1, len(parts), 3):
        kind, body = parts[index], parts[index + 1]
        if kind == "python":
            blocks.append([body, None])
        elif kind == "output" and blocks and parts[index - 1].strip() == "prints:":
            blocks[-1][1] = body
    return [tuple(block) for block in blocks]


def test_the_pages_python_blocks_run_and_print_what_it_shows(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    blocks = python_blocks(PAGE.read_text())
    assert len(blocks) >= 3 and all(shown for _, shown in blocks[:3])
    namespace = {}
    for code, shown in blocks:
        exec(compile(code, str(PAGE), "exec"), namespace)
        printed = capsys.readouterr().out
        if shown is not None:
            assert printed == shown, code
