"""`mm-drake sweep` against what a network and a careless sweep file can do (issue 25, point 6):
each case is one line and its own exit code, within a bound in time, and nothing runs before
the input is checked. Servers listen on 127.0.0.1 only."""

import contextlib
import csv
import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

from mm_drake import cli
from mm_drake.core.checks import YAML_NODES, ConfigError, read_yaml
from mm_drake.core.exits import (
    EXIT_BAD_INPUT,
    EXIT_CLUSTER_FAILED,
    EXIT_NOT_DASK,
    EXIT_SCHEDULER_UNREACHABLE,
    EXIT_WORKERS_LOST,
)
from mm_drake.experiment.cluster import check_address

BIN = pathlib.Path(sys.executable).parent
ONE = "trials: 1\nvariants:\n  - {name: none, config: no-compensator}\n"


@contextlib.contextmanager
def bounded(seconds: float):
    """Fails the test (instead of hanging it) when the block runs past `seconds`."""

    def stop(signum, frame):
        raise AssertionError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def sweep(tmp_path, capsys, *options, spec=ONE):
    path = tmp_path / "sweep.yaml"
    path.write_text(spec)
    out = tmp_path / "out"
    code = cli.main(["sweep", str(path), "--out", str(out), *options])
    err = capsys.readouterr().err.strip()
    return code, err, out


@pytest.mark.parametrize(
    "address, says",
    [
        ("127.0.0.1", "has no scheme"),
        ("127.0.0.1:8786", "has no scheme"),
        ("http://127.0.0.1:8786", "scheme 'http' is not allowed"),
        ("tcp://127.0.0.1", "has no port"),
        ("tcp://127.0.0.1:0", "has no port"),
        ("tcp://127.0.0.1:65536", "has no port"),
        ("tcp://127.0.0.1:http", "has no port"),
        ("tcp://:8786", "has no host"),
        ("tcp://a b:8786", "has no host"),
        ("tcp://h\x00:8786", "has no host"),
    ],
)
def test_a_bad_scheduler_address_is_one_line_before_anything(tmp_path, capsys, address, says):
    code, err, out = sweep(tmp_path, capsys, "--scheduler", address)
    assert code == EXIT_BAD_INPUT
    assert len(err.splitlines()) == 1 and says in err and repr(address) in err, err
    assert not out.exists()


def test_the_exit_codes_are_stated():
    from mm_drake.core.exits import EXIT_CODES

    for code, word in (
        (EXIT_SCHEDULER_UNREACHABLE, "cannot be reached"),
        (EXIT_NOT_DASK, "not a Dask scheduler"),
        (EXIT_WORKERS_LOST, "no worker for"),
        (EXIT_CLUSTER_FAILED, "did not start"),
    ):
        line = next(line for line in EXIT_CODES.splitlines() if line.startswith(f"  {code} "))
        assert word in line, line
    assert len({EXIT_SCHEDULER_UNREACHABLE, EXIT_NOT_DASK, EXIT_WORKERS_LOST}) == 3


def test_good_addresses_pass():
    assert check_address("tcp://127.0.0.1:8786") == ("tcp", "127.0.0.1", 8786)
    assert check_address("tls://node-3.cluster:443") == ("tls", "node-3.cluster", 443)
    assert check_address("tcp://[::1]:8786") == ("tcp", "::1", 8786)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_port_where_nothing_listens_is_its_own_exit_code_at_once(tmp_path, capsys):
    address = f"tcp://127.0.0.1:{free_port()}"
    with bounded(20):
        code, err, out = sweep(tmp_path, capsys, "--scheduler", address)
    assert code == EXIT_SCHEDULER_UNREACHABLE, err
    assert len(err.splitlines()) == 1 and address in err and "nothing listens" in err, err
    assert not (out / "tasks").exists()


