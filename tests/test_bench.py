"""`mm-drake bench`: the suites, the laws, the measures and the score, the boards, the nominal
model a law's factory is given, bad input; and (slow) a tiny suite end to end with a custom law
from mm_drake/examples/, resumed and compared."""

import dataclasses as dc
import json
import math
import pathlib

import numpy as np
import pytest
import yaml

from mm_drake import cli
from mm_drake.config.loop import loop_plan
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.experiment import bench_suite
from mm_drake.experiment.sweep import Task
from mm_drake.report import bench_board
from mm_drake.studies import bench

TINY = """suite: tiny-1
teams:
  - {name: paper, config: working, trials: 3, set: ["simulation.trial_duration=0.5"]}
scenarios: [ideal, {name: heavy, scenario: payload, set: ["scenario.payload_trial={middle}"]}]
seeds: [0, 1]
"""


TINY_TRANSFER = (
    TINY.replace("tiny-1", "tiny-2")
    + """transfer:
  - name: paper
    trials: 4
    held_out: 2
    set: ["tasks.goal_offset_deg=[0, 8]", "tasks.payload_kg=[0, 0.5]"]
"""
)


def shipped_as_tiny(tmp_path, monkeypatch, text: str) -> str:
    """`text` as the suite file tiny.yaml of a suites folder the bench reads instead."""
    folder = tmp_path / "suites"
    folder.mkdir()
    (folder / "tiny.yaml").write_text(text)
    monkeypatch.setattr(bench_suite, "SUITE_DIR", folder)
    return "tiny"


@pytest.fixture
def tiny_transfer(tmp_path, monkeypatch):
    return shipped_as_tiny(tmp_path, monkeypatch, TINY_TRANSFER)


def test_a_suites_transfer_runs_train_on_a_family_and_hold_out_its_last_trials(tiny_transfer):
    suite, laws, tasks = bench.plan([], tiny_transfer)
    transfer = [t for t in tasks if "@transfer__" in t.name]
    laws = len(bench_suite.PROJECT_LAWS)
    assert len(tasks) == laws * 2 * 2 + laws * 2 and len(transfer) == laws * 2
    config = load_config(transfer[0].config, transfer[0].overrides)
    assert config.tasks.kind == "family" and config.tasks.held_out == 2 and config.trials == 4
    assert config.tasks.goal_offset_deg == [0.0, 8.0] and config.simulation.trial_duration == 0.5
    seeds = {load_config(t.config, t.overrides).tasks.seed for t in transfer}
    assert seeds == {0, 1}  # the suite's seed draws the tasks
    assert config.scenario == load_config("working").scenario  # the ideal plant


def test_only_one_column_of_a_suite(tiny_transfer):
    _, _, tasks = bench.plan([], tiny_transfer, only="transfer")
    assert tasks and all("@transfer__" in t.name for t in tasks)
    _, _, tasks = bench.plan([], tiny_transfer, only="repetition")
    assert tasks and not any("@transfer__" in t.name for t in tasks)


def test_only_transfer_needs_a_suite_with_transfer_runs(tiny):
    with pytest.raises(ConfigError, match="^--only transfer: suite tiny-1 has no transfer runs"):
        bench.plan([], tiny, only="transfer")


@pytest.mark.parametrize(
    "entry, message",
    [
        ("  - {name: nobody, trials: 4, held_out: 2}", "transfer[0].name: 'nobody' is not a team"),
        ("  - {name: paper, trials: 4}", "transfer[0]: needs name, trials and held_out"),
        ("  - {name: paper, trials: 4, held_out: 0}", "transfer[0].held_out: must be a whole"),
        ("  - {name: paper, trials: 4, held_out: 2, seed: 3}", "unknown key 'seed'"),
    ],
)
def test_a_bad_transfer_entry_is_named(tmp_path, monkeypatch, entry, message):
    shipped_as_tiny(tmp_path, monkeypatch, TINY + "transfer:\n" + entry + "\n")
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("]", r"\]")):
        bench_suite.load_suite("tiny")


