"""What a results directory can and cannot do (issue 25, docs/TRUST.md), through the real
CLI (`mm_drake.cli.main` in process, a second process where a second writer is the case):

- security: reading a results directory (claims, figures, table claims, resume) imports no
  factory; `config`, `run --check` and `sweep --check` import none either; a resume imports
  the directory's factory only with --trust-factory (or the --config that names it) and not
  when its source changed; nothing is written through a link in --out;
- one writer: a second writer stops at once naming the holder's pid; a killed run's lock file
  blocks nothing;
- provenance: a changed description, model file, factory source or mm_drake version is named
  and refused unless --accept-changed; a weights file that is not its row's is refused; a new
  run clears what an earlier one left; a NaN in mu or an error is damage;
- resume means the same run: the directory's config and trial count unless the user states
  otherwise (--trials N extends), the config named when another is given, a missing directory
  refused, claims from any working directory.

Each case ends in exit 2 with one line naming the file (and nothing changed outside --out), or
in rows identical to an undisturbed run's (every column but wall_time)."""

import contextlib
import csv
import io
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from mm_drake import cli
from mm_drake.experiment.results import read_trials_csv

SHORT = ["--set", "simulation.trial_duration=0.05", "--set", "keep_logs=[1, 2, 3]"]
RUN = ["--config", "working", *SHORT]
REPO = pathlib.Path(__file__).parents[1]
# A factory that says it was imported (its top-level code runs once per process and file).
FACTORY = """import pathlib
pathlib.Path({marker!r}).write_text("imported")
from mm_drake.examples.integral import make_compensator as make
"""


def call(*argv) -> tuple:
    """(exit code, stderr, stdout) of `mm-drake ARGV` in process."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = cli.main([str(a) for a in argv])
    return code, err.getvalue(), out.getvalue()


def refused(result, *words) -> None:
    """Exit 2 with one line on stderr naming every word."""
    code, err, _ = result
    lines = err.strip().splitlines()
    assert code == cli.EXIT_BAD_INPUT and len(lines) == 1, (code, err)
    assert "Traceback" not in err and all(w in lines[0] for w in words), lines[0]


def rows(directory) -> list:
    with open(pathlib.Path(directory) / "trials.csv", newline="") as handle:
        return [{k: v for k, v in r.items() if k != "wall_time"} for r in csv.DictReader(handle)]


def run(out, *more):
    return call("run", *RUN, *more, "--out", out, "--no-figures", "--quiet")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A finished 3-trial run and an undisturbed 4-trial one of the same config."""
    root = tmp_path_factory.mktemp("trust")
    for trials in (3, 4):
        code, err, _ = run(root / f"t{trials}", "--trials", trials)
        assert code == 0, err
    return root / "t3", root / "t4"


@pytest.fixture
def three(runs, tmp_path):
    """A copy of the finished 3-trial run."""
    return shutil.copytree(runs[0], tmp_path / "three")


@pytest.fixture
def no_figure_files(monkeypatch):
    import mm_drake.report.figures

    monkeypatch.setattr(mm_drake.report.figures, "save_figure", lambda fig, *args: [])


# ---------------------------------------------------------------- security: data runs no code


def _factory(tmp_path, name="law.py"):
    """(a factory file that leaves `imported` when imported, that marker)."""
    marker = tmp_path / f"imported-{name}"
    path = tmp_path / name
    path.write_text(FACTORY.format(marker=str(marker)))
    return path, marker


def _sent(three, factory) -> pathlib.Path:
    """The 3-trial directory as someone could send it: its config.yaml names a factory."""
    path = three / "config.yaml"
    text = path.read_text()
    text = text.replace("  kind: none", "  kind: custom", 1)
    text = text.replace("factory: ''", f"factory: {factory}:make", 1)
    text = text.replace("  enabled: true", "  enabled: false", 1)
    path.write_text(text)
    return three


