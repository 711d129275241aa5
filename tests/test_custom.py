"""Your own compensator in the loop (mm_drake.systems.custom): from a config through `mm-drake run`
and
`mm-drake sweep`, from Python, with and without state; the contract's errors, one line each."""

import csv
import pathlib

import numpy as np
import pytest

from mm_drake import cli
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.diagram.closed_loop import build_diagram
from mm_drake.examples import integral
from mm_drake.examples.integral import IntegralCompensator
from mm_drake.experiment.results import read_trials_csv
from mm_drake.experiment.sweep import run_sweep
from mm_drake.studies.run import TrialRunner, run_experiment
from mm_drake.systems.custom import FROM_PYTHON

EXAMPLES = pathlib.Path(__file__).parents[1] / "mm_drake" / "examples"
LAWS = pathlib.Path(__file__).parent / "custom_laws.py"
SHORT = "simulation.trial_duration=0.5"


def run(*args):
    return cli.main(["run", *args, "--no-figures", "--quiet"])


def rows_without_wall_time(path):
    with open(path, newline="") as handle:
        return [
            {k: v for k, v in row.items() if k != "wall_time"} for row in csv.DictReader(handle)
        ]


def custom(factory, *more):
    return [
        "--config",
        "no-compensator",
        "--set",
        "baseline.kind=custom",
        "--set",
        f"baseline.factory={factory}",
        *more,
    ]


def test_the_integral_law_runs_from_its_config_and_resumes(tmp_path):
    """With state: v is learned, saved every trial, carried over and restored by --resume."""
    args = ["--config", str(EXAMPLES / "integral.yaml"), "--set", SHORT]
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert run(*args, "--trials", "3", "--out", str(full)) == 0
    rows = read_trials_csv(full / "trials.csv")
    assert [r["trial"] for r in rows] == [1, 2, 3]
    assert all(r["weight_norm"] > 0 and r["max_weight_change"] > 0 for r in rows)
    v3 = np.load(full / "weights" / "trial_0003.npy")
    assert v3.shape == (5,) and np.linalg.norm(v3) == pytest.approx(rows[-1]["weight_norm"])
    logged = np.load(full / "logs" / "trial_0003.npz")
    np.testing.assert_allclose(logged["v"][:, -1], v3, atol=1e-12)  # v is the state
    saved = load_config(str(full / "config.yaml"))
    assert saved.baseline.kind == "custom"
    assert saved.baseline.factory == "mm_drake.examples.integral:make_compensator"
    assert saved.baseline.parameters == {"gain": 10.0}
    assert run(*args, "--trials", "2", "--out", str(cut)) == 0
    assert run(*args, "--trials", "3", "--out", str(cut), "--resume") == 0
    assert rows_without_wall_time(cut / "trials.csv") == rows_without_wall_time(full / "trials.csv")


def test_the_integral_law_is_the_equation_it_says():
    """v' = k Delta_v, v the state, and v does not feed through from delta_v."""
    law = IntegralCompensator(5, 7.0, v0=[1.0, 2.0, 3.0, 4.0, 5.0])
    context = law.CreateDefaultContext()
    delta_v = np.array([0.5, -1.0, 2.0, 0.0, 3.0])
    law.get_input_port(0).FixValue(context, delta_v)
    np.testing.assert_array_equal(law.EvalTimeDerivatives(context).CopyToVector(), 7.0 * delta_v)
    np.testing.assert_array_equal(law.GetOutputPort("v").Eval(context), [1, 2, 3, 4, 5])
    assert not law.HasDirectFeedthrough(0, 0)


def test_a_compensator_without_state_runs_and_resumes(tmp_path):
    args = ["--config", str(EXAMPLES / "feedback.yaml"), "--set", SHORT]
    out = tmp_path / "fb"
    assert run(*args, "--trials", "2", "--out", str(out)) == 0
    assert run(*args, "--trials", "3", "--out", str(out), "--resume") == 0
    rows = read_trials_csv(out / "trials.csv")
    assert [r["weight_norm"] for r in rows] == [0.0, 0.0, 0.0]
    assert [r["max_weight_change"] for r in rows] == [0.0, 0.0, 0.0]
    assert np.load(out / "weights" / "trial_0003.npy").shape == (0,)
    # it changes the loop: the extra feedback lowers the position error of v = 0
    none = tmp_path / "none"
    assert (
        run("--config", "no-compensator", "--set", SHORT, "--trials", "1", "--out", str(none)) == 0
    )
    assert rows[0]["position_error"] < read_trials_csv(none / "trials.csv")[0]["position_error"]


