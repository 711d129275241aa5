"""Task families (mm_drake.config.tasks): reproducible draws, infeasible draws refused and
counted, bad input named, the reference following each trial's task, learning frozen on the
held-out tasks, resume, and transfer measured against the uncompensated loop."""

import dataclasses as dc
import re
import signal

import numpy as np
import pytest

from mm_drake import cli
from mm_drake.config.resolve import resolve
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.config.tasks import REJECTIONS, task_motion, task_plan
from mm_drake.experiment.results import read_tasks_csv, read_trials_csv
from mm_drake.experiment.transfer import read_transfer_csv, transfer_score
from mm_drake.report.claims import evaluate, verdicts
from mm_drake.studies.run import TrialRunner

SHORT = "simulation.trial_duration=0.5"
FAMILY = [
    "tasks.kind=family",
    "tasks.goal_offset_deg=[-8, 8]",
    "tasks.via_points=1",
    "tasks.via_offset_deg=[-4, 4]",
    "tasks.alpha_scale=[0.8, 1.25]",
    "tasks.lambda_scale=[0.5, 1.5]",
    "tasks.payload_kg=[0, 0.5]",
]


def family(*more, trials=6, held_out=2, base="working"):
    """The family config, resolved (its tasks drawn: mm_drake.config.resolve)."""
    overrides = [*FAMILY, f"trials={trials}", f"tasks.held_out={held_out}", *more]
    return resolve(load_config(base, overrides)).config


def test_the_draws_are_reproducible_and_the_held_out_tasks_apart():
    a, b = task_plan(family()), task_plan(family())
    assert a == b
    other = task_plan(family("tasks.seed=1"))
    assert other.tasks != a.tasks
    assert a.phases == ("train",) * 4 + ("held_out",) * 2
    assert a.numbers == (1, 2, 3, 4, 1, 2)
    train, held = set(a.tasks[:4]), set(a.tasks[4:])
    assert len(train) == 4 and len(held) == 2 and not train & held
    assert all(d > 0 for d in a.distances[4:]) and a.distances[:4] == (0.0,) * 4
    # the training tasks do not depend on how many are held out: the same draws
    assert task_plan(family(trials=7, held_out=3)).tasks[:4] == a.tasks[:4]


def test_train_tasks_cycle_and_the_fixed_kind_is_the_trajectory_sections_task():
    plan = task_plan(family("tasks.train_tasks=2", trials=7, held_out=2))
    assert plan.numbers[:5] == (1, 2, 1, 2, 1)
    assert plan.tasks[0] == plan.tasks[2] == plan.tasks[4] != plan.tasks[1]
    fixed = task_plan(load_config("working", ["trials=3"]))
    assert set(fixed.phases) == {"fixed"} and len(set(fixed.tasks)) == 1
    assert fixed.tasks[0].goal_deg == (70.0, 60.0) and fixed.tasks[0].via_deg == ()


def test_every_accepted_task_keeps_the_nominal_model_definite_and_some_draws_are_refused():
    """The paper's estimated parameters turn the controller's reduced inertia indefinite away
    from its path; a wide family meets that, and the plan counts the refusals by reason."""
    plan = task_plan(family("tasks.goal_offset_deg=[-12, 12]", trials=30, held_out=5))
    rejected = dict(plan.rejected)
    assert list(rejected) == list(REJECTIONS)
    assert rejected["nominal_singular"] > 0
    assert len(plan.tasks) == 30


def test_a_wider_held_out_family_lies_farther_from_training():
    near = task_plan(family(trials=30, held_out=10))
    far = task_plan(family("tasks.held_out_widen=1.6", trials=30, held_out=10))
    assert near.tasks[:20] == far.tasks[:20]
    assert np.median(far.distances[20:]) > np.median(near.distances[20:])