@pytest.mark.parametrize(
    "command",
    ["claims", "figures", "table", "resume", "resume-other-config", "resume-trust-elsewhere"],
)
def test_security_reading_a_results_directory_imports_no_factory(
    three, tmp_path, no_figure_files, command
):
    """Before: claims, figures and table claims imported the factory config.yaml names (and
    ran its top-level code); --resume imported it before refusing the other config."""
    factory, marker = _factory(tmp_path)
    d = _sent(three, factory)
    argv = {
        "claims": ["claims", d],
        "figures": ["figures", d, "--no-animation"],
        "table": ["table", "claims", d],
        "resume": ["run", "--resume", "--out", d, "--no-figures"],
        "resume-other-config": ["run", "--resume", *RUN, "--out", d, "--no-figures"],
        "resume-trust-elsewhere": ["run", "--resume", "--trials", "3", "--out", d],
    }[command]
    result = call(*argv)
    assert not marker.exists(), f"{command} imported the factory"
    if command == "resume":
        refused(result, "--trust-factory", f"{factory}:make")
    elif command == "resume-other-config":
        refused(result, "holds another config", "baseline.kind: 'custom' here")
    elif command == "resume-trust-elsewhere":
        refused(result, "--trust-factory")
    else:
        assert result[0] == 0, result[1]


def test_security_config_and_checks_import_no_factory_only_the_run_does(tmp_path):
    """`config`, `run --check` and `sweep --check` check the factory's spelling and file,
    importing nothing (before: all three imported it); a run imports it to build it."""
    factory, marker = _factory(tmp_path)
    mine = tmp_path / "mine.yaml"
    mine.write_text(
        "base: no-compensator\nbaseline: {kind: custom, factory: 'law.py:make', "
        "parameters: {gain: 10.0}}\n"
    )
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"trials: 1\nvariants:\n  - {{name: mine, config: {mine}}}\n")
    out = tmp_path / "out"
    for argv in (
        ["config", mine],
        ["run", "--config", mine, "--check", "--out", out],
        ["sweep", sweep, "--check", "--out", out],
    ):
        code, err, stdout = call(*argv)
        assert code == 0, err
        assert not marker.exists(), f"{argv[0]} imported the factory"
    assert "not imported" in call("run", "--config", mine, "--check", "--out", out)[2]
    assert not out.exists()
    gone = tmp_path / "gone.yaml"
    gone.write_text(mine.read_text().replace("law.py", "gone.py"))
    for argv in (["config", gone], ["run", "--config", gone, "--check", "--out", out]):
        refused(call(*argv), "baseline.factory", "no file", "gone.py")
    assert run(out, "--config", mine, "--trials", "1")[0] == 0
    assert marker.exists(), "the run builds the compensator: the one place a factory is imported"


def test_security_a_resume_imports_the_factory_only_when_trusted_and_unchanged(tmp_path):
    """--resume of a custom run: refused without --trust-factory; with it, the resumed run
    equals an undisturbed one; a factory source changed since is named and refused (unless
    --accept-changed). Before: --trust-factory did not exist, a plain --resume imported the
    factory and then refused the run as another config, and no digest of its source was kept."""
    factory, _ = _factory(tmp_path)
    mine = tmp_path / "mine.yaml"
    mine.write_text(
        f"base: no-compensator\nbaseline: {{kind: custom, factory: '{factory}:make', "
        "parameters: {gain: 10.0}}\n"
    )
    custom = ["--config", mine, *SHORT]
    for name, trials in (("whole", 3), ("cut", 2)):
        out = tmp_path / name
        assert (
            call("run", *custom, "--trials", trials, "--out", out, "--quiet", "--no-figures")[0]
            == 0
        )
    cut = tmp_path / "cut"
    plain = ["run", "--resume", "--trials", "3", "--out", cut, "--no-figures", "--quiet"]
    refused(call(*plain), "names the factory", "--trust-factory")
    assert call(*plain, "--trust-factory")[0] == 0
    assert rows(cut) == rows(tmp_path / "whole")
    factory.write_text(factory.read_text() + "# changed\n")
    extend = ["run", "--resume", "--trials", "4", "--out", cut, "--no-figures", "--quiet"]
    refused(call(*extend, "--trust-factory"), "factory's source", str(factory), "changed")
    refused(call("run", *custom, *extend[1:]), "factory's source", str(factory), "changed")
    assert call(*extend, "--trust-factory", "--accept-changed")[0] == 0
    assert len(read_trials_csv(cut / "trials.csv")) == 4


