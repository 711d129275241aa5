"""`mm-drake sweep --scheduler` on a real cluster, and what a killed worker leaves behind.

A `dask scheduler` and two `dask worker`s (one thread each, each under its nanny: the way
`dask worker` runs by default) listen on 127.0.0.1. The worker process that runs a task with
some but not all of its trials on disk is killed with SIGKILL (what the kernel's OOM killer or a
crash in native code does; its nanny starts a fresh one). Every task must finish, the killed
task must continue from its rows on disk, and the tables must equal an undisturbed local run's
in every column but the wall times. Then: a trials.csv whose last write was cut short is
repaired on resume (that trial runs again), and other damage is one line.
"""

import contextlib
import csv
import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from mm_drake import cli
from mm_drake.experiment.results import CSV_COLUMNS
from mm_drake.experiment.sweep import Task, run_sweep, run_task

BIN = pathlib.Path(sys.executable).parent
TRIALS = 5
SWEEP = (
    f"trials: {TRIALS}\n"
    "variants:\n"
    "  - {name: nn, config: working, set: ['simulation.trial_duration=1.5']}\n"
    "grid:\n"
    "  network.seed: [0, 1, 2, 3]\n"
)
TASKS = [f"nn__seed={seed}" for seed in range(4)]


def table(path) -> list[dict]:
    """A CSV table without its wall times (the only columns that differ from run to run)."""
    with open(path, newline="") as handle:
        return [
            {k: v for k, v in row.items() if k != "wall_time"} for row in csv.DictReader(handle)
        ]


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "sweep.yaml"
    path.write_text(SWEEP)
    return path


@pytest.fixture(scope="module")
def undisturbed(sweep_file, tmp_path_factory):
    """The same sweep on a local cluster of two workers, nothing killed."""
    out = tmp_path_factory.mktemp("undisturbed")
    run_sweep(sweep_file, out, workers=2, progress=None)
    return out


def _stop(process: subprocess.Popen) -> None:
    process.terminate()
    try:
        process.wait(timeout=30)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


@contextlib.contextmanager
def cluster(root: pathlib.Path, scheduler_env=None):
    """A `dask scheduler` and two `dask worker`s on 127.0.0.1, on free ports; yields the
    scheduler's address and a client. Logs in root/logs."""
    from distributed import Client

    logs = root / "logs"
    logs.mkdir(parents=True)
    scheduler_file = root / "scheduler.json"

    def start(name, *args, env=None):
        return subprocess.Popen(
            [str(BIN / "dask"), *args],
            cwd=root,
            env=env,
            stdout=(logs / f"{name}.log").open("w"),
            stderr=subprocess.STDOUT,
        )

    scheduler = start(
        "scheduler",
        "scheduler",
        "--host",
        "127.0.0.1",
        "--port",
        "0",
        "--no-dashboard",
        "--scheduler-file",
        str(scheduler_file),
        env={**os.environ, **(scheduler_env or {})},
    )
    workers, client = [], None
    try:
        deadline = time.monotonic() + 60
        while True:
            assert scheduler.poll() is None and time.monotonic() < deadline, (
                logs / "scheduler.log"
            ).read_text()
            try:
                address = json.loads(scheduler_file.read_text())["address"]
                break
            except (OSError, ValueError, KeyError):  # not yet written, or half written
                time.sleep(0.05)
        workers = [
            start(
                f"worker{i}",
                "worker",
                address,
                "--nthreads",
                "1",
                "--nanny",
                "--no-dashboard",
                "--host",
                "127.0.0.1",
                "--name",
                f"w{i}",
            )
            for i in range(2)
        ]
        client = Client(address, timeout=60)
        client.wait_for_workers(2, timeout=60)
        yield address, client
    finally:
        if client is not None:
            client.close()
        for worker in workers:  # the workers first: a worker without its scheduler waits
            worker.terminate()
        for worker in workers:
            _stop(worker)
        _stop(scheduler)


