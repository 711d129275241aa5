"""The CLI a newcomer meets: --version, configs, config, --check, --scenario, --seed, the words
of each compensator kind, --quiet, animations only when asked, what a divergence leaves, sweep
files' unknown keys and `set:` strings."""

import csv
import pathlib

import numpy as np
import pytest
import yaml

from mm_drake import cli
from mm_drake.config.scenarios import scenario_overrides
from mm_drake.config.schema import config_from_yaml, load_config, named_configs
from mm_drake.experiment.results import CSV_COLUMNS, read_trials_csv
from mm_drake.experiment.sweep import load_sweep
from mm_drake.studies.run import TrialDiverged, TrialRunner

SHORT = "simulation.trial_duration=0.5"
SCRIPTS = pathlib.Path(__file__).parents[1] / "scripts"


def test_version_and_help_name_the_exit_codes(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "300")  # argparse wraps its help to the terminal
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == "mm-drake 0.1.0"
    for argv in (["--help"], ["run", "--help"]):
        assert cli.main(argv) == 0
        out = capsys.readouterr().out
        for code in (cli.EXIT_BAD_INPUT, cli.EXIT_DIVERGED, cli.EXIT_INTERRUPTED):
            assert f"\n  {code} " in out
    assert cli.main(["run", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    for name in named_configs():
        assert name in out
    assert "network.seed, baseline.adaptive_seed, scenario.noise_seed" in out


def test_configs_lists_every_named_config_on_one_line(capsys):
    assert cli.main(["configs"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [line.split()[0] for line in lines[: len(named_configs())]]
    assert names == named_configs()
    assert any(line.startswith("working ") and "default" in line for line in lines)


def test_config_prints_the_resolved_yaml(capsys, tmp_path):
    assert (
        cli.main(
            [
                "config",
                "working",
                "--set",
                "network.learning_rate=1e-3",
                "--scenario",
                "wear",
                "--seed",
                "4",
                "--trials",
                "9",
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert text.startswith("# mm-drake config working <- defaults")
    printed = config_from_yaml(text)
    expected = load_config(
        "working",
        scenario_overrides("wear")
        + [
            "network.learning_rate=1e-3",
            "trials=9",
            "network.seed=4",
            "baseline.adaptive_seed=4",
            "scenario.noise_seed=4",
            "tasks.seed=4",
        ],
    )
    assert printed == expected
    path = tmp_path / "printed.yaml"
    path.write_text(text)
    assert load_config(str(path)) == expected  # loadable again with --config FILE


def test_run_check_validates_and_builds_without_writing(tmp_path, capsys):
    out = tmp_path / "o"
    assert (
        cli.main(
            ["run", "--config", "mm_drake/examples/integral.yaml", "--out", str(out), "--check"]
        )
        == 0
    )
    assert "valid, the diagram builds" in capsys.readouterr().out
    assert not out.exists()
    assert cli.main(["run", "--out", str(out), "--check", "--set", "gains.kp=[-1, 2]"]) == 2
    assert not out.exists()


def test_seed_seeds_every_random_part(tmp_path):
    """--seed changes the initial weights (network), V (adaptive) and the noise draws."""
    runs = []

    def first_mu(config_name, seed, *extra):
        runs.append(None)
        out = tmp_path / f"run{len(runs)}"
        argv = [
            "run",
            "--config",
            config_name,
            "--trials",
            "1",
            "--out",
            str(out),
            "--no-figures",
            "--quiet",
            "--set",
            SHORT,
            *extra,
        ]
        if seed is not None:
            argv += ["--seed", str(seed)]
        assert cli.main(argv) == 0
        return read_trials_csv(out / "trials.csv")[0]["mu"]

    assert first_mu("adaptive", 1) != first_mu("adaptive", None)
    assert first_mu("adaptive", 0) == first_mu("adaptive", None)
    noisy = ["--scenario", "noise", "--set", "network.enabled=false"]
    assert first_mu("no-compensator", 1, *noisy) != first_mu("no-compensator", None, *noisy)


def test_named_scenario_by_name(tmp_path, capsys):
    assert (
        cli.main(
            [
                "run",
                "--config",
                "no-compensator",
                "--scenario",
                "wear",
                "--trials",
                "1",
                "--out",
                str(tmp_path / "w"),
                "--no-figures",
                "--quiet",
            ]
        )
        == 0
    )
    saved = load_config(str(tmp_path / "w" / "config.yaml"))
    assert saved.scenario.friction_coulomb == [0.2] * 5
    assert cli.main(["run", "--scenario", "rust", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "invalid choice: 'rust'" in err, err


def test_option_errors_are_one_line(capsys):
    assert cli.main(["run", "--trials", "many", "--out", "x"]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--trials" in err, err
    assert cli.main(["run", "--animation", "--no-animation", "--out", "x"]) == 2


def test_each_kind_has_its_words(tmp_path, capsys):
    words = {
        "working": "dTheta",
        "ilc": "dtable",
        "adaptive": "d(V,W)",
        "mm_drake/examples/integral.yaml": "dstate",
    }
    for config, word in words.items():
        assert (
            cli.main(
                [
                    "run",
                    "--config",
                    config,
                    "--trials",
                    "1",
                    "--out",
                    str(tmp_path / word),
                    "--no-figures",
                    "--set",
                    SHORT,
                ]
            )
            == 0
        )
        out = capsys.readouterr().out
        progress = [line for line in out.splitlines() if line.startswith("trial ")]
        assert len(progress) == 1 and f"  {word} " in progress[0], out
        others = set(words.values()) - {word}
        assert not any(f" {other} " in progress[0] for other in others)
        if word != "dTheta":
            assert "Theta" not in out, out
    assert (
        cli.main(
            [
                "run",
                "--config",
                "no-compensator",
                "--trials",
                "1",
                "--out",
                str(tmp_path / "none"),
                "--no-figures",
                "--set",
                SHORT,
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "Theta" not in out and "no compensator: nothing learned" in out


def test_quiet_is_quiet_and_no_animations_unless_asked(tmp_path, capsys):
    out = tmp_path / "q"
    assert cli.main(["run", "--trials", "2", "--out", str(out), "--quiet", "--set", SHORT]) == 0
    printed = capsys.readouterr()
    assert printed.out == "" and printed.err == ""
    figures = out / "figures"
    assert (figures / "fig11_control_error.png").exists()
    assert not list(figures.glob("*.gif")) and not list(figures.glob("*.html"))
    assert (out / "claims.md").exists()


def test_animations_when_asked(tmp_path):
    out = tmp_path / "a"
    assert (
        cli.main(
            [
                "run",
                "--trials",
                "2",
                "--out",
                str(out),
                "--quiet",
                "--animation",
                "--set",
                "simulation.trial_duration=0.2",
                "--set",
                "keep_logs=[1]",
            ]
        )
        == 0
    )
    assert [p.name for p in sorted((out / "figures").glob("*.gif"))] == [
        "arms_trial_0001.gif",
        "arms_trial_0002.gif",
    ]
    assert [p.name for p in sorted((out / "figures").glob("*.html"))] == [
        "trial_0001.html",
        "trial_0002.html",
    ]


def test_a_divergence_keeps_the_log_to_the_stop(tmp_path, capsys):
    out = tmp_path / "div"
    code = cli.main(
        [
            "run",
            "--config",
            "no-compensator",
            "--trials",
            "3",
            "--out",
            str(out),
            "--set",
            "simulation.residual_bound=1e-12",
            "--quiet",
        ]
    )
    assert code == cli.EXIT_DIVERGED
    err = capsys.readouterr().err
    assert "trial 1 diverged at t = " in err and "diverged_trial_0001.npz" in err
    assert (out / "trials.csv").read_text().splitlines() == [",".join(CSV_COLUMNS)]
    with np.load(out / "logs" / "diverged_trial_0001.npz") as log:
        assert 0 < log["times"].size and log["times"][-1] <= float(log["stop_time"]) + 1e-12
        assert log["state"].shape == (10, log["times"].size)
        assert str(log["reason"]).startswith("constraint residual")
    assert not (out / "logs" / "trial_0001.npz").exists()


def test_after_a_divergence_the_figures_of_what_finished(tmp_path, monkeypatch, capsys):
    real = TrialRunner.run_trial

    def diverge_at_3(self, trial):
        if trial == 3:
            real(self, trial)
            raise TrialDiverged(trial, 0.42, "singular pose")
        return real(self, trial)

    monkeypatch.setattr(TrialRunner, "run_trial", diverge_at_3)
    out = tmp_path / "crash"
    assert (
        cli.main(
            [
                "run",
                "--config",
                "working",
                "--trials",
                "5",
                "--out",
                str(out),
                "--set",
                SHORT,
                "--set",
                "keep_logs=[1, 2]",
            ]
        )
        == cli.EXIT_DIVERGED
    )
    printed = capsys.readouterr()
    assert "trial 3 diverged at t = 0.4200 s" in printed.err
    assert [r["trial"] for r in read_trials_csv(out / "trials.csv")] == [1, 2]
    assert (out / "claims.md").read_text().startswith(f"{out}: 2 trials")
    assert (out / "figures" / "fig11_control_error.png").exists()
    assert (out / "figures" / "fig12_tip_path.png").exists()
    assert (out / "logs" / "diverged_trial_0003.npz").exists()


# ---------------------------------------------------------------- sweep files


def _sweep(tmp_path, text):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text, words",
    [
        (
            "variants:\n  - {name: a, config: working, sets: ['trials=2']}\n",
            "sweep.variants[0]: unknown key 'sets'; allowed: name, config, set",
        ),
        (
            "scenarios:\n  - {name: a, overrides: ['trials=2']}\n",
            "sweep.scenarios[0]: unknown key 'overrides'",
        ),
        ("scenarios: [rust]\n", "sweep.scenarios[0].scenario: unknown name 'rust'"),
        (
            "variants:\n  - {config: working, set: [1, 2]}\n",
            "sweep.variants[0].set: must be a list of key.path=value strings",
        ),
        (
            "random: {n: 2, seeds: 1, ranges: {trials: {low: 1, high: 3}}}\n",
            "sweep.random: unknown key 'seeds'",
        ),
        (
            "random: {n: 2, ranges: {network.learning_rate: {low: 1, hi: 3}}}\n",
            "sweep.random.ranges.network.learning_rate: unknown key 'hi'",
        ),
    ],
)
def test_bad_sweep_files_are_one_line(tmp_path, text, words, capsys):
    path = _sweep(tmp_path, text)
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "o")]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err
    assert not (tmp_path / "o").exists()


def test_set_as_one_string_is_one_override(tmp_path):
    path = _sweep(
        tmp_path,
        "variants:\n  - {name: a, config: working, set: 'trials=2'}\n"
        "  - {name: b, config: working, set: ['trials=3']}\n",
    )
    tasks, _ = load_sweep(path)
    assert [t.overrides for t in tasks] == [("trials=2",), ("trials=3",)]


# The comparison sweep's scenarios as they were written out before they had names.
OLD_SCENARIOS = {
    "ideal": (),
    "noise": (
        "scenario.noise_q=0.0002",
        "scenario.noise_qdot=0.005",
        "scenario.noise_lambda=0.05",
        "force_sensor.time_constant=0.03",
    ),
    "wear": (
        "scenario.friction_viscous=[0.5, 0.5, 0.5, 0.5, 0.5]",
        "scenario.friction_coulomb=[0.2, 0.2, 0.2, 0.2, 0.2]",
        "scenario.friction_growth=0.02",
    ),
    "payload": ("scenario.payload_mass=1.0", "scenario.payload_trial=125"),
    "start-pose": ("scenario.initial_offset_deg=[2.0, -2.0]",),
}


def test_the_comparison_sweep_by_name_is_the_same_tasks():
    """The named scenarios give each task the overrides the sweep used to write out; the
    networks (network, adaptive, robust) run 5 seeds each, the others one."""
    tasks, _ = load_sweep(SCRIPTS / "comparison_sweep.yaml")
    assert len(tasks) == 5 * (3 + 3 * 5)
    for task in tasks:
        assert task.name.startswith(f"{task.variant}@{task.scenario}")
        seeds = [f"{key}={value}" for key, value in task.swept]
        assert task.overrides == ("trials=250", *OLD_SCENARIOS[task.scenario], *seeds)
        assert len(seeds) == (1 if task.variant in ("network", "adaptive", "robust") else 0)


def test_a_named_scenario_in_a_sweep_may_be_renamed_and_extended(tmp_path):
    path = _sweep(
        tmp_path,
        "variants: [{name: n, config: no-compensator}]\nscenarios:\n"
        "  - {name: worn, scenario: wear,"
        " set: 'scenario.friction_growth=0.05'}\n",
    )
    (task,), _ = load_sweep(path)
    assert task.name == "n@worn"
    assert task.overrides == (*OLD_SCENARIOS["wear"], "scenario.friction_growth=0.05")


def test_sweep_check_runs_nothing(tmp_path, capsys):
    assert (
        cli.main(
            [
                "sweep",
                str(SCRIPTS / "comparison_sweep.yaml"),
                "--out",
                str(tmp_path / "o"),
                "--check",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "90 tasks" in out and "network" in out and "@wear" in out
    assert not (tmp_path / "o").exists()


def test_summary_has_status_and_reason_columns(tmp_path):
    from mm_drake.experiment.sweep import run_sweep

    path = _sweep(
        tmp_path,
        "trials: 1\nvariants:\n  - {name: ok, config: no-compensator, "
        f"set: '{SHORT}'}}\n  - {{name: bad, config: no-compensator, set: "
        f"['{SHORT}', 'simulation.residual_bound=1e-12']}}\n",
    )
    run_sweep(path, tmp_path / "out", workers=1, progress=None)
    with open(tmp_path / "out" / "summary.csv", newline="") as handle:
        rows = {row["task"]: row for row in csv.DictReader(handle)}
    assert (rows["ok"]["status"], rows["ok"]["reason"]) == ("done", "")
    assert rows["bad"]["status"].startswith("diverged at trial 1, t = ")
    assert rows["bad"]["reason"].startswith("constraint residual")
    assert yaml.safe_load((tmp_path / "out" / "tasks" / "bad" / "config.yaml").read_text())