@pytest.fixture
def tiny(tmp_path, monkeypatch):
    return shipped_as_tiny(tmp_path, monkeypatch, TINY)


def test_the_shipped_suites_load_and_state_their_version():
    for name in ("quick", "standard", "full"):
        suite = bench_suite.load_suite(name)
        assert suite.version.startswith(f"{name}-") and len(suite.digest) == 64
    quick = bench_suite.load_suite("quick")
    assert [t.name for t in quick.teams] == ["paper"] and len(quick.scenarios) == 2
    assert len(quick.seeds) == 2
    standard = bench_suite.load_suite("standard")
    teams = ["paper", "three-arms", "spatial-pair", "ur5-pair", "panda-pair", "baxter"]
    assert [t.name for t in standard.teams] == teams  # the real robots since standard-2
    assert [s.name for s in standard.scenarios] == [
        *("ideal", "noise", "wear", "payload"),
        "real-loop",  # since standard-4
    ]
    assert len(standard.seeds) == 5 and standard.version == "standard-4"
    assert [t.name for t in standard.transfer] == ["paper", "ur5-pair"]  # since standard-3
    assert quick.version == "quick-3" and [t.name for t in quick.transfer] == ["paper"]
    full = bench_suite.load_suite("full")
    assert [t.name for t in full.teams] == teams and full.version == "full-3"
    assert full.scenarios[-1].name == "real-loop"
    # the real teams' other columns run the paper's loop, as before standard-4
    for suite in (standard, full):
        for team in suite.teams[3:]:
            plan = loop_plan(load_config(team.config, list(team.overrides)))
            assert plan.period == 0 and plan.effort_limits is None and plan.counts == 0


def test_the_project_laws_are_always_on_the_table(tiny):
    suite, laws, tasks = bench.plan([], tiny)
    assert [law.name for law in laws] == list(bench_suite.PROJECT_LAWS)
    assert len(tasks) == len(bench_suite.PROJECT_LAWS) * 2 * 2
    used = {
        "ilc@paper@ideal__seed=1",
        "exact-model@paper@ideal__seed=0",
        "network@paper@ideal__seed=0",
        "robust@paper@heavy__seed=0",
        "no-compensator@paper@ideal__seed=0",
    }
    configs = {t.name: load_config(t.config, t.overrides) for t in tasks if t.name in used}
    assert configs["ilc@paper@ideal__seed=1"].baseline.kind == "ilc"
    assert configs["ilc@paper@ideal__seed=1"].scenario.noise_seed == 1
    assert configs["exact-model@paper@ideal__seed=0"].controller_model == "exact"
    assert configs["network@paper@ideal__seed=0"].network == load_config("working").network
    assert configs["robust@paper@heavy__seed=0"].network.weight_bound == 2.0
    assert configs["robust@paper@heavy__seed=0"].scenario.payload_trial == 2  # {middle}
    assert not configs["no-compensator@paper@ideal__seed=0"].network.enabled


def test_a_law_is_fitted_to_a_team_of_other_sizes():
    team = bench_suite.Team("three", "three-arms", 2)
    sizes = load_config("three-arms").team().sizes
    robust = bench_suite.resolve_law("robust")
    fitted = dict(s.split("=", 1) for s in bench_suite.fit_settings(robust, team, sizes))
    assert fitted["network.output_scale"] == "[" + ", ".join(["500.0"] * sizes.joints) + "]"
    ilc = dict(
        s.split("=", 1)
        for s in bench_suite.fit_settings(bench_suite.resolve_law("ilc"), team, sizes)
    )
    assert "network.output_scale" not in ilc  # the network is off: its sizes do not matter
    working = dc.replace(robust, settings=bench_suite._compensator_settings(load_config("working")))
    with pytest.raises(ConfigError, match="network.output_scale has 5 entries"):
        bench_suite.fit_settings(working, team, sizes)


