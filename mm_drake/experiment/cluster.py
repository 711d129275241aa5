"""Where a sweep's tasks run: a Dask scheduler named by its address (checked, probed and
connected to within a timeout) or a local cluster started for the sweep; and the watch on the
workers while the tasks run. Each way this fails is one line and its own exit code
(mm_drake.core.exits): nothing listening, an answer that is not Dask's, every worker lost, a local
cluster that does not start.

A Dask scheduler speaks first: on a new connection it writes its handshake, an 8-byte frame
length and a small msgpack message, before it reads anything. `probe` reads those 8 bytes
itself (with a timeout), so an HTTP server or another service on the port is refused in one
line instead of hanging the client or making it allocate the 'length' an HTTP reply spells.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import math
import socket
import struct
import time

from ..core.checks import ConfigError
from ..core.exits import EXIT_CLUSTER_FAILED, EXIT_NOT_DASK, EXIT_SCHEDULER_UNREACHABLE

SCHEMES = ("tcp", "tls")
CONNECT_TIMEOUT = 30.0  # s: --connect-timeout's default
WORKER_TIMEOUT = 60.0  # s: --worker-timeout's default, how long a sweep waits with no worker
HANDSHAKE_LIMIT = 1 << 20  # bytes: a Dask handshake is ~200; a larger 'length' is not Dask's
POLL = 1.0  # s between looks at the workers while tasks run


class SweepError(RuntimeError):
    """A sweep that cannot go on: the message (one line) and the exit code."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


def check_address(address) -> tuple[str, str, int]:
    """(scheme, host, port) of a scheduler address 'tcp://HOST:PORT' ('tls://' too; an IPv6
    host in brackets); ConfigError naming the value and what is allowed."""
    allowed = f"SCHEME://HOST:PORT with SCHEME {' or '.join(SCHEMES)}, e.g. tcp://10.0.0.5:8786"
    text = address if isinstance(address, str) else ""
    scheme, sep, rest = text.partition("://")
    host, colon, port = rest.rpartition(":")
    bare = host[1:-1] if host.startswith("[") and host.endswith("]") else host
    if not sep:
        raise ConfigError(f"--scheduler: {address!r} has no scheme; {allowed}")
    if scheme not in SCHEMES:
        raise ConfigError(f"--scheduler: {address!r}: scheme {scheme!r} is not allowed; {allowed}")
    if not colon or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ConfigError(f"--scheduler: {address!r} has no port in [1, 65535]; {allowed}")
    if not bare or any(c.isspace() or c in "/@?#[]" or not c.isprintable() for c in bare):
        raise ConfigError(f"--scheduler: {address!r} has no host name or address; {allowed}")
    return scheme, bare, int(port)