# ---------------------------------------------------------------- security: no link followed

LINKS = [  # (what, path in the directory, what the link points to, command)
    ("claims.md", "claims.md", "file", "resume"),
    ("a .partial", "weights/trial_0004.npy.partial", "file", "resume"),
    ("a top-level .partial", "config.yaml.partial", "file", "resume"),
    ("figures/", "figures", "folder", "figures"),
    ("a figure", "figures/fig05_desired_tip_path.png", "file", "figures"),
    ("figures/ on a run", "figures", "folder", "resume-figures"),
    ("trials.csv", "trials.csv", "copy", "resume"),
    ("config.yaml", "config.yaml", "copy", "resume"),
    ("logs/", "logs", "copy", "resume"),
    ("weights/", "weights", "copy", "resume"),
    ("run.lock", "run.lock", "file", "resume"),
    ("claims.md on a new run", "claims.md", "file", "new"),
]


@pytest.mark.parametrize("what, relative, kind, command", LINKS, ids=[c[0] for c in LINKS])
def test_security_nothing_is_written_through_a_link(three, tmp_path, what, relative, kind, command):
    """A link where a file or folder will be written: one line, exit 2, nothing written
    outside --out, nothing run. Before: claims.md, a .partial, figures/, trials.csv and logs/
    were written through."""
    outside = tmp_path / "outside"
    outside.mkdir()
    target = outside / "target"
    path = three / relative
    if kind == "file":
        target.write_bytes(b"theirs\n")
    elif kind == "folder":
        target.mkdir()
    else:
        shutil.move(path, target)
    if command == "new":  # a directory holding only the link
        shutil.rmtree(three)
        three.mkdir()
    elif path.exists() or path.is_symlink():
        shutil.rmtree(path) if path.is_dir() else path.unlink()
    path.parent.mkdir(exist_ok=True)
    path.symlink_to(target)
    before = {p: p.read_bytes() for p in [target, *target.rglob("*")] if p.is_file()}
    argv = {
        "resume": ["run", "--resume", "--trials", "4", *RUN, "--out", three, "--no-figures"],
        "resume-figures": ["run", "--resume", "--trials", "4", *RUN, "--out", three],
        "figures": ["figures", three, "--no-animation"],
        "new": ["run", *RUN, "--trials", "1", "--out", three],
    }[command]
    refused(call(*argv), "symbolic link", str(path))
    after = {p: p.read_bytes() for p in [target, *target.rglob("*")] if p.is_file()}
    assert after == before, "written through the link"
    if command != "new" and (three / "trials.csv").is_file():
        assert len(read_trials_csv(three / "trials.csv")) == 3, "a trial ran"


# ---------------------------------------------------------------- one writer


HOLD = (
    "import sys, time\n"
    "from mm_drake.core.out_dir import writer\n"
    "with writer(sys.argv[1]):\n"
    "    print('held', flush=True)\n"
    "    time.sleep(120)\n"
)


def _holder(directory):
    """A second process holding the directory's lock."""
    process = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(directory)], stdout=subprocess.PIPE, text=True
    )
    assert process.stdout.readline().strip() == "held"
    return process


def test_a_second_writer_stops_at_once_naming_the_holder(three, runs):
    """While a process holds the lock, `run --resume` and a new run into the directory stop at
    once with one line naming its pid, and nothing is written. Before: both wrote, rows twice
    and the two runs mixed."""
    holder = _holder(three)
    try:
        before = {p: p.read_bytes() for p in three.rglob("*") if p.is_file()}
        started = time.perf_counter()
        resume = ["run", "--resume", "--trials", "4", "--out", three, "--no-figures", "--quiet"]
        refused(call(*resume), "another mm-drake run", f"pid {holder.pid}")
        refused(call("run", *RUN, "--out", three), "another mm-drake run", f"pid {holder.pid}")
        assert time.perf_counter() - started < 5.0
        after = {p: p.read_bytes() for p in three.rglob("*") if p.is_file()}
        assert after == before
    finally:
        holder.kill()
        holder.wait()