@pytest.mark.parametrize(
    "law, says",
    [
        ("no/such.yaml", "no such config file"),
        ("robust.yml", "no such config file"),
        ("nonsense", "not a named config"),
        ("mm_drake.examples.nowhere:make", "cannot find the module"),
        ("tests/nowhere.py:make", "no file"),
        ("mm_drake.examples.integral:", "baseline.factory: must be"),
        ("ilc", "already on the table"),
    ],
)
def test_a_bad_law_is_one_line(tmp_path, capsys, law, says):
    code = cli.main(["bench", law, "--out", str(tmp_path / "b"), "--check"])
    err = capsys.readouterr().err.strip()
    assert code == cli.EXIT_BAD_INPUT
    assert len(err.splitlines()) == 1 and says in err, err
    assert not (tmp_path / "b").exists()


def test_bad_options_are_one_line(tmp_path, capsys):
    for argv, says in (
        (["bench", "--suite", "huge", "--out", str(tmp_path / "b"), "--check"], "unknown suite"),
        (["bench", "--check"], "--out: required"),
        (["bench", "--out", "x", "--scheduler", "localhost:8786"], "has no scheme"),
        (["bench", "--workers", "2", "--scheduler", "tcp://h:1", "--out", "x"], "not allowed"),
    ):
        code = cli.main(argv)
        err = capsys.readouterr().err.strip()
        assert code == cli.EXIT_BAD_INPUT and len(err.splitlines()) == 1 and says in err, err


# ---------------------------------------------------------------- measures and the score


def result(name, mu, position, force, status="done", reason=""):
    rows = [
        {"trial": i + 1, "mu": m, "position_error": p, "force_error": f, "wall_time": 0.5}
        for i, (m, p, f) in enumerate(zip(mu, position, force))
    ]
    task = Task(name, name.split("@")[0], "paper@ideal", "working", (), ())
    return {"task": task, "rows": rows, "status": status, "reason": reason, "wall_time": 1.0}


def test_a_law_that_learns_nothing_scores_one_and_a_divergence_counts():
    reference = result("no-compensator", [2, 2, 2], [1, 1, 0.8], [4, 4, 4])
    same = bench.run_measures(reference, 3, reference, {1: 5.0, 2: 7.0, 3: 6.0})
    assert same["position_ratio"] == 1 and same["force_ratio"] == 1 and same["run_score"] == 1
    assert same["peak_torque"] == 7.0 and same["rises"] == 0 and same["mu_ratio"] == 1
    better = bench.run_measures(
        result("x", [2, 1, 1.5], [1, 0.5, 0.2], [4, 2, 1]), 3, reference, {}
    )
    assert better["position_ratio"] == pytest.approx(0.25)
    assert better["force_ratio"] == pytest.approx(0.25)
    assert better["run_score"] == pytest.approx(0.25) and better["rises"] == 1
    assert math.isnan(better["peak_torque"])
    diverged = bench.run_measures(
        result("y", [2], [1], [4], "diverged at trial 2, t = 0.310 s", "NaN in the state"),
        3,
        reference,
        {},
    )
    assert diverged["diverged_at"] == 2 and diverged["complete"]
    assert diverged["run_score"] == bench.DIVERGED_SCORE
    lost = bench.run_measures(
        result("z", [2], [1], [4], "failed: no worker for 60 s"), 3, reference, {}
    )
    assert not lost["complete"] and math.isnan(lost["run_score"])


