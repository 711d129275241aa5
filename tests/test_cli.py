"""The mm-drake command end to end: results on disk, resume, overrides, bad input, divergence."""

import csv
import re
import signal

import numpy as np
import pytest

from mm_drake import cli
from mm_drake.cli import signals
from mm_drake.config.schema import CONFIG_DIR, Config, load_config
from mm_drake.core.metrics import mu_rises
from mm_drake.experiment.results import CSV_COLUMNS, ResultsDirectory, read_trials_csv
from mm_drake.studies.run import TrialRunner
from mm_drake.systems.cooperative import CooperativePlant

SHORT = "simulation.trial_duration=0.5"


def run(*args):
    return cli.main(["run", *args, "--no-figures", "--quiet"])


def rows_without_wall_time(path):
    with open(path, newline="") as handle:
        return [
            {k: v for k, v in row.items() if k != "wall_time"} for row in csv.DictReader(handle)
        ]


def test_run_writes_results_as_trials_finish(tmp_path):
    out = tmp_path / "run"
    assert (
        run("--config", "working", "--trials", "3", "--out", str(out), "--set", "keep_logs=[2]")
        == 0
    )
    header = (out / "trials.csv").read_text().splitlines()[0].split(",")
    assert header == list(CSV_COLUMNS)
    assert header[:4] == ["trial", "mu", "position_error", "force_error"]
    rows = read_trials_csv(out / "trials.csv")
    assert [r["trial"] for r in rows] == [1, 2, 3]
    assert all(np.isfinite(r["mu"]) and r["mu"] > 0 for r in rows)
    saved = load_config(str(out / "config.yaml"))
    assert saved == load_config("working", ["trials=3", "keep_logs=[2]"])
    assert sorted(p.name for p in (out / "weights").iterdir()) == [
        "trial_0001.npy",
        "trial_0002.npy",
        "trial_0003.npy",
    ]
    assert sorted(p.name for p in (out / "logs").iterdir()) == ["trial_0002.npz", "trial_0003.npz"]
    final = np.load(out / "weights" / "trial_0003.npy")
    assert np.linalg.norm(final) == pytest.approx(rows[-1]["weight_norm"])


def test_the_seed_decides_the_run(tmp_path):
    """The same --seed twice: the same rows and weights, bit for bit; another seed: other
    initial weights, so other rows (an ignored --seed would give the same)."""
    for name, seed in (("a", 7), ("b", 7), ("c", 8)):
        assert (
            run(
                "--config",
                "working",
                "--trials",
                "2",
                "--seed",
                str(seed),
                "--set",
                SHORT,
                "--out",
                str(tmp_path / name),
            )
            == 0
        )
        assert load_config(str(tmp_path / name / "config.yaml")).network.seed == seed
    a, b, c = (rows_without_wall_time(tmp_path / name / "trials.csv") for name in "abc")
    assert a == b
    assert all(
        row_a[key] != row_c[key]
        for row_a, row_c in zip(a, c)
        for key in ("mu", "position_error", "force_error", "weight_norm")
    )
    for trial in (1, 2):
        weights = [
            np.load(tmp_path / name / "weights" / f"trial_{trial:04d}.npy") for name in "abc"
        ]
        np.testing.assert_array_equal(weights[0], weights[1])
        assert np.abs(weights[0] - weights[2]).max() > 1e-3