@pytest.mark.parametrize(
    "overrides, field",
    [
        (["tasks.goal_offset_deg=[5, -5]"], "tasks.goal_offset_deg: [low, high] with low <= high"),
        (["tasks.payload_kg=[1, 0.5]"], "tasks.payload_kg: [low, high]"),
        (["tasks.goals_deg=[70, 60, 71]"], "tasks.goals_deg: poses of 2 values each"),
        (["tasks.held_out=6"], "tasks.held_out: must be below trials (6)"),
        (["tasks.goal_offset_deg=[80, 90]", "tasks.attempts=5"], "tasks: no feasible draw"),
        (["tasks.via_offset_deg=[60, 70]", "tasks.attempts=5"], "tasks: no feasible draw"),
    ],
)
def test_bad_task_families_are_refused_in_one_line(overrides, field):
    with pytest.raises(ConfigError, match="^" + re.escape(field)):
        family(*overrides)


def test_tasks_fields_need_a_family():
    with pytest.raises(ConfigError, match="^tasks.kind: 'fixed'"):
        load_config("working", ["tasks.held_out=2"])


def test_the_cli_refuses_a_bad_family_with_exit_2_and_simulates_nothing(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["run", "--config", "task-family", "--set", "tasks.lambda_scale=[2, 1]"]
    assert cli.main([*args, "--out", str(out), "--quiet", "--no-figures"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "tasks.lambda_scale" in err[0] and "low <= high" in err[0]
    assert not out.exists()


def test_the_reference_follows_each_trials_task():
    config = family(SHORT)
    runner = TrialRunner(config)
    for trial in (1, 2, 5):
        log = runner.run_trial(trial)
        task = runner.plan.task(trial)
        want = np.array([task_motion(config, task, t)[0] for t in log.times]).T
        np.testing.assert_allclose(log.q2_desired, want, rtol=1e-12, atol=1e-13)


def test_held_out_trials_learn_nothing_network():
    """In a held-out trial the network's weights hold still through the trial (the weights log
    is constant) and after it; in a training trial they move."""
    runner = TrialRunner(family(SHORT, "keep_logs=[]"))
    for trial in range(1, 5):
        runner.run_trial(trial)
    trained = runner.weights().copy()
    log = runner.run_trial(5)
    assert np.array_equal(runner.weights(), trained)
    assert np.abs(log.weights - log.weights[:, :1]).max() == 0.0
    log = runner.run_trial(6)
    assert np.array_equal(runner.weights(), trained)


def test_held_out_trials_learn_nothing_ilc_and_the_next_training_trial_would():
    config = family(SHORT, "network.enabled=false", "baseline.kind=ilc")
    runner = TrialRunner(config)
    for trial in range(1, 5):
        runner.run_trial(trial)
    trained = runner.weights().copy()
    assert np.abs(trained).max() > 0
    runner.run_trial(5)
    assert np.array_equal(runner.weights(), trained)


def test_a_family_run_resumes_identically(tmp_path, monkeypatch):
    """Stopped by SIGTERM in held-out trial 4 of 5 (trial 4 finishes, then the run stops), the
    resumed run equals an uninterrupted one: rows, tasks, transfer."""
    args = ["run", "--config", "task-family", "--set", SHORT, "--set", "tasks.held_out=2"]
    args += ["--trials", "5", "--quiet", "--no-figures"]
    assert cli.main([*args, "--out", str(tmp_path / "whole")]) == 0
    real, sent = TrialRunner._monitor, []

    def monitor(self, root_context):
        if self._trial == 4 and root_context.get_time() >= 0.2 and not sent:
            sent.append(root_context.get_time())
            signal.raise_signal(signal.SIGTERM)
        return real(self, root_context)

    monkeypatch.setattr(TrialRunner, "_monitor", monitor)
    assert cli.main([*args, "--out", str(tmp_path / "parts")]) == cli.EXIT_INTERRUPTED
    assert len(read_trials_csv(tmp_path / "parts" / "trials.csv")) == 4
    assert read_transfer_csv(tmp_path / "parts") is None  # written once every trial is done
    monkeypatch.setattr(TrialRunner, "_monitor", real)
    assert cli.main([*args, "--out", str(tmp_path / "parts"), "--resume"]) == 0

    def rows(name):
        return [
            {k: v for k, v in r.items() if k != "wall_time"}
            for r in read_trials_csv(tmp_path / name / "trials.csv")
        ]

    assert rows("whole") == rows("parts")
    assert read_tasks_csv(tmp_path / "whole") == read_tasks_csv(tmp_path / "parts")
    assert read_transfer_csv(tmp_path / "whole") == read_transfer_csv(tmp_path / "parts")


def test_extending_a_family_run_keeps_its_draws_and_refuses_moving_the_held_out(tmp_path, capsys):
    args = ["run", "--config", "task-family", "--set", SHORT, "--quiet", "--no-figures"]
    out = ["--out", str(tmp_path / "run")]
    assert cli.main([*args, *out, "--set", "tasks.held_out=0", "--trials", "2"]) == 0
    assert cli.main([*args, *out, "--set", "tasks.held_out=0", "--trials", "3", "--resume"]) == 0
    assert len(read_tasks_csv(tmp_path / "run")) == 3
    # 1 held out of 2, then of 3: trial 2 ran held out, it would now train
    out = ["--out", str(tmp_path / "held")]
    assert cli.main([*args, *out, "--set", "tasks.held_out=1", "--trials", "2"]) == 0
    assert cli.main([*args, *out, "--set", "tasks.held_out=1", "--trials", "3", "--resume"]) == 2
    assert "tasks.csv line 3" in capsys.readouterr().err


def test_resume_refuses_an_edited_task_plan(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["run", "--config", "task-family", "--set", SHORT, "--set", "tasks.held_out=1"]
    args += ["--out", str(out), "--quiet", "--no-figures"]
    assert cli.main([*args, "--trials", "2"]) == 0
    path = out / "tasks.csv"
    lines = path.read_text().splitlines()
    lines[2] = lines[2].replace(",", ",9", 4)
    path.write_text("\r\n".join(lines) + "\r\n")
    assert cli.main([*args, "--trials", "3", "--resume"]) == 2
    assert "tasks.csv line 3" in capsys.readouterr().err


def test_transfer_of_the_uncompensated_loop_is_one_and_of_the_exact_model_far_below(tmp_path):
    """Two oracles of the measure: the uncompensated loop against itself is 1 exactly; the
    controller on the true model (v = 0) tracks every task, held out or not, far better."""
    base = ["--config", "task-family", "--set", SHORT, "--set", "tasks.held_out=2"]
    for name, law in (("none", "no-compensator"), ("exact", "exact-model")):
        sets = ["--set", "network.enabled=false"]
        if law == "exact-model":
            sets += ["--set", "controller_model=exact"]
        out = tmp_path / name
        argv = ["run", *base, *sets, "--trials", "4", "--out", str(out), "--quiet"]
        assert cli.main([*argv, "--no-figures"]) == 0
    none, exact = read_transfer_csv(tmp_path / "none"), read_transfer_csv(tmp_path / "exact")
    assert [r["ratio"] for r in none] == [1.0, 1.0]
    assert transfer_score(exact) < 0.2
    claim = verdicts(evaluate(tmp_path / "exact"))[-1]
    assert claim[0].startswith("Transfer") and claim[2] == "holds"
    assert verdicts(evaluate(tmp_path / "none"))[-1][2] == "fails"


def test_a_fixed_task_run_writes_no_task_files_and_keeps_its_claims(tmp_path):
    out = tmp_path / "run"
    argv = ["run", "--config", "working", "--set", SHORT, "--trials", "2", "--out", str(out)]
    assert cli.main([*argv, "--quiet", "--no-figures"]) == 0
    assert not (out / "tasks.csv").exists() and not (out / "transfer.csv").exists()
    assert len(verdicts(evaluate(out))) == 5


def test_a_tasks_payload_reaches_the_plant():
    config = family(SHORT, "tasks.payload_kg=[0.4, 0.4]")
    runner = TrialRunner(config)
    runner.run_trial(2)
    params = runner.plant.GetMyContextFromRoot(runner.context).get_numeric_parameter(0)
    loaded = config.team().parameters(payload=0.4)
    assert np.allclose(params.get_value(), loaded)
    assert not np.allclose(loaded, config.team().parameters(payload=0.0))
    assert dc.replace(config.tasks) == config.tasks