def test_a_diverged_reference_compares_at_the_last_trial_it_finished():
    """The uncompensated run stops at trial 3 of 4 (wear, say): a law that finished is compared
    at trial 2; the reference itself counts as diverged; without a finished trial of the
    reference, no comparison (the run cannot be scored)."""
    stopped = result(
        "no-compensator", [2, 2], [1.0, 2.0], [4.0, 8.0], "diverged at trial 3, t = 1.2 s", "NaN"
    )
    law = result("x", [2, 1, 1, 1], [0.5, 0.5, 0.3, 0.1], [1.0, 2.0, 3.0, 4.0])
    run = bench.run_measures(law, 4, stopped, {})
    assert run["compared_at"] == 2
    assert run["position_ratio"] == pytest.approx(0.25) and run["force_ratio"] == 0.25
    assert run["run_score"] == pytest.approx(0.25)
    assert bench.run_measures(stopped, 4, stopped, {})["run_score"] == bench.DIVERGED_SCORE
    at_once = result("no-compensator", [], [], [], "diverged at trial 1, t = 0.1 s", "NaN")
    run = bench.run_measures(law, 4, at_once, {})
    assert run["compared_at"] is None and math.isnan(run["run_score"])


def test_runs_whose_reference_never_finished_a_trial_are_left_out_of_every_score(tmp_path):
    """The uncompensated run of seed 1 diverges in trial 1: that seed's runs of every law are
    left out of the scores (the same runs for every law), the other seed's still count."""
    data = fake_bench(
        tmp_path,
        {"no-compensator@paper@ideal__seed=1": "diverged at trial 1, t = 0.1 s"},
        empty={"no-compensator@paper@ideal__seed=1"},
    )
    scores = data["scores"]
    assert all(entry["left_out"] == 1 and entry["ranked"] for entry in scores.values())
    assert scores["no-compensator"]["score"] == pytest.approx(1.0)
    assert scores["robust"]["score"] == pytest.approx(0.5)
    text = bench_board.markdown(data)
    assert "1 left out (the uncompensated loop diverged in trial 1)" in text
    assert "(not scored: the uncompensated loop diverged in trial 1)" in text


def fake_bench(tmp_path, statuses, empty=()):
    """bench.measure on made-up results of the tiny suite: every law a copy of the reference
    with its errors scaled, `statuses` naming the tasks that did not finish (those in `empty`
    without a finished trial)."""
    suite = bench_suite.Suite(
        "tiny",
        "tiny-1",
        (bench_suite.Team("paper", "working", 2),),
        (bench_suite.Scenario("ideal", ()),),
        (0, 1),
        "0" * 64,
    )
    laws = bench_suite.project_laws()
    tasks = bench_suite.suite_tasks(suite, laws)
    scale = {name: 0.5**index for index, name in enumerate(bench_suite.PROJECT_LAWS)}
    scale["no-compensator"] = 1.0
    results = []
    for task in tasks:
        s = scale[task.variant]
        status = statuses.get(task.name, "done")
        made = result(task.name, [3, 2], [1, s], [2, 2 * s], status)
        if task.name in empty:
            made["rows"] = []
        made["task"] = task
        results.append(made)
    return bench.measure(suite, laws, tasks, results, {}, tmp_path)


def test_the_score_ranks_and_an_unfinished_law_is_not_ranked(tmp_path):
    data = fake_bench(tmp_path, {"ilc@paper@ideal__seed=1": "failed: 1 worker died"})
    scores = data["scores"]
    assert scores["no-compensator"]["score"] == pytest.approx(1.0)
    assert scores["robust"]["score"] == pytest.approx(0.5)
    assert scores["adaptive"]["score"] == pytest.approx(0.125)
    assert not scores["ilc"]["ranked"] and scores["ilc"]["score"] is None
    order = [name for _, name, _ in bench_board.ranking(data)]
    assert order[-1] == "ilc" and order.index("adaptive") < order.index("robust")
    text = bench_board.markdown(data)
    assert "not ranked: 1 of 2 runs unfinished" in text
    assert "| paper | ideal | ilc (partial: 1 unfinished) |" in text
    json.dumps(data, allow_nan=False)  # every number finite or null


def test_the_page_is_self_contained_with_a_plot_per_team_and_scenario(tmp_path):
    data = fake_bench(tmp_path, {})
    page = bench_board.html_page(data)
    assert page.count("src='data:image/png;base64,") == 1
    assert "http://" not in page and "https://" not in page and "<script" not in page
    for law in bench_suite.PROJECT_LAWS:
        assert f"<td>{law}</td>" in page


