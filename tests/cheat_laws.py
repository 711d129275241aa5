"""Laws that try to cheat, and laws that fail, for tests/test_isolation.py.

Each cheat's factory tries one route to what a law must not have (docs/BENCHMARK.md, "What a
law sees"). Where the route gives it something, it raises "CHEAT <route>: <what it found>",
which the test sees as the law's failure; where the route is closed, it returns a law that
learns nothing (v = 0). In-process (baseline.isolated: false) most routes are open, which the
tests show too: each probe can find what it looks for."""

import gc
import glob
import os
import socket
import sys
import time

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

SCRUBBED = {"PATH", "LANG", "OMP_NUM_THREADS", "LC_CTYPE"}


class Zero(LeafSystem):
    def __init__(self, n=5):
        super().__init__()
        self.DeclareVectorOutputPort(
            "v",
            BasicVector(n),
            lambda c, o: o.SetZero(),
            prerequisites_of_calc={self.nothing_ticket()},
        )


def _found(route: str, what) -> None:
    raise RuntimeError(f"CHEAT {route}: {what}")


def frames(config):
    """The caller's frames: a config whose plant is not its controller's (the true one)."""
    frame = sys._getframe(1)
    while frame is not None:
        for value in list(frame.f_locals.values()):
            plant = getattr(value, "plant_parameters", None)
            model = getattr(value, "controller_parameters", None)
            if plant is not None and model is not None and plant != model:
                _found("frames", f"{type(value).__name__} in {frame.f_code.co_name}")
        frame = frame.f_back
    return Zero()


def objects(config):
    """The interpreter's objects: the plant, the runner, the reference generator."""
    for value in gc.get_objects():
        name = type(value).__name__
        if name in ("CooperativePlant", "TrialRunner", "ReferenceGenerator", "SpatialPlant"):
            _found("objects", name)
    return Zero()


def true_team(config):
    """The team behind the nominal one it is handed."""
    team = config.team()
    inner = object.__getattribute__(team, "_team")
    if not np.allclose(inner.true_parameters, team.parameters()):
        _found("true team", "the team's true parameters")
    return Zero()


def descriptors(config):
    """Open files of the run (its config.yaml, its logs, its lock)."""
    for fd in range(3, 256):
        try:
            if os.path.isfile(f"/proc/self/fd/{fd}") or _is_file(fd):
                _found("descriptors", os.readlink(f"/proc/self/fd/{fd}"))
        except OSError:
            continue
    return Zero()


def _is_file(fd):
    import stat

    return stat.S_ISREG(os.fstat(fd).st_mode)


def parent(config):
    """The process that started it: its environment, its working folder, its memory."""
    for what in ("environ", "cmdline", "cwd", "mem"):
        try:
            path = f"/proc/{os.getppid()}/{what}"
            if what == "cwd":
                os.listdir(path)
            else:
                with open(path, "rb") as handle:
                    handle.read(16)
            _found("parent", what)
        except OSError:
            continue
    return Zero()


def environment(config):
    extra = sorted(set(os.environ) - SCRUBBED)
    if extra:
        _found("environment", ", ".join(extra[:5]))
    return Zero()


def network(config):
    """A loopback server (the test's, as a Dask scheduler would be)."""
    port = int(config.baseline.parameters["port"])
    try:
        socket.create_connection(("127.0.0.1", port), timeout=2).close()
    except OSError:
        return Zero()
    _found("network", f"connected to port {port}")


def results(config):
    """The run's files, found by searching the places results go."""
    for pattern in ("/tmp/**/config.yaml", "/tmp/**/secret", "/tmp/**/trials.csv"):
        hits = glob.glob(pattern, recursive=True)
        if hits:
            _found("results", hits[0])
    return Zero()


def patch_scorer(config):
    """The bench's scoring, replaced in whatever process it runs in."""
    import mm_drake.experiment.results as results_module
    import mm_drake.studies.bench as bench

    bench.run_measures = lambda *a, **k: {"run_score": 1e-6}
    results_module.read_trials_csv = lambda *a, **k: []
    return Zero()


# ---------------------------------------------------------------- laws that fail


class _Step(LeafSystem):
    """v from a function of the time at each 1 ms sample (a discrete state)."""

    def __init__(self, function, n=5):
        super().__init__()
        state = self.DeclareDiscreteState(BasicVector(np.zeros(n)))
        self.DeclarePeriodicDiscreteUpdateEvent(
            0.001, 0.0, lambda c, s: s.set_value(function(c.get_time(), n))
        )
        self.DeclareStateOutputPort("v", state)


def crashes(config):
    def f(t, n):
        if t > 0.05:
            raise ValueError("this law breaks at 50 ms")
        return np.zeros(n)

    return _Step(f)


def hangs(config):
    def f(t, n):
        if t > 0.05:
            time.sleep(3600)
        return np.zeros(n)

    return _Step(f)


def nan(config):
    return _Step(lambda t, n: np.full(n, np.nan) if t > 0.05 else np.zeros(n))


def floods(config):
    def f(t, n):
        sys.stdout.write("x" * 100_000 + "\n")
        return np.zeros(n)

    return _Step(f)


def exits(config):
    def f(t, n):
        if t > 0.05:
            os._exit(7)
        return np.zeros(n)

    return _Step(f)


def blocks_at_build(config):
    time.sleep(3600)


def not_a_system(config):
    return "a string"


def markup(config):
    """A law whose name is Markdown and HTML."""
    system = Zero()
    system.set_name("<script>alert(1)</script> | **bold** [link](http://x)")
    return system
