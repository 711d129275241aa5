"""The trust cases of issue 25 (points 1-4, 7), each run through the real `mm-drake` command in
a scratch folder, with what happened printed one line per case: the exit code, the first line
of stderr (or of stdout) and what was done that must not be (a factory imported, a file
written through a link, trials mixed). Run it on any version of mm_drake to compare:

    .venv/bin/python scripts/trust_cases.py          # or only some: trust_cases.py 2 3

It takes a few minutes (about 40 short runs of the command)."""

from __future__ import annotations

import contextlib
import csv
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import tempfile
import time

PYTHON = sys.executable
SECTIONS = sys.argv[1:] or ["1", "2", "3", "4", "7"]  # e.g. `trust_cases.py 4 7`
SHORT = ["--set", "simulation.trial_duration=0.05", "--set", "keep_logs=[1,2,3]"]
EVIL = """import pathlib
pathlib.Path({marker!r}).write_text("imported")
from mm_drake.examples.integral import make_compensator as _make
def make(config):
    return _make(config)
"""


def mm(*argv, cwd=None, timeout=120, first_line_only=False):
    """(exit code, the first line of stderr, else of stdout); with first_line_only the
    command is stopped after its first line of output (exit 'stopped')."""
    command = [PYTHON, "-m", "mm_drake.cli", *map(str, argv)]
    if first_line_only:
        process = subprocess.Popen(
            command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        line = process.stdout.readline().strip()
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(timeout=30)  # a command that ends by itself ends
        if process.poll() is None:
            process.send_signal(signal.SIGKILL)
            process.wait()
            return "stopped", line
        return process.returncode, (process.stderr.read().strip().splitlines() or [line])[0]
    done = subprocess.run(
        command, cwd=cwd, capture_output=True, text=True, timeout=max(timeout, 600)
    )
    lines = done.stderr.strip().splitlines() or done.stdout.strip().splitlines() or [""]
    return done.returncode, lines[-1] if done.stderr.strip() else lines[0]


def trials_of(directory) -> list:
    with open(pathlib.Path(directory) / "trials.csv", newline="") as handle:
        return [int(row["trial"]) for row in csv.DictReader(handle)]


def say(case, outcome, *notes):
    code, line = outcome
    text = f"{case:52s} exit {code}: {line[:150]}" + (
        f" ... {line[-90:]}" if len(line) > 150 else ""
    )
    print(text + "".join(f" [{n}]" for n in notes if n), flush=True)


def main() -> None:
    scratch = pathlib.Path(tempfile.mkdtemp(prefix="trust-"))
    os.chdir(scratch)
    base = scratch / "base"
    code = mm("run", "--trials", "3", *SHORT, "--out", base, "--no-figures", "--quiet")
    assert code[0] == 0, code
    team = scratch / "team.yaml"
    shutil.copy(pathlib.Path(__file__).parents[1] / "mm_drake/teams/paper-generic.yaml", team)

    # 1. data never runs code
    if "1" in SECTIONS:
        marker = scratch / "imported"
        evil = scratch / "evil.py"
        evil.write_text(EVIL.format(marker=str(marker)))
        factory = f"{evil}:make"
        sent = scratch / "sent"
        shutil.copytree(base, sent)
        text = (sent / "config.yaml").read_text()
        text = text.replace("kind: none", "kind: custom", 1).replace(
            "factory: ''", f"factory: {factory}"
        )
        text = text.replace("  enabled: true", "  enabled: false", 1)
        (sent / "config.yaml").write_text(text)

        def imported():
            if marker.exists():
                marker.unlink()
                return "FACTORY IMPORTED"
            return "not imported"

        for name, argv in [
            ("1 claims DIR (factory in its config.yaml)", ["claims", sent]),
            ("1 figures DIR", ["figures", sent, "--no-animation"]),
            ("1 table claims DIR", ["table", "claims", sent]),
            ("1 run --resume --out DIR", ["run", "--resume", "--out", sent, "--no-figures"]),
        ]:
            say(name, mm(*argv), imported())
        custom = scratch / "custom.yaml"
        custom.write_text(
            "base: working\nnetwork: {enabled: false}\nbaseline: {kind: custom, factory: "
            "'evil.py:make', parameters: {gain: 1.0}}\n"
        )
        say("1 config FILE (names a factory)", mm("config", custom), imported())
        say("1 run --check", mm("run", "--config", custom, "--check", "--out", "o"), imported())
        sweep = scratch / "sweep.yaml"
        sweep.write_text(f"trials: 1\nvariants:\n  - {{name: mine, config: {custom}}}\n")
        say("1 sweep --check", mm("sweep", sweep, "--check", "--out", "s"), imported())
        run = ["run", "--config", custom, "--trials", "2", *SHORT, "--no-figures", "--quiet"]
        say("1 run (fresh, --config names it)", mm(*run, "--out", "c1"), imported())
        say(
            "1 run --resume --trials 3 (the same --config)",
            mm(
                *run[:3],
                "--trials",
                "3",
                *SHORT,
                "--no-figures",
                "--quiet",
                "--out",
                "c1",
                "--resume",
            ),
            imported(),
        )
        say(
            "1 run --resume --trials 4 (no --config)",
            mm("run", "--resume", "--trials", "4", "--out", "c1", "--no-figures", "--quiet"),
            imported(),
        )
        say(
            "1 ... with --trust-factory",
            mm(
                "run",
                "--resume",
                "--trials",
                "4",
                "--out",
                "c1",
                "--no-figures",
                "--quiet",
                "--trust-factory",
            ),
            imported(),
        )
        evil.write_text(evil.read_text() + "# changed\n")
        say(
            "4 factory source changed, --resume --trust-factory",
            mm(
                "run",
                "--resume",
                "--trials",
                "5",
                "--out",
                "c1",
                "--no-figures",
                "--quiet",
                "--trust-factory",
            ),
            imported(),
        )

    # 2. no links followed
    if "2" in SECTIONS:
        outside = scratch / "outside"
        outside.mkdir()
        for name, relative, setup, argv in [
            (
                "2 claims.md a link, --resume",
                "claims.md",
                "file",
                ["run", "--resume", "--trials", "4"],
            ),
            (
                "2 a .partial a link, --resume",
                "weights/trial_0004.npy.partial",
                "file",
                ["run", "--resume", "--trials", "4"],
            ),
            ("2 figures/ a link, figures DIR", "figures", "dir", ["figures"]),
            (
                "2 trials.csv a link, --resume",
                "trials.csv",
                "copy",
                ["run", "--resume", "--trials", "4"],
            ),
            ("2 logs/ a link, --resume", "logs", "dirs", ["run", "--resume", "--trials", "4"]),
        ]:
            d = scratch / f"link-{relative.replace('/', '-')}"
            shutil.copytree(base, d)
            target = outside / d.name
            if setup == "file":
                target.write_text("theirs\n")
            elif setup == "copy":
                shutil.copy(d / relative, target)
            elif setup == "dirs":
                shutil.copytree(d / relative, target)
            else:
                target.mkdir()
            (d / relative).unlink(missing_ok=True) if setup != "dirs" else shutil.rmtree(
                d / relative
            )
            (d / relative).symlink_to(target)
            before = (
                sorted(p.name for p in target.iterdir()) if target.is_dir() else target.read_bytes()
            )
            if argv == ["figures"]:
                outcome = mm("figures", d, "--no-animation")
            else:
                outcome = mm(*argv, *SHORT, "--out", d, "--no-figures", "--quiet")
            after = (
                sorted(p.name for p in target.iterdir()) if target.is_dir() else target.read_bytes()
            )
            say(
                name,
                outcome,
                "WRITTEN THROUGH THE LINK" if after != before else "outside untouched",
            )

    # 3. one writer
    if "3" in SECTIONS:
        two = scratch / "two"
        first = subprocess.Popen(
            [
                PYTHON,
                "-m",
                "mm_drake.cli",
                "run",
                "--trials",
                "400",
                *SHORT,
                "--out",
                two,
                "--no-figures",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        while not first.stdout.readline().startswith("trial ") or not (two / "trials.csv").exists():
            pass
        started = time.perf_counter()
        second = subprocess.Popen(
            [
                PYTHON,
                "-m",
                "mm_drake.cli",
                "run",
                "--resume",
                "--trials",
                "400",
                *SHORT,
                "--out",
                two,
                "--no-figures",
                "--quiet",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            _, err = second.communicate(timeout=30)
            outcome = (second.returncode, (err.strip().splitlines() or [""])[-1])
            note = f"stopped after {time.perf_counter() - started:.0f} s"
        except subprocess.TimeoutExpired:
            second.kill()
            second.wait()
            outcome, note = ("still running", "after 30 s: BOTH WRITING"), ""
        say("3 a second writer (--resume into a running run)", outcome, note)
        first.send_signal(signal.SIGKILL)
        first.wait()
        done = trials_of(two)
        say(
            "3 resume after the writer was killed (stale lock)",
            mm(
                "run",
                "--resume",
                "--trials",
                str(done[-1] + 1),
                *SHORT,
                "--out",
                two,
                "--no-figures",
                "--quiet",
            ),
            f"trials {done[-1]} -> {trials_of(two)[-1]}",
            "ROWS TWICE" if len(set(trials_of(two))) != len(trials_of(two)) else "",
        )

    # 4. provenance
    if "4" in SECTIONS:
        mm(
            "run",
            "--config",
            "working",
            "--set",
            f"system={team}",
            "--trials",
            "2",
            *SHORT,
            "--out",
            "desc",
            "--no-figures",
            "--quiet",
        )
        team.write_text(team.read_text().replace("mass: 5.0", "mass: 6.0", 1))
        DESC = ["run", "--config", "working", "--set", f"system={team}", *SHORT]
        say(
            "4 description changed, --resume",
            mm(*DESC, "--resume", "--trials", "3", "--out", "desc", "--no-figures", "--quiet"),
            f"trials {trials_of('desc')}",
        )
        say(
            "4 ... and a plain --resume (new: the copy kept in the directory)",
            mm("run", "--resume", "--trials", "3", "--out", "desc", "--no-figures", "--quiet"),
            f"trials {trials_of('desc')}",
        )
        d = scratch / "weights"
        shutil.copytree(base, d)
        shutil.copy(d / "weights/trial_0002.npy", d / "weights/trial_0003.npy")
        say(
            "4 weights replaced by another trial's, --resume",
            mm("run", "--resume", "--trials", "4", *SHORT, "--out", d, "--no-figures", "--quiet"),
            f"trials {trials_of(d)}",
        )
        d = scratch / "leftovers"
        shutil.copytree(base, d)
        (d / "trials.csv").write_text((d / "trials.csv").read_text().splitlines()[0] + "\r\n")
        say(
            "4 fresh run into header-only trials.csv + old logs",
            mm("run", "--trials", "1", *SHORT, "--out", d, "--no-figures", "--quiet"),
            "OLD LOGS KEPT" if (d / "logs/trial_0003.npz").exists() else "old logs gone",
        )
        d = scratch / "nan"
        shutil.copytree(base, d)
        mm("run", "--resume", "--trials", "5", *SHORT, "--out", d, "--no-figures", "--quiet")
        lines = (d / "trials.csv").read_text().splitlines(True)
        values = lines[2].split(",")
        values[1] = "nan"
        lines[2] = ",".join(values)
        (d / "trials.csv").write_text("".join(lines))
        code, _ = mm("claims", d)
        claims = subprocess.run(
            [PYTHON, "-m", "mm_drake.cli", "claims", d], capture_output=True, text=True
        )
        theorem = next((line for line in claims.stdout.splitlines() if "Theorem 2" in line), "")
        say("4 NaN in a middle row of trials.csv, claims", (code, claims.stderr.strip() or theorem))
        spatial = scratch / "spatial"
        shutil.copytree(pathlib.Path(__file__).parents[1] / "mm_drake/teams", spatial / "teams")
        shutil.copytree(pathlib.Path(__file__).parents[1] / "mm_drake/models", spatial / "models")
        mm(
            "run",
            "--config",
            "spatial-pair",
            "--set",
            f"system={spatial}/teams/spatial-pair.yaml",
            "--trials",
            "1",
            "--set",
            "simulation.trial_duration=0.02",
            "--out",
            "sp",
            "--no-figures",
            "--quiet",
            timeout=600,
        )
        urdf = spatial / "models/arm6.urdf"
        urdf.write_text(urdf.read_text().replace("<mass value=", '<mass value="2" old=', 1))
        say(
            "4 model file (URDF) changed, --resume",
            mm(
                "run",
                "--config",
                "spatial-pair",
                "--set",
                f"system={spatial}/teams/spatial-pair.yaml",
                "--set",
                "simulation.trial_duration=0.02",
                "--resume",
                "--trials",
                "2",
                "--out",
                "sp",
                "--no-figures",
                "--quiet",
                timeout=600,
            ),
            f"trials {trials_of('sp')}",
        )
        say(
            "4 ... claims",
            mm("claims", "sp"),
        )

    # 7. resume means the same run
    if "7" in SECTIONS:
        say(
            "7 finished 3-trial run, plain --resume",
            mm(
                "run",
                "--resume",
                "--out",
                shutil.copytree(base, scratch / "r1"),
                first_line_only=True,
            ),
        )
        mine = scratch / "my"
        mine.mkdir()
        (mine / "mine.yaml").write_text("base: working\nnetwork: {learning_rate: 1.0e-4}\n")
        mm(
            "run",
            "--config",
            mine / "mine.yaml",
            "--trials",
            "2",
            *SHORT,
            "--out",
            "r2",
            "--no-figures",
            "--quiet",
        )
        say(
            "7 run made with --config my/mine.yaml, plain --resume",
            mm("run", "--resume", "--trials", "3", "--out", "r2", "--no-figures", "--quiet"),
        )
        say(
            "7 --resume on a missing directory",
            mm("run", "--resume", "--out", scratch / "missing", first_line_only=True),
        )
        away = scratch / "away"
        away.mkdir()
        shutil.copy(team, away / "team.yaml")
        mm(
            "run",
            "--set",
            "system=team.yaml",
            "--trials",
            "2",
            *SHORT,
            "--out",
            "r3",
            "--no-figures",
            "--quiet",
            cwd=away,
        )
        say("7 claims from another working directory", mm("claims", away / "r3", cwd="/"))
        say(
            "7 figures from another working directory",
            mm("figures", away / "r3", "--no-animation", cwd="/"),
        )
    shutil.rmtree(scratch)


if __name__ == "__main__":
    main()