def test_a_custom_compensator_is_wired_as_the_built_in_one(tmp_path):
    """The network given through baseline.factory runs exactly as network.enabled does."""
    assert (
        run("--config", "working", "--set", SHORT, "--trials", "2", "--out", str(tmp_path / "net"))
        == 0
    )
    assert (
        run(
            "--config",
            "working",
            *custom(f"{LAWS}:working_network", "--set", SHORT)[2:],
            "--set",
            "network.enabled=false",
            "--trials",
            "2",
            "--out",
            str(tmp_path / "custom"),
        )
        == 0
    )
    assert rows_without_wall_time(tmp_path / "custom" / "trials.csv") == rows_without_wall_time(
        tmp_path / "net" / "trials.csv"
    )


def test_a_discrete_state_is_the_default_learned_state(tmp_path):
    out = tmp_path / "d"
    assert run(*custom(f"{LAWS}:discrete", "--set", SHORT), "--trials", "2", "--out", str(out)) == 0
    rows = read_trials_csv(out / "trials.csv")
    saved = np.load(out / "weights" / "trial_0002.npy")
    assert saved.shape == (5,) and np.linalg.norm(saved) == pytest.approx(rows[1]["weight_norm"])
    assert rows[1]["weight_norm"] > 0
    assert (
        run(
            *custom(f"{LAWS}:discrete", "--set", SHORT),
            "--trials",
            "3",
            "--out",
            str(out),
            "--resume",
        )
        == 0
    )
    full = tmp_path / "full"
    assert (
        run(*custom(f"{LAWS}:discrete", "--set", SHORT), "--trials", "3", "--out", str(full)) == 0
    )
    assert rows_without_wall_time(out / "trials.csv") == rows_without_wall_time(full / "trials.csv")


def test_from_python_a_system_or_a_factory(tmp_path):
    config = load_config("working", [SHORT, "trials=2"])
    diagram = build_diagram(config, compensator=IntegralCompensator(5, 10.0))
    assert diagram.GetSubsystemByName("compensator").get_name() == "compensator"
    rows = run_experiment(config, tmp_path / "system", compensator=IntegralCompensator(5, 10.0))
    saved = load_config(str(tmp_path / "system" / "config.yaml"))
    assert saved.network.enabled is False and saved.baseline.kind == "custom"
    assert saved.baseline.factory.startswith(f"{FROM_PYTHON} IntegralCompensator")
    with pytest.raises(ConfigError, match="given from Python"):
        TrialRunner(saved)
    # a factory that names itself is recorded so that the config rebuilds it
    again = run_experiment(config, tmp_path / "factory", compensator=integral.make_compensator)
    saved = load_config(str(tmp_path / "factory" / "config.yaml"))
    assert saved.baseline.factory == "mm_drake.examples.integral:make_compensator"
    assert [r["mu"] for r in again] == [r["mu"] for r in rows]
    assert (
        run(
            "--config",
            str(tmp_path / "factory" / "config.yaml"),
            "--trials",
            "2",
            "--out",
            str(tmp_path / "rebuilt"),
        )
        == 0
    )
    assert [r["mu"] for r in read_trials_csv(tmp_path / "rebuilt" / "trials.csv")] == [
        r["mu"] for r in rows
    ]


def test_a_factory_file_relative_to_its_config(tmp_path):
    (tmp_path / "law.py").write_text(
        "from mm_drake.examples.integral import IntegralCompensator\n"
        "def make(config):\n"
        "    return IntegralCompensator(config.team().sizes.joints, 3.0)\n"
    )
    (tmp_path / "law.yaml").write_text(
        "base: no-compensator\nbaseline: {kind: custom, factory: 'law.py:make'}\n"
    )
    config = load_config(str(tmp_path / "law.yaml"))
    assert config.baseline.factory == f"{tmp_path / 'law.py'}:make"  # absolute once resolved
    assert (
        run(
            "--config",
            str(tmp_path / "law.yaml"),
            "--set",
            SHORT,
            "--trials",
            "1",
            "--out",
            str(tmp_path / "o"),
        )
        == 0
    )


BAD_FACTORIES = [
    ("no_such_module_xyz:make", "cannot import 'no_such_module_xyz'"),
    ("mm_drake.examples.integral:nothing", "has no 'nothing'"),
    ("mm_drake.examples.integral", "must be 'package.module:callable'"),
    (f"{LAWS}:NOT_CALLABLE", "is a int, not a callable"),
    (f"{LAWS.parent / 'nowhere.py'}:make", "no file"),
    (f"{LAWS}:raises", "raised RuntimeError: this law is not ready (" + str(LAWS)),
    (f"{LAWS}:not_a_system", "returned a int, not a Drake system"),
    (f"{LAWS}:no_v", "needs an output port 'v' (5 values), has ['u']"),
    (f"{LAWS}:wrong_size", "port 'v' must be a vector of 5 values for this system, has 4"),
    (f"{LAWS}:unknown_input", "input port 'torque' is not one the loop provides"),
    (f"{LAWS}:feedthrough", "v depends directly on delta_v"),
]