def test_a_killed_writer_s_lock_blocks_nothing(three, runs):
    """The lock file of a killed writer (SIGKILL: no clean-up) is left, and a resume then runs
    as if it were not there: the rows of an undisturbed run."""
    holder = _holder(three)
    holder.send_signal(signal.SIGKILL)
    holder.wait()
    assert (three / "run.lock").read_text().strip() == str(holder.pid)
    code, err, _ = call("run", "--resume", "--trials", "4", "--out", three, "--no-figures")
    assert code == 0, err
    assert rows(three) == rows(runs[1])
    assert (three / "run.lock").read_text().strip() == str(os.getpid())


# ---------------------------------------------------------------- provenance


def test_provenance_records_every_input(three):
    """config.yaml's provenance section: the version, where the config came from, no
    description file for the paper's pair, no factory."""
    section = yaml.safe_load((three / "config.yaml").read_text())["provenance"]
    assert section["mm_drake"] and "working" in section["config"]
    assert section["description"] is None and section["models"] == {} and not section["factory"]


def test_provenance_a_changed_description_is_refused_and_the_copy_resumes(tmp_path, monkeypatch):
    """A description changed between a run and its resume: with the config that names it,
    refused naming the file; a plain --resume runs on the directory's copy and gives the rows
    of an undisturbed run; claims read the copy from any working directory, the original
    gone. Before: accepted (trials.csv then held trials of two plants); claims from another
    working directory failed to find a relative description."""
    team = tmp_path / "team.yaml"
    shutil.copy(REPO / "mm_drake/teams/paper-generic.yaml", team)
    planar = ["--config", "working", "--set", "system=team.yaml", *SHORT, "--no-figures"]
    monkeypatch.chdir(tmp_path)
    for name, trials in (("whole", 3), ("cut", 2)):
        code, err, _ = call("run", *planar, "--trials", trials, "--out", name)
        assert code == 0, err
    copy = tmp_path / "cut" / "description.yaml"
    assert copy.read_bytes() == team.read_bytes()
    team.write_text(team.read_text().replace("mass: 5.0", "mass: 6.0", 1))
    resume = ["--resume", "--trials", "3", "--out", "cut", "--no-figures"]
    refused(call("run", *planar, *resume), "description", str(team), "changed since")
    assert call("run", *resume)[0] == 0
    assert rows(tmp_path / "cut") == rows(tmp_path / "whole")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    team.unlink()
    code, err, out = call("claims", tmp_path / "cut")
    assert code == 0 and "3 trials" in out, err
    copy.write_text(copy.read_text() + "# edited\n")
    refused(call("claims", tmp_path / "cut"), str(copy), "changed since the run")
    assert call("claims", tmp_path / "cut", "--accept-changed")[0] == 0


@pytest.mark.slow
def test_provenance_a_changed_model_file_is_refused(tmp_path):
    """A spatial run's URDF changed since: resume and claims name the file and refuse;
    --accept-changed reads it. Before: accepted without a word."""
    shutil.copytree(REPO / "mm_drake/teams", tmp_path / "teams")
    shutil.copytree(REPO / "mm_drake/models", tmp_path / "models")
    spatial = ["--config", "spatial-pair", "--set", f"system={tmp_path}/teams/spatial-pair.yaml"]
    spatial += ["--set", "simulation.trial_duration=0.02", "--quiet", "--no-figures"]
    out = tmp_path / "sp"
    assert call("run", *spatial, "--trials", "1", "--out", out)[0] == 0
    urdf = tmp_path / "models/arm6.urdf"
    section = yaml.safe_load((out / "config.yaml").read_text())["provenance"]
    assert list(section["models"]) == [str(urdf)]
    urdf.write_text(urdf.read_text() + "<!-- edited -->\n")
    refused(call("claims", out), "model file", str(urdf), "changed since")
    refused(call("run", *spatial, "--resume", "--trials", "2", "--out", out), str(urdf))
    refused(call("run", "--resume", "--trials", "2", "--out", out, "--quiet"), str(urdf))
    assert call("claims", out, "--accept-changed")[0] == 0