@contextlib.contextmanager
def server(reply: bytes | None):
    """A TCP server on 127.0.0.1 that answers each connection with `reply` (None: with
    nothing, holding it open); yields its address."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    held = []

    def serve():
        while True:
            try:
                connection, _ = listener.accept()
            except OSError:
                return
            if reply is None:
                held.append(connection)
            else:
                with contextlib.suppress(OSError):
                    connection.sendall(reply)
                connection.close()

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{listener.getsockname()[1]}"
    finally:
        listener.close()
        for connection in held:
            connection.close()


@pytest.mark.parametrize(
    "reply, says",
    [
        (None, "it sent nothing within 1 s"),  # an HTTP server waits for the request
        (b"HTTP/1.1 400 Bad Request\r\n\r\n", "it answered b'HTTP/1.1'"),
        (b"SSH-2.0", "it sent b'SSH-2.0' and closed"),
        (b"\x00" * 8, "not a Dask handshake"),
    ],
)
def test_a_server_that_is_not_dask_is_one_line(tmp_path, capsys, reply, says):
    with server(reply) as address, bounded(20):
        code, err, _ = sweep(tmp_path, capsys, "--scheduler", address, "--connect-timeout", "1")
    assert code == EXIT_NOT_DASK, err
    assert len(err.splitlines()) == 1 and f"{address} is not a Dask scheduler" in err, err
    assert says in err, err


def test_a_real_http_server_is_refused_within_the_timeout(tmp_path, capsys):
    from http.server import HTTPServer, SimpleHTTPRequestHandler

    httpd = HTTPServer(("127.0.0.1", 0), SimpleHTTPRequestHandler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    address = f"tcp://127.0.0.1:{httpd.server_address[1]}"
    try:
        with bounded(20):
            code, err, _ = sweep(tmp_path, capsys, "--scheduler", address, "--connect-timeout", "1")
    finally:
        httpd.shutdown()
        httpd.server_close()
    assert code == EXIT_NOT_DASK and "is not a Dask scheduler" in err, err


@pytest.mark.parametrize(
    "name",
    ["a\x00b", "tab\there", "back\\slash", "..", "x" * 201],
)
def test_a_variant_name_that_cannot_name_a_folder_is_refused_before_the_cluster(
    tmp_path, capsys, monkeypatch, name
):
    from mm_drake.experiment import cluster

    def no_cluster(*args, **kwargs):
        raise AssertionError("the cluster was started")

    monkeypatch.setattr(cluster, "client_for", no_cluster)
    spec = f"trials: 1\nvariants:\n  - {{name: {json.dumps(name)}, config: no-compensator}}\n"
    code, err, out = sweep(tmp_path, capsys, spec=spec)
    assert code == EXIT_BAD_INPUT
    assert len(err.splitlines()) == 1 and "sweep.variants[0].name" in err, err
    assert not out.exists()


def test_a_scenario_name_is_checked_too(tmp_path):
    from mm_drake.experiment.sweep import load_sweep

    spec = tmp_path / "s.yaml"
    spec.write_text(
        "trials: 1\nvariants:\n  - {name: a, config: no-compensator}\n"
        'scenarios:\n  - {name: "n\\0", set: []}\n'
    )
    with pytest.raises(ConfigError, match=r"sweep.scenarios\[0\].name"):
        load_sweep(spec)


# 473 bytes of nested aliases: each level nine of the one before (9^9 ~ 3.9e8 values)
LAUGHS = (
    'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    + "".join(f"{b}: &{b} [{', '.join([f'*{a}'] * 9)}]\n" for a, b in zip("abcdefgh", "bcdefghi"))
    + "variants: *i\n"
)


def test_nested_yaml_aliases_are_refused_at_once(tmp_path, capsys):
    assert len(LAUGHS.encode()) < 600
    path = tmp_path / "sweep.yaml"
    path.write_text(LAUGHS)
    with bounded(30):
        code = cli.main(["sweep", str(path), "--out", str(tmp_path / "o"), "--check"])
    err = capsys.readouterr().err.strip()
    assert code == EXIT_BAD_INPUT
    assert len(err.splitlines()) == 1 and f"more than {YAML_NODES} values" in err, err


def test_yaml_within_the_bound_and_self_reference():
    shared = "a: &a [1, 2, 3]\nb: [*a, *a, *a]\n"
    assert read_yaml(shared, "x") == {"a": [1, 2, 3], "b": [[1, 2, 3]] * 3}
    with pytest.raises(ConfigError, match="refers to the value that holds it"):
        read_yaml("a: &a [1, *a]\n", "x")
    with pytest.raises(ConfigError, match="nested too deep"):
        read_yaml("[" * 100000 + "]" * 100000, "x")


# ---------------------------------------------------------------- clusters that fail


def mm_drake(*args, env=None, timeout=240):
    return subprocess.run(
        [str(BIN / "mm-drake"), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


@pytest.mark.slow
def test_a_local_cluster_that_does_not_start_is_one_line(tmp_path):
    preload = tmp_path / "broken_worker.py"
    preload.write_text("raise RuntimeError('this worker cannot start')\n")
    spec = tmp_path / "sweep.yaml"
    spec.write_text(ONE)
    done = mm_drake(
        "sweep",
        str(spec),
        "--out",
        str(tmp_path / "out"),
        "--workers",
        "1",
        env={"DASK_DISTRIBUTED__WORKER__PRELOAD": json.dumps([str(preload)])},
    )
    err = done.stderr.strip().splitlines()
    assert done.returncode == EXIT_CLUSTER_FAILED, done.stderr
    assert err[-1].startswith("mm-drake: error: sweep: the local cluster of 1 worker did not"), err
    assert "Traceback" not in done.stderr


def start(log: pathlib.Path, *args) -> subprocess.Popen:
    return subprocess.Popen(
        [str(BIN / "dask"), *args], stdout=log.open("w"), stderr=subprocess.STDOUT
    )


def stop(process: subprocess.Popen) -> None:
    process.terminate()
    try:
        process.wait(timeout=30)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


@pytest.mark.slow
def test_losing_every_worker_stops_the_sweep_and_keeps_the_finished_tasks(tmp_path):
    """One worker (no nanny to restart it), two tasks run one after the other: once the first
    is done and the second has trials on disk, the worker is killed. The sweep stops after
    --worker-timeout with exit 7; summary.csv has the first done and the second failed with
    the trials it finished; the same sweep on a fresh worker then resumes the second."""
    spec = tmp_path / "sweep.yaml"
    spec.write_text(
        "variants:\n"
        "  - {name: first, config: no-compensator, set: ['trials=1']}\n"
        "  - {name: second, config: no-compensator, set: ['trials=15']}\n"
    )
    out = tmp_path / "out"
    file = tmp_path / "scheduler.json"
    scheduler = start(
        tmp_path / "scheduler.log",
        "scheduler",
        "--host",
        "127.0.0.1",
        "--port",
        "0",
        "--no-dashboard",
        "--scheduler-file",
        str(file),
    )
    workers = []
    try:
        deadline = time.monotonic() + 60
        while not file.exists() or "address" not in file.read_text():
            assert time.monotonic() < deadline and scheduler.poll() is None
            time.sleep(0.1)
        time.sleep(0.2)
        address = json.loads(file.read_text())["address"]

        def worker():
            workers.append(
                start(
                    tmp_path / f"worker{len(workers)}.log",
                    "worker",
                    address,
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                )
            )

        worker()
        command = [
            str(BIN / "mm-drake"),
            "sweep",
            str(spec),
            "--out",
            str(out),
            "--scheduler",
            address,
            "--worker-timeout",
            "3",
        ]
        run = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        second = out / "tasks" / "second" / "trials.csv"
        deadline = time.monotonic() + 180
        while not (second.exists() and len(second.read_text().splitlines()) >= 2):
            assert time.monotonic() < deadline and run.poll() is None, run.communicate()
            time.sleep(0.05)
        workers[0].send_signal(signal.SIGKILL)
        stdout, stderr = run.communicate(timeout=90)
        assert run.returncode == EXIT_WORKERS_LOST, stderr
        err = stderr.strip().splitlines()
        assert "no worker for 3 s (--worker-timeout)" in err[-1], stderr
        assert "1 of 2 tasks finished" in err[-1] and "Traceback" not in stderr
        with open(out / "summary.csv") as handle:
            rows = {row["task"]: row for row in csv.DictReader(handle)}
        assert rows["first"]["status"] == "done" and rows["first"]["trials"] == "1"
        assert rows["second"]["status"].startswith("failed: no worker for")
        kept = len(second.read_text().splitlines()) - 1
        assert 1 <= int(rows["second"]["trials"]) <= kept < 15
        worker()  # a fresh worker: the same command resumes the second task
        again = subprocess.run(command, capture_output=True, text=True, timeout=240)
        assert again.returncode == 0, again.stderr
        assert len(second.read_text().splitlines()) - 1 == 15
    finally:
        for process in workers:
            stop(process)
        stop(scheduler)