@pytest.mark.parametrize("signals, kept", [(1, [1, 2, 3]), (2, [1, 2])])
def test_resume_after_sigterm_is_identical_to_an_uninterrupted_run(
    tmp_path, monkeypatch, capsys, signals, kept
):
    """SIGTERM sent to this process from inside trial 3's simulation (the monitor, at t = 0.2
    s): one signal lets trial 3 finish and stops the run after it, a second stops it at once
    (trial 3 lost). Either way the resumed run equals an uninterrupted one in every column but
    wall_time, and in every weight and log."""
    full, cut = tmp_path / "full", tmp_path / "cut"
    args = ["--config", "working", "--trials", "6", "--set", SHORT, "--set", "keep_logs=[2, 3, 4]"]
    assert run(*args, "--out", str(full)) == 0
    real = TrialRunner._monitor
    sent = []

    def monitor(self, root_context):
        if self._trial == 3 and root_context.get_time() >= 0.2 and len(sent) < signals:
            sent.append(root_context.get_time())
            signal.raise_signal(signal.SIGTERM)
        return real(self, root_context)

    monkeypatch.setattr(TrialRunner, "_monitor", monitor)
    assert run(*args, "--out", str(cut)) == cli.EXIT_INTERRUPTED
    assert len(sent) == signals
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--resume" in err, err
    assert [r["trial"] for r in read_trials_csv(cut / "trials.csv")] == kept
    assert sorted(p.name for p in (cut / "weights").iterdir()) == [
        f"trial_{t:04d}.npy" for t in kept
    ]
    monkeypatch.undo()
    assert run(*args, "--out", str(cut), "--resume") == 0
    assert rows_without_wall_time(cut / "trials.csv") == rows_without_wall_time(full / "trials.csv")
    for trial in range(1, 7):
        np.testing.assert_array_equal(
            np.load(cut / "weights" / f"trial_{trial:04d}.npy"),
            np.load(full / "weights" / f"trial_{trial:04d}.npy"),
        )
    for trial in (2, 3, 4, 6):
        with (
            np.load(cut / "logs" / f"trial_{trial:04d}.npz") as a,
            np.load(full / "logs" / f"trial_{trial:04d}.npz") as b,
        ):
            assert a.files == b.files
            for name in a.files:
                np.testing.assert_array_equal(a[name], b[name])


def test_resume_extends_a_finished_run_but_refuses_another_config(tmp_path, capsys):
    out = str(tmp_path / "r")
    assert run("--config", "no-compensator", "--trials", "1", "--out", out) == 0
    assert run("--config", "no-compensator", "--trials", "2", "--out", out, "--resume") == 0
    assert len(read_trials_csv(tmp_path / "r" / "trials.csv")) == 2
    assert run("--config", "working", "--trials", "3", "--out", out, "--resume") == 2
    assert "another config" in capsys.readouterr().err
    assert run("--config", "no-compensator", "--trials", "2", "--out", out) == 2  # no --resume


BAD_OVERRIDES = [
    ("gains.kp=[-1, 50]", "gains.kp[0]"),
    ("gains.kv=[10]", "gains.kv"),
    ("simulation.trial_duration=0", "simulation.trial_duration"),
    ("simulation.step=-0.005", "simulation.step"),
    ("simulation.step=.inf", "simulation.step"),
    ("network.learning_rate=-1e-4", "network.learning_rate"),
    ("network.learning_rate=.nan", "network.learning_rate"),
    ("network.hidden_sizes=[0, 20]", "network.hidden_sizes[0]"),
    ("network.hidden_sizes=twenty", "network.hidden_sizes"),
    ("network.biases=3", "network.biases"),
    ("trajectory.q2_final_deg=[10, 10]", "trajectory.q2_final_deg"),
    ("trajectory.alpha=-5", "trajectory.alpha"),
    ("plant_parameters.three_link=[1, 2]", "plant_parameters.three_link"),
    ("estimator.kind=magic", "estimator.kind"),
    ("simulation.integration_scheme=rk4", "simulation.integration_scheme"),
    ("network.colour=blue", "network.colour"),
    ("trials=0", "trials"),
    ("force_sensor.time_constant=0.001", "force_sensor.time_constant"),
]


@pytest.mark.parametrize("override, field", BAD_OVERRIDES)
def test_bad_override_is_one_clear_line(override, field, tmp_path, capsys):
    out = tmp_path / "bad"
    assert run("--config", "working", "--out", str(out), "--set", override) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    # the field as written first (an alias may add the field it stands for in brackets)
    assert re.match(rf"mm-drake: error: {re.escape(field)}( \(.*\))?: ", err), err
    assert not out.exists(), "nothing may be simulated or written"


def test_bad_config_files(tmp_path, capsys):
    malformed = tmp_path / "malformed.yaml"
    malformed.write_text("network: {enabled: [}\n")
    wrong_type = tmp_path / "wrong.yaml"
    wrong_type.write_text("network:\n  learning_rate: fast\n")
    not_a_map = tmp_path / "list.yaml"
    not_a_map.write_text("- 1\n- 2\n")
    cases = [
        ("no-such-config", "unknown name"),
        (str(malformed), "not valid YAML"),
        (str(wrong_type), "network.learning_rate"),
        (str(not_a_map), "mapping"),
        (str(tmp_path / "missing.yaml"), "cannot read"),
    ]
    for name, words in cases:
        assert run("--config", name, "--out", str(tmp_path / "o")) == cli.EXIT_BAD_INPUT
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and words in err, err