def kill_a_worker_mid_task(client, out: pathlib.Path, deadline: float):
    """SIGKILLs the worker process that runs a task with 1 to TRIALS - 2 trials on disk (so it
    cannot finish before the signal lands); returns the task's name, the process id, the
    task's trials.csv at the moment of the kill and once the scheduler has seen the worker
    die."""
    pids = client.run(os.getpid)  # the worker processes (the nannies' children)
    while time.monotonic() < deadline:
        for address, keys in client.call_stack().items():  # the tasks running now
            for key in keys:
                csv_path = out / "tasks" / key.removeprefix("task-") / "trials.csv"
                text = csv_path.read_text() if csv_path.exists() else ""
                if 1 <= len(text.splitlines()) - 1 <= TRIALS - 2:
                    os.kill(pids[address], signal.SIGKILL)
                    while address in client.scheduler_info()["workers"]:
                        assert time.monotonic() < deadline, "the scheduler missed the death"
                        time.sleep(0.02)
                    return (key.removeprefix("task-"), pids[address], text, csv_path.read_text())
        time.sleep(0.01)
    raise AssertionError("no task was caught with some but not all of its trials done")


def sweep_command(sweep_file, out, address) -> subprocess.Popen:
    return subprocess.Popen(
        [
            str(BIN / "mm-drake"),
            "sweep",
            str(sweep_file),
            "--out",
            str(out),
            "--scheduler",
            address,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


@pytest.mark.slow
def test_a_worker_killed_mid_task_changes_nothing_in_the_tables(sweep_file, undisturbed, tmp_path):
    out = tmp_path / "out"
    with cluster(tmp_path) as (address, client):
        sweep = sweep_command(sweep_file, out, address)
        try:
            killed, killed_pid, at_kill, at_death = kill_a_worker_mid_task(
                client, out, time.monotonic() + 120
            )
            stdout, stderr = sweep.communicate(timeout=240)
        finally:
            if sweep.poll() is None:
                sweep.kill()
        client.wait_for_workers(2, timeout=60)  # the nanny started a fresh worker process
        assert killed_pid not in client.run(os.getpid).values()
    assert sweep.returncode == 0, stderr
    for name in TASKS:
        assert f"sweep: {name}: done, {TRIALS} trials" in stdout, stdout
    rows_at_death = len(at_death.splitlines()) - 1
    assert 1 <= rows_at_death < TRIALS, "the kill must land mid-task"
    final = (out / "tasks" / killed / "trials.csv").read_text()
    # resumed, not begun again: the rows from before the kill are there byte for byte (wall
    # times included), and the rerun wrote the rest
    assert final.startswith(at_kill) and final.startswith(at_death)
    assert len(final.splitlines()) - 1 == TRIALS
    assert table(out / "summary.csv") == table(undisturbed / "summary.csv")
    assert table(out / "sweep.csv") == table(undisturbed / "sweep.csv")


@pytest.mark.slow
def test_a_task_the_scheduler_gives_up_on_is_failed_in_the_tables_and_resumed_next_time(
    sweep_file, undisturbed, tmp_path
):
    out = tmp_path / "out"
    # allowed-failures 0: one worker death is enough for the scheduler to give up a task
    with cluster(tmp_path, {"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"}) as (
        address,
        client,
    ):
        sweep = sweep_command(sweep_file, out, address)
        try:
            killed, _, _, at_death = kill_a_worker_mid_task(client, out, time.monotonic() + 120)
            stdout, stderr = sweep.communicate(timeout=240)
        finally:
            if sweep.poll() is None:
                sweep.kill()
        assert sweep.returncode == 0, stderr
        summary = {row["task"]: row for row in table(out / "summary.csv")}
        assert set(summary) == set(TASKS)
        assert (
            summary[killed]["status"]
            == "failed: 1 worker died while running it (allowed-failures 0)"
        ), summary[killed]
        assert int(summary[killed]["trials"]) == len(at_death.splitlines()) - 1
        assert "run the same sweep again to resume them" in stdout
        assert any(row["status"] == "done" for row in summary.values())
        # the same command again, on the same cluster: only what is missing runs
        again = sweep_command(sweep_file, out, address)
        stdout, stderr = again.communicate(timeout=240)
    assert again.returncode == 0, stderr
    assert (out / "tasks" / killed / "trials.csv").read_text().startswith(at_death)
    assert table(out / "summary.csv") == table(undisturbed / "summary.csv")
    assert table(out / "sweep.csv") == table(undisturbed / "sweep.csv")


# ---------------------------------------------------------------- a damaged results directory

SHORT = ("simulation.trial_duration=0.5",)


def short_task(trials: int) -> Task:
    return Task("t", "t", "", "working", (f"trials={trials}", *SHORT), ())


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Three trials on disk, and four trials straight through."""
    root = tmp_path_factory.mktemp("runs")
    run_task(short_task(3), root / "three")
    straight = run_task(short_task(4), root / "four")
    return root / "three", straight["rows"], root / "four" / "tasks" / "t"


def without_last_column(data: bytes) -> bytes:
    assert CSV_COLUMNS[-1] == "wall_time"
    return re.sub(rb",[^,\r\n]*\r\n", b"\r\n", data)


def without_wall_time(rows):
    return [{k: v for k, v in row.items() if k != "wall_time"} for row in rows]


# how much of trials.csv's end a cut-short write loses: the line break only (the row's text is
# whole), the CR LF, half the last row, the last row and half the one before, all but half the
# header
CUTS = {
    "lf": 1,
    "crlf": 2,
    "half_a_row": "half",
    "a_row_and_a_half": "row+half",
    "into_the_header": "header",
}


@pytest.mark.parametrize("cut", CUTS)
def test_resume_reruns_a_trial_whose_row_was_cut_short(runs, tmp_path, cut):
    three, straight_rows, four = runs
    shutil.copytree(three, tmp_path / "o")
    path = tmp_path / "o" / "tasks" / "t" / "trials.csv"
    data = path.read_bytes()
    lines = data.splitlines(keepends=True)
    lose = {
        "half": len(lines[-1]) // 2,
        "row+half": len(lines[-1]) + len(lines[-2]) // 2,
        "header": len(data) - len(lines[0]) // 2,
    }.get(CUTS[cut], CUTS[cut])
    path.write_bytes(data[:-lose])
    result = run_task(short_task(4), tmp_path / "o")
    assert without_wall_time(result["rows"]) == without_wall_time(straight_rows)
    np.testing.assert_array_equal(
        np.load(path.parent / "weights" / "trial_0004.npy"),
        np.load(four / "weights" / "trial_0004.npy"),
    )
    # the file as the writer writes it, byte for byte but for the wall times (CR LF endings)
    assert without_last_column(path.read_bytes()) == without_last_column(
        (four / "trials.csv").read_bytes()
    )


def swap_rows_1_and_2(data: bytes) -> bytes:
    lines = data.splitlines(keepends=True)
    return b"".join([lines[0], lines[2], lines[1], *lines[3:]])


DAMAGE = {  # how the file is damaged, and the line the message must name
    "a line of text": (lambda data: data + b"garbage\r\n", 5),
    "a short row": (lambda data: data + b"4,1.0,2.0\r\n", 5),
    "zeros": (lambda data: data + b"\x00" * 40 + b"\r\n", 5),
    "rows out of order": (swap_rows_1_and_2, 2),
    "another header": (lambda data: b"T" + data[1:], 1),
}


@pytest.mark.parametrize("damage", DAMAGE)
def test_resume_into_other_damage_is_one_line(runs, tmp_path, capsys, damage):
    edit, line = DAMAGE[damage]
    three, _, _ = runs
    out = tmp_path / "o"
    shutil.copytree(three / "tasks" / "t", out)
    path = out / "trials.csv"
    path.write_bytes(edit(path.read_bytes()))
    before = path.read_bytes()
    code = cli.main(
        [
            "run",
            "--config",
            "working",
            "--set",
            SHORT[0],
            "--trials",
            "5",
            "--out",
            str(out),
            "--resume",
            "--no-figures",
            "--quiet",
        ]
    )
    assert code == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"trials.csv line {line} is damaged" in err, err
    assert path.read_bytes() == before  # nothing repaired that cannot be proven