def test_provenance_another_version_is_named_on_resume_not_on_read(three):
    path = three / "config.yaml"
    path.write_text(path.read_text().replace("mm_drake: ", "mm_drake: 0.0.1-", 1))
    resume = ["run", "--resume", "--trials", "4", "--out", three, "--no-figures", "--quiet"]
    refused(call(*resume), "mm_drake", "the run was made by 0.0.1-")
    assert call("claims", three)[0] == 0
    assert call(*resume, "--accept-changed")[0] == 0


def test_provenance_a_weights_file_not_its_row_s_is_refused(three):
    """weights/trial_0003.npy replaced by trial 2's: its norm is not row 3's weight_norm.
    Before: accepted, trial 4 learned on from trial 2's weights."""
    shutil.copy(three / "weights/trial_0002.npy", three / "weights/trial_0003.npy")
    before = (three / "trials.csv").read_bytes()
    refused(
        call("run", "--resume", "--trials", "4", "--out", three, "--quiet"),
        "weights/trial_0003.npy",
        "weight_norm",
    )
    assert (three / "trials.csv").read_bytes() == before


def test_provenance_a_new_run_clears_what_an_earlier_run_left(three, runs, tmp_path):
    """trials.csv cut to its header, the logs and weights of 3 trials left: a new run clears
    them and says so; its claims are those of a run into an empty directory. Before: the old
    logs stayed and the claims used trials this run never ran."""
    (three / "trials.csv").write_text((three / "trials.csv").read_text().splitlines()[0] + "\r\n")
    (three / "stranger.txt").write_text("not mm-drake's\n")
    code, err, out = call("run", *RUN, "--trials", "1", "--out", three, "--no-figures")
    assert code == 0, err
    assert "clearing" in out.splitlines()[1] and "3 in logs/" in out.splitlines()[1]
    assert sorted(p.name for p in (three / "logs").iterdir()) == ["trial_0001.npz"]
    assert sorted(p.name for p in (three / "weights").iterdir()) == ["trial_0001.npy"]
    assert (three / "stranger.txt").exists()
    fresh = tmp_path / "fresh"
    assert run(fresh, "--trials", "1")[0] == 0
    claims = call("claims", three)[2].splitlines()[1:]  # the first names it and its wall time
    assert claims == call("claims", fresh)[2].splitlines()[1:]


@pytest.mark.parametrize("column", [1, 2, 4])  # mu, position_error, position_error_q21
def test_provenance_a_nan_in_a_middle_row_is_damage(runs, tmp_path, column):
    """Before: a NaN mu in row 2 of 4 passed, and Theorem 2 then 'holds'."""
    d = shutil.copytree(runs[1], tmp_path / "nan")
    lines = (d / "trials.csv").read_text().splitlines(True)
    values = lines[2].split(",")
    values[column] = "nan"
    lines[2] = ",".join(values)
    (d / "trials.csv").write_text("".join(lines))
    for argv in (["claims", d], ["table", "claims", d], ["figures", d, "--no-animation"]):
        refused(call(*argv), "trials.csv line 3 is damaged", "finite")


# ---------------------------------------------------------------- resume means the same run