def probe(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Connects to the scheduler at `address` (checked) and, for tcp, reads the first 8 bytes
    of its handshake; SweepError when nothing listens, nothing answers within `timeout` s, or
    the answer is not a Dask handshake."""
    scheme, host, port = check_address(address)
    deadline = time.monotonic() + timeout
    try:
        connection = socket.create_connection((host, port), timeout=timeout)
    except TimeoutError:
        raise SweepError(
            f"sweep: the scheduler at {address} did not answer within {timeout:g} s "
            "(--connect-timeout)",
            EXIT_SCHEDULER_UNREACHABLE,
        ) from None
    except socket.gaierror as error:
        raise SweepError(
            f"sweep: cannot find the scheduler's host {host!r} ({address}): {error.strerror}",
            EXIT_SCHEDULER_UNREACHABLE,
        ) from None
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise SweepError(
            f"sweep: cannot connect to the scheduler at {address}: {reason}"
            + (" (nothing listens there)" if isinstance(error, ConnectionRefusedError) else ""),
            EXIT_SCHEDULER_UNREACHABLE,
        ) from None
    with connection:
        if scheme != "tcp":  # tls: the TLS handshake comes first; the client's timeout guards it
            return
        head = b""
        try:
            while len(head) < 8:
                connection.settimeout(max(deadline - time.monotonic(), 0.01))
                part = connection.recv(8 - len(head))
                if not part:
                    break
                head += part
        except TimeoutError:
            pass
        except OSError as error:
            raise SweepError(
                f"sweep: the connection to {address} failed: {error.strerror or error}",
                EXIT_SCHEDULER_UNREACHABLE,
            ) from None
    if len(head) < 8:
        said = f"it sent {head!r} and closed" if head else "it sent nothing"
        raise SweepError(
            f"sweep: {address} is not a Dask scheduler: {said} within {timeout:g} s, where a "
            "Dask scheduler sends its handshake at once",
            EXIT_NOT_DASK,
        )
    (length,) = struct.unpack("<Q", head)
    if not 0 < length <= HANDSHAKE_LIMIT:
        raise SweepError(
            f"sweep: {address} is not a Dask scheduler: it answered {head!r}, not a Dask handshake",
            EXIT_NOT_DASK,
        )


@contextlib.contextmanager
def client_for(scheduler: str | None, workers: int, connect_timeout: float = CONNECT_TIMEOUT):
    """A Dask client of the scheduler at `scheduler` (probed first) or of a local cluster of
    `workers` processes; closed (with the cluster) on leaving."""
    from dask.distributed import Client, LocalCluster

    # the caller's cyclic garbage is freed here, on its own thread, not by a collection that
    # the client's or the cluster's threads would run: some of it may not be freed elsewhere (a
    # Drake Meshcat aborts the process when freed off the thread that made it)
    gc.collect()
    cluster = None
    if scheduler:
        probe(scheduler, connect_timeout)
        try:
            client = Client(scheduler, timeout=connect_timeout)
        except MemoryError:
            raise SweepError(
                f"sweep: {scheduler} is not a Dask scheduler (its handshake was not Dask's)",
                EXIT_NOT_DASK,
            ) from None
        except (OSError, TimeoutError) as error:
            raise SweepError(
                f"sweep: cannot connect to the scheduler at {scheduler} within "
                f"{connect_timeout:g} s: {' '.join(str(error).split()) or type(error).__name__}",
                EXIT_SCHEDULER_UNREACHABLE,
            ) from None
    else:
        try:
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
                silence_logs=logging.CRITICAL,  # a failure is the sweep's one line, not a log
            )
            client = Client(cluster, timeout=connect_timeout)
        except Exception as error:
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close()
            raise SweepError(
                f"sweep: the local cluster of {workers} worker{'s' if workers > 1 else ''} did "
                f"not start: {type(error).__name__}: {' '.join(str(error).split())}",
                EXIT_CLUSTER_FAILED,
            ) from None
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):
            client.close()
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()


class WorkersLost(Exception):
    """No worker for `waited` s while `pending` futures were left."""

    def __init__(self, waited: float, pending):
        super().__init__(f"no worker for {waited:.0f} s")
        self.waited, self.pending = waited, pending


def completed(client, futures, worker_timeout: float = WORKER_TIMEOUT, poll: float = POLL):
    """The futures as they complete (any order); WorkersLost once the cluster has had no
    worker for `worker_timeout` s with futures still pending (a dead worker's tasks go to
    another, so this is every worker gone)."""
    from dask.distributed import wait

    pending, alone_since = set(futures), None
    while pending:
        try:
            done, pending = wait(pending, timeout=poll, return_when="FIRST_COMPLETED")
        except TimeoutError:
            done = set()
        yield from done
        if not pending:
            return
        if client.nthreads():
            alone_since = None
            continue
        alone_since = alone_since if alone_since is not None else time.monotonic()
        if time.monotonic() - alone_since >= worker_timeout:
            raise WorkersLost(time.monotonic() - alone_since, pending)


def positive_seconds(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ConfigError(f"{name}: must be a number of seconds > 0, got {value!r}")
    if not math.isfinite(value):
        raise ConfigError(f"{name}: must be a finite number of seconds, got {value!r}")
    return float(value)