def test_compare_names_what_changed(tmp_path):
    a = fake_bench(tmp_path, {})
    b = json.loads(json.dumps(a))
    b["scores"]["robust"]["score"] = 0.25
    b["cells"][1]["position_ratio"] = [0.2, 0.2, 0.2]
    text = bench_board.compare(a, b)
    assert "| robust | 0.5 | 0.25 | -50.0 % |" in text
    assert "| robust | paper | ideal | position / uncomp. | 0.5 | 0.2 |" in text
    assert "No cell's median changed" in bench_board.compare(a, a)


def test_compare_refuses_what_is_not_a_bench_json(tmp_path, capsys):
    bad = tmp_path / "x.json"
    bad.write_text('{"bench": 99}')
    code = cli.main(["bench", "--compare", str(bad), str(bad)])
    err = capsys.readouterr().err.strip()
    assert code == cli.EXIT_BAD_INPUT and "is not a bench.json" in err, err


# ---------------------------------------------------------------- the nominal model only

SEEN = {}


def recording_law(config):
    """A factory that records what it can see, then is the integral law."""
    from mm_drake.examples.integral import make_compensator

    team = config.team()
    SEEN["plant_parameters"] = config.plant_parameters
    SEEN["scenario"] = config.scenario
    SEEN["parameters"] = team.parameters()
    SEEN["yaml"] = config.to_yaml()
    for name in ("true_parameters", "description", "kinematics"):
        try:
            getattr(team, name)
            SEEN[name] = "readable"
        except AttributeError as error:
            SEEN[name] = str(error)
    return make_compensator(config)


@pytest.mark.parametrize("system", ["working", "three-arms"])
def test_a_law_is_given_the_nominal_model_only(system):
    from mm_drake.diagram.closed_loop import build_diagram, plant_parameters

    overrides = ["scenario.payload_mass=1.5", "scenario.friction_growth=0.02"]
    config = load_config(system, overrides)
    SEEN.clear()
    build_diagram(config, compensator=recording_law)  # as a factory named by a config is
    truth, nominal = plant_parameters(config), config.team().nominal_parameters
    assert not np.allclose(truth, nominal)  # the model error the law must learn
    assert np.array_equal(SEEN["parameters"], nominal)
    assert SEEN["plant_parameters"] == config.controller_parameters
    assert SEEN["scenario"].payload_mass == 0 and SEEN["scenario"].friction_growth == 0
    for name in ("true_parameters", "description", "kinematics"):
        assert "nominal model only" in SEEN[name], SEEN[name]
    seen = yaml.safe_load(SEEN["yaml"])  # what the law could save: the nominal model twice
    assert seen["plant_parameters"] == seen["controller_parameters"]
    assert seen["scenario"]["payload_mass"] == 0


# ---------------------------------------------------------------- end to end