@pytest.mark.parametrize("factory, words", BAD_FACTORIES)
def test_a_bad_compensator_is_one_line_and_nothing_written(factory, words, tmp_path, capsys):
    out = tmp_path / "bad"
    assert run(*custom(factory), "--out", str(out)) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert words in err, err
    assert not out.exists()


@pytest.mark.parametrize(
    "overrides, words",
    [
        (["baseline.kind=custom"], "baseline.kind custom needs a factory"),
        (
            ["baseline.factory=mm_drake.examples.integral:make_compensator"],
            "baseline.factory: only used with baseline.kind: custom",
        ),
        (["baseline.parameters.gain=3"], "baseline.parameters: only used with baseline.kind"),
        (
            [
                "baseline.kind=custom",
                "baseline.factory=mm_drake.examples.integral:make_compensator",
                "baseline.parameters.gain=.nan",
            ],
            "baseline.parameters.gain: must be a finite number",
        ),
        (
            [
                "baseline.kind=custom",
                "baseline.factory=mm_drake.examples.integral:make_compensator",
                "baseline.parameters={gain: fast}",
            ],
            "baseline.parameters.gain: must be float",
        ),
        (
            [
                "baseline.kind=custom",
                "baseline.factory=mm_drake.examples.integral:make_compensator",
                "baseline.parameters.gian=3",
            ],
            "unknown ['gian']",
        ),
    ],
)
def test_bad_custom_settings(overrides, words, tmp_path, capsys):
    args = ["--config", "no-compensator"] + [a for o in overrides for a in ("--set", o)]
    assert run(*args, "--out", str(tmp_path / "o")) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err


def test_a_sweep_runs_custom_compensators_with_and_without_state(tmp_path):
    spec = tmp_path / "sweep.yaml"
    spec.write_text(
        "trials: 2\nvariants:\n"
        f"  - {{name: integral, config: {EXAMPLES / 'integral.yaml'}, set: '{SHORT}'}}\n"
        f"  - {{name: feedback, config: {EXAMPLES / 'feedback.yaml'}, set: ['{SHORT}']}}\n"
        f"  - {{name: diverges, config: {EXAMPLES / 'integral.yaml'},\n"
        f"     set: ['{SHORT}', 'simulation.residual_bound=1e-12']}}\n"
    )
    results, summary = run_sweep(spec, tmp_path / "out", workers=2, progress=None)
    by_task = {row["task"]: row for row in summary}
    assert by_task["integral"]["status"] == "done" and by_task["integral"]["trials"] == 2
    assert by_task["feedback"]["status"] == "done" and by_task["feedback"]["trials"] == 2
    with open(tmp_path / "out" / "summary.csv", newline="") as handle:
        rows = {row["task"]: row for row in csv.DictReader(handle)}
    assert rows["integral"]["reason"] == "" and rows["integral"]["status"] == "done"
    assert rows["diverges"]["status"].startswith("diverged at trial 1")
    assert rows["diverges"]["reason"].startswith("constraint residual")
    assert (tmp_path / "out" / "tasks" / "diverges" / "logs" / "diverged_trial_0001.npz").exists()


def test_a_sweep_refuses_a_bad_compensator_before_running(tmp_path, capsys):
    spec = tmp_path / "sweep.yaml"
    spec.write_text(
        "trials: 1\nvariants:\n  - {name: ok, config: no-compensator}\n"
        "  - {name: bad, config: no-compensator, set: ['baseline.kind=custom', "
        f"'baseline.factory={LAWS}:wrong_size']}}\n"
    )
    code = cli.main(["sweep", str(spec), "--out", str(tmp_path / "o")])
    assert code == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(
        "mm-drake: error: sweep task bad: compensator"
    ), err
    assert not (tmp_path / "o").exists()
    # --check imports no factory (its code would run: docs/TRUST.md): the spelling and the
    # file pass, the ports are the run's to check
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--check"]) == 0
    assert not (tmp_path / "o").exists()


def test_a_config_by_name_from_python():
    assert build_diagram("working").HasSubsystemNamed("compensator")
    assert TrialRunner("no-compensator").compensator is None
    with pytest.raises(ConfigError, match="must be a Config"):
        build_diagram(42)