def test_override_on_a_yaml_file(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(load_config("working").to_yaml())
    config = load_config(str(path), ["network.learning_rate=1e-4", "gains.kp=[60, 60]"])
    assert config.network.learning_rate == 1e-4 and config.gains.kp == [60.0, 60.0]
    assert isinstance(config, Config)


def test_divergence_stops_with_its_own_code(tmp_path, capsys):
    out = tmp_path / "div"
    code = run(
        "--config",
        "no-compensator",
        "--trials",
        "3",
        "--out",
        str(out),
        "--set",
        "simulation.residual_bound=1e-12",
    )
    assert code == cli.EXIT_DIVERGED
    err = capsys.readouterr().err
    assert "trial 1 diverged at t = " in err and "constraint residual" in err
    assert (out / "trials.csv").read_text().splitlines() == [",".join(CSV_COLUMNS)]


def test_an_error_inside_a_trial_is_a_divergence_and_keeps_every_finished_trial(
    tmp_path, monkeypatch, capsys
):
    """An exception raised inside the simulation (the plant's derivatives, called by Drake's
    integrator) at trial 3, t > 0.1 s: exit 3 naming the trial, the time and the error; trials 1
    and 2 stay on disk with their weights."""
    real = CooperativePlant.DoCalcTimeDerivatives
    trial = [0]
    monkeypatch.setattr(TrialRunner, "run_trial", _counting(TrialRunner.run_trial, trial))

    def derivatives(self, context, output):
        if trial[0] == 3 and context.get_time() > 0.1:
            raise ZeroDivisionError("float division by zero")
        real(self, context, output)

    monkeypatch.setattr(CooperativePlant, "DoCalcTimeDerivatives", derivatives)
    out = tmp_path / "crash"
    assert (
        run("--config", "working", "--trials", "5", "--set", SHORT, "--out", str(out))
        == cli.EXIT_DIVERGED
    )
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert re.search(r"trial 3 diverged at t = 0\.1\d* s: float division by zero", err), err
    assert [r["trial"] for r in read_trials_csv(out / "trials.csv")] == [1, 2]
    assert sorted(p.name for p in (out / "weights").iterdir()) == [
        "trial_0001.npy",
        "trial_0002.npy",
    ]


def _counting(run_trial, counter):
    def counted(self, trial):
        counter[0] = trial
        return run_trial(self, trial)

    return counted


def test_the_monitor_stops_a_trial_with_nan(tmp_path, monkeypatch, capsys):
    """A NaN in the plant's state at the start of trial 2 (set in its context after the
    reset): the monitor's NaN branch stops it, exit 3, trial 1 kept."""
    real = TrialRunner._reset

    def reset(self):
        real(self)
        if self._trial == 2:
            state = self.plant.GetMyMutableContextFromRoot(
                self.context
            ).get_mutable_continuous_state_vector()
            state.SetAtIndex(6, float("nan"))  # a joint rate

    monkeypatch.setattr(TrialRunner, "_reset", reset)
    out = tmp_path / "nan"
    assert (
        run("--config", "working", "--trials", "3", "--set", SHORT, "--out", str(out))
        == cli.EXIT_DIVERGED
    )
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert re.search(r"trial 2 diverged at t = [\d.]+ s: a signal is NaN or infinite", err), err
    assert [r["trial"] for r in read_trials_csv(out / "trials.csv")] == [1]


def test_the_monitor_stops_a_signal_over_its_bound(tmp_path, capsys):
    """simulation.signal_bound 2.2: the largest |state| or |lambda| is 2.09 at t = 0 and grows
    past 2.2 within trial 1 (lambda1 rises to 5 N), so the monitor's signal branch stops it
    there, not at the start; the residual stays far below its bound."""
    out = tmp_path / "bound"
    assert (
        run(
            "--config",
            "working",
            "--trials",
            "2",
            "--set",
            SHORT,
            "--set",
            "simulation.signal_bound=2.2",
            "--out",
            str(out),
        )
        == cli.EXIT_DIVERGED
    )
    err = capsys.readouterr().err.strip()
    match = re.search(r"trial 1 diverged at t = ([\d.]+) s: a signal exceeds the bound 2.2;", err)
    assert match and len(err.splitlines()) == 1, err
    assert 0.01 < float(match.group(1)) < 0.5
    assert read_trials_csv(out / "trials.csv") == []


def test_a_directory_named_like_a_config_does_not_hide_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "working").mkdir()  # e.g. a results directory named after its config
    assert load_config("working") == load_config(str(CONFIG_DIR / "working.yaml"))