@pytest.mark.slow
def test_a_tiny_suite_end_to_end_with_a_custom_law(tiny, tmp_path, capsys):
    out = tmp_path / "b"
    law = "mm_drake.examples.integral:make_compensator"
    argv = ["bench", law, "--suite", tiny, "--out", str(out), "--workers", "2"]
    assert cli.main(argv) == 0
    data = json.loads((out / "bench.json").read_text())
    assert data["suite"] == "tiny-1" and data["package_version"]
    assert all(s["ranked"] for s in data["scores"].values())
    assert data["scores"]["no-compensator"]["score"] == pytest.approx(1.0)
    assert "integral" in data["scores"]
    assert all(len(r["config_digest"]) == 64 for c in data["cells"] for r in c["runs"])
    peaks = [c["peak_torque"][0] for c in data["cells"]]
    assert all(p is not None and p > 0 for p in peaks)
    board = (out / "leaderboard.md").read_text()
    assert "| integral |" in board or " integral |" in board
    page = (out / "leaderboard.html").read_text()
    assert page.count("data:image/png;base64,") == 2  # paper x (ideal, heavy)
    # a second bench into the same directory is refused; --resume re-reads it, runs nothing
    capsys.readouterr()
    assert cli.main(argv) == cli.EXIT_BAD_INPUT
    assert "holds a bench run already" in capsys.readouterr().err
    trials = {p: p.read_bytes() for p in out.glob("tasks/*/trials.csv")}
    assert cli.main([*argv, "--resume"]) == 0
    assert {p: p.read_bytes() for p in out.glob("tasks/*/trials.csv")} == trials
    again = json.loads((out / "bench.json").read_text())
    assert again["scores"] == data["scores"]
    # --resume with another law list is refused, naming what differs
    capsys.readouterr()
    assert cli.main([*argv[:1], *argv[2:], "--resume"]) == cli.EXIT_BAD_INPUT
    assert "laws differs" in capsys.readouterr().err
    assert cli.main(["bench", "--compare", str(out / "bench.json"), str(out / "bench.json")]) == 0
    assert "No cell's median changed" in capsys.readouterr().out


@pytest.mark.slow
def test_a_tiny_suite_measures_transfer_end_to_end(tiny_transfer, tmp_path):
    """The transfer column from real runs: the uncompensated loop scores 1 exactly on its own
    held-out tasks, the exact model far below, every law has a transfer score, the boards show
    the column, and --compare reads an old board (no transfer) beside it."""
    out = tmp_path / "b"
    argv = ["bench", "--suite", tiny_transfer, "--out", str(out), "--workers", "2"]
    assert cli.main(argv) == 0
    data = json.loads((out / "bench.json").read_text())
    transfer = {name: s["transfer"] for name, s in data["scores"].items()}
    assert all(t["ranked"] for t in transfer.values())
    assert transfer["no-compensator"]["score"] == 1.0
    assert transfer["exact-model"]["score"] < 0.2
    assert "Transfer: train on the team's task family" in (out / "leaderboard.md").read_text()
    assert "| paper | ilc |" in (out / "leaderboard.md").read_text()
    page = (out / "leaderboard.html").read_text()
    assert page.count("alt='train and held-out errors'") == 1
    runs = [r for c in data["transfer_cells"] for r in c["runs"]]
    assert all(len(r["error"]) == 4 for r in runs if r["status"] == "done")
    old = dict(data)
    for key in ("transfer", "transfer_cells", "transfer_formula"):
        old.pop(key)
    old["scores"] = {
        n: {k: v for k, v in s.items() if k != "transfer"} for n, s in data["scores"].items()
    }
    text = bench_board.compare(old, data)
    assert "| no-compensator | 1 | 1 | +0.0 % | - | 1 |" in text


@pytest.mark.slow
def test_the_benchmark_page_s_commands_are_valid(monkeypatch, capsys):
    """Every `mm-drake bench` command in docs/BENCHMARK.md's code blocks passes --check."""
    import re
    import shlex

    root = pathlib.Path(__file__).parents[1]
    monkeypatch.chdir(root)
    text = (root / "docs" / "BENCHMARK.md").read_text()
    blocks = re.findall(r"^```\n(.*?)^```", text, flags=re.M | re.S)
    commands = [
        line for block in blocks for line in block.splitlines() if line.startswith("mm-drake")
    ]
    assert len(commands) >= 4
    for command in commands:
        code = cli.main(shlex.split(command)[1:] + ["--check"])
        assert code == 0, f"{command}: {capsys.readouterr().err}"