def test_resume_takes_the_config_and_trial_count_from_the_directory(three, runs):
    """A plain --resume of a finished 3-trial run runs nothing and says so (before: 247 more
    trials of the default config's 250... after refusing it as another config); --trials 4
    extends it, said on the first line, to the rows of an undisturbed 4-trial run."""
    before = (three / "trials.csv").read_bytes()
    code, err, out = call("run", "--resume", "--out", three, "--no-figures")
    assert code == 0, err
    first = out.splitlines()[0]
    assert "the config it holds (working" in first and "3 of 3 trials finished" in first
    assert "nothing left to run" in first and "--trials N extends it" in first
    assert (three / "trials.csv").read_bytes() == before
    code, err, out = call("run", "--resume", "--trials", "4", "--out", three, "--no-figures")
    assert code == 0, err
    assert "--trials 4 extends it; trial 4 to run" in out.splitlines()[0]
    assert rows(three) == rows(runs[1])
    refused(call("run", "--resume", "--trials", "2", "--out", three), "--trials 2", "4 finished")


def test_resume_after_an_interrupt_carries_on_to_the_run_s_own_count(runs, tmp_path, monkeypatch):
    """`run --trials 4` interrupted after trial 2, then `run --out R --resume` as the message
    says: trials 3 and 4, the rows of an undisturbed run. Before: on toward 250 trials."""
    from mm_drake.studies.run import TrialRunner

    real = TrialRunner.run_trial

    def interrupted(self, trial):
        if trial == 3:
            raise KeyboardInterrupt
        return real(self, trial)

    monkeypatch.setattr(TrialRunner, "run_trial", interrupted)
    out = tmp_path / "r"
    code, err, _ = run(out, "--trials", "4")
    assert code == cli.EXIT_INTERRUPTED and "--resume" in err
    monkeypatch.undo()
    code, err, stdout = call("run", "--out", out, "--resume", "--no-figures")
    assert code == 0, err
    assert "2 of 4 trials finished; trials 3 to 4 to run" in stdout.splitlines()[0]
    assert rows(out) == rows(runs[1])


def test_resume_with_another_config_names_the_one_it_holds(tmp_path):
    """Made with --config my/mine.yaml: a plain --resume continues it; --config working is
    refused naming mine.yaml and the first field that differs. Before: a plain --resume was
    refused, 'holds another config' naming neither."""
    (tmp_path / "my").mkdir()
    mine = tmp_path / "my" / "mine.yaml"
    mine.write_text("base: working\nnetwork: {learning_rate: 1.0e-4}\n")
    out = tmp_path / "r"
    first = call("run", "--config", mine, *SHORT, "--trials", 2, "--out", out, "--no-figures")
    assert first[0] == 0, first[1]
    refused(
        call("run", "--resume", *RUN, "--trials", "3", "--out", out),
        "holds another config",
        str(mine),
        "network.learning_rate: 0.0001 here, 0.008 given",
    )
    assert call("run", "--resume", "--trials", "3", "--out", out, "--no-figures")[0] == 0
    assert len(read_trials_csv(out / "trials.csv")) == 3


def test_resume_refuses_a_missing_directory_unless_a_config_is_stated(tmp_path):
    """A plain --resume of a missing or empty directory is refused (before: a fresh 250-trial
    run of the default config started there, without a word); with a config stated it starts
    that run (a run-or-continue, as scripts/main.sh does), and says so on its first line."""
    refused(call("run", "--resume", "--out", tmp_path / "none"), "no such directory")
    assert not (tmp_path / "none").exists()
    (tmp_path / "empty").mkdir()
    refused(call("run", "--resume", "--out", tmp_path / "empty"), "holds no run")
    code, err, out = call(
        "run", "--resume", *RUN, "--trials", 1, "--out", tmp_path / "none", "--no-figures"
    )
    assert code == 0, err
    assert "no run there yet, it starts at trial 1" in out.splitlines()[0]


def test_the_weights_check_sees_a_small_change(three):
    """The check compares with the norm the row wrote, bit for bit: the largest weight of the
    file changed by 1e-9 of itself is refused (the undisturbed resumes above pass it)."""
    path = three / "weights/trial_0003.npy"
    theta = np.load(path)
    theta[np.argmax(np.abs(theta))] *= 1 + 1e-9
    np.save(path, theta)
    refused(call("run", "--resume", "--trials", "4", "--out", three, "--quiet"), "weight_norm")