def test_claims_of_a_run_without_a_finished_trial(tmp_path, capsys):
    out = tmp_path / "empty"
    # what an interrupt in trial 1 leaves: the config and the CSV header
    ResultsDirectory(out).start(load_config("working"), resume=False)
    assert cli.main(["claims", str(out)]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "no finished trial" in err, err


def test_rises_of_mu_above_noise():
    np.testing.assert_array_equal(
        mu_rises([7.1, 7.1 * (1 + 1e-13), 7.2, 7.0, 7.0 * (1 + 2e-9)]), [False, True, False, True]
    )


def test_a_signal_stops_the_run_after_the_current_trial_and_a_second_at_once():
    stop = signals.StopAfterTrial()
    stop.check()  # nothing asked yet
    stop(signal.SIGTERM, None)  # the handler returns: the trial in progress goes on
    with pytest.raises(signals.Interrupted):
        stop.check()  # at the end of that trial
    with pytest.raises(signals.Interrupted):
        stop(signal.SIGINT, None)  # a second signal


@pytest.mark.parametrize("what", ["weights", "row"])
def test_a_full_disk_is_one_line_keeps_the_finished_trials_and_resumes(
    tmp_path, monkeypatch, capsys, what
):
    """No space left while trial 3's weights or its CSV row are written: exit 4 with one line
    naming the file, trials 1-2 whole on disk (no partial file), and --resume then equals an
    uninterrupted run."""
    import errno

    import mm_drake.experiment.results as results

    full, cut = tmp_path / "full", tmp_path / "cut"
    args = ["--config", "working", "--trials", "4", "--set", SHORT]
    assert run(*args, "--out", str(full)) == 0
    real_save, real_open = results.atomic_save, results.open_for_writing

    def full_disk():
        return OSError(errno.ENOSPC, "No space left on device")

    def atomic_save(path, write, *rest):
        if what == "weights" and path.name == "trial_0003.npy":

            def half(handle):
                handle.write(b"\x93NUMPY")
                raise full_disk()

            return real_save(path, half, *rest)
        return real_save(path, write, *rest)

    def open_(root, path, mode="wb", *a, **k):
        handle = real_open(root, path, mode, *a, **k)
        if what == "row" and path.name == "trials.csv" and mode == "a":
            if len(read_trials_csv(path)) == 2:
                handle.write("3,7.0")  # a row cut short by the full disk
                handle.flush()
                raise full_disk()
        return handle

    monkeypatch.setattr(results, "atomic_save", atomic_save)
    monkeypatch.setattr(results, "open_for_writing", open_)
    assert run(*args, "--out", str(cut)) == cli.EXIT_WRITE_FAILED
    err = capsys.readouterr().err.strip()
    name = "trial_0003.npy" if what == "weights" else "trials.csv"
    assert len(err.splitlines()) == 1 and name in err and "No space left" in err, err
    assert "--resume" in err
    monkeypatch.undo()
    assert not list(cut.rglob("*.partial"))
    assert run(*args, "--out", str(cut), "--resume") == 0
    assert rows_without_wall_time(cut / "trials.csv") == rows_without_wall_time(full / "trials.csv")


def test_a_results_dir_from_before_a_field_existed_says_its_default(tmp_path, capsys):
    """A config.yaml without a field added later (network.leakage) is refused in one line
    that names the field and its default; written in, the directory reads again."""
    out = tmp_path / "old"
    assert run("--config", "working", "--trials", "1", "--set", SHORT, "--out", str(out)) == 0
    saved = out / "config.yaml"
    text = saved.read_text()
    assert "\n  leakage: 0.0\n" in text
    saved.write_text(text.replace("\n  leakage: 0.0\n", "\n"))
    assert cli.main(["claims", str(out)]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "lacks the field network.leakage" in err and "its default, 0.0," in err, err
    saved.write_text(text)
    assert cli.main(["claims", str(out)]) == 0