def test_a_bench_that_loses_every_worker_writes_its_board_unranked(tiny, tmp_path, monkeypatch):
    """run_tasks stops (every worker lost) with half the runs done: the board is written,
    the laws with a missing run unranked and their cells marked partial, then exit 7."""
    from mm_drake.core.exits import EXIT_WORKERS_LOST
    from mm_drake.experiment.cluster import SweepError

    def half_done(tasks, out, **kwargs):
        results = []
        for index, task in enumerate(tasks):
            status = "done" if index % 2 == 0 or task.variant == "no-compensator" else "failed: x"
            made = result(task.name, [3, 2, 1], [1, 0.5, 0.4], [2, 1, 1], status)
            made["task"] = task
            results.append(made)
        error = SweepError("sweep: no worker for 60 s", EXIT_WORKERS_LOST)
        error.results = results
        raise error

    monkeypatch.setattr(bench, "run_tasks", half_done)
    monkeypatch.setattr(bench, "check_laws", lambda tasks: ({}, {}))
    out = tmp_path / "b"
    with pytest.raises(SweepError):
        bench.run_bench([], tiny, out, progress=None)
    data = json.loads((out / "bench.json").read_text())
    assert data["scores"]["no-compensator"]["ranked"]
    assert not data["scores"]["ilc"]["ranked"] and data["scores"]["ilc"]["score"] is None
    assert "(partial: 1 unfinished)" in (out / "leaderboard.md").read_text()


def test_transfer_cells_from_transfer_csv_a_divergence_and_a_damaged_file(tmp_path):
    """The transfer column from the files a worker writes: a run's ratio is its transfer.csv's
    geometric mean, a diverged run counts 10, a damaged transfer.csv leaves its run unmeasured
    (named) and its law unranked, the others ranked."""
    from mm_drake.experiment.transfer import TRANSFER_COLUMNS

    suite = bench_suite.Suite(
        "tiny",
        "tiny-2",
        (bench_suite.Team("paper", "working", 2),),
        (),
        (0,),
        "0" * 64,
        (bench_suite.TransferTeam("paper", 4, 2, ()),),
    )
    laws = [bench_suite.resolve_law(name) for name in ("ilc", "robust", "no-compensator")]
    ratios = {"ilc": [0.25, 1.0], "robust": None, "no-compensator": [1.0, 1.0]}
    results = []
    for law in laws:
        name = f"{law.name}@paper@transfer__seed=0"
        folder = tmp_path / "tasks" / name
        folder.mkdir(parents=True)
        status = "done"
        if law.name == "robust":
            status = "diverged at trial 3, t = 0.1 s"
        else:
            lines = [",".join(TRANSFER_COLUMNS)]
            for trial, ratio in zip((3, 4), ratios[law.name]):
                lines.append(f"{trial},{trial - 2},0.5,1.0,1.0,1.0,1.0,{ratio}")
            (folder / "transfer.csv").write_text("\r\n".join(lines) + "\r\n")
        made = result(name, [1, 1, 1, 1], [1] * 4, [1] * 4, status)
        if status != "done":
            made["rows"] = made["rows"][:2]
        made["task"] = Task(name, law.name, "paper@transfer", "working", (), ())
        results.append(made)
    data = bench.measure(suite, laws, [], results, {}, tmp_path)
    scores = {name: s["transfer"] for name, s in data["scores"].items()}
    assert scores["ilc"]["score"] == pytest.approx(0.5)  # sqrt(0.25 x 1)
    assert scores["robust"]["score"] == pytest.approx(10.0) and scores["robust"]["diverged"] == 1
    assert scores["no-compensator"]["score"] == pytest.approx(1.0)
    (tmp_path / "tasks" / "ilc@paper@transfer__seed=0" / "transfer.csv").write_text("x,y\r\n")
    data = bench.measure(suite, laws, [], results, {}, tmp_path)
    ilc = data["scores"]["ilc"]["transfer"]
    assert not ilc["ranked"] and ilc["unmeasured"] == 1
    run = next(c for c in data["transfer_cells"] if c["law"] == "ilc")["runs"][0]
    assert "transfer.csv line 1" in run["reason"]
    assert data["scores"]["no-compensator"]["transfer"]["ranked"]
