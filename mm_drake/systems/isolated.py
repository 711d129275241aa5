"""A custom law run apart from the plant (``baseline.isolated: true``; `mm-drake bench` puts every
law named on its command line here): the law's system lives in a process of its own
(mm_drake.systems.law_worker, sandboxed as mm_drake.systems.law_sandbox says), and this system
sits in the compensator's place and exchanges one frame each way per sample.

.. pydrake_system::

    name: IsolatedLaw
    input_ports:
    - state (where the law declares it)
    - acceleration (where the law declares it)
    - delta_v (where the law declares it)
    - reference (where the law declares it)
    - force (where the law declares it)
    output_ports:
    - v

What passes to the law, and nothing else (the contract of mm_drake.systems.custom):
- once: the nominal config (mm_drake.config.nominal: the controller's model, the default
  scenario) without a task family (``tasks`` at its default: no held-out task's draw);
- at every sample t_k = k T (T = ``baseline.exchange_period``, or the loop's period in a
  sampled loop): t_k and the inputs the law declares, as the loop measures them at t_k;
- the trial number at each trial's start; after a trial, its times and delta_v (the law's
  `end_trial` hook, where it has one).
It answers v, held until the next sample. Between samples its own dynamics (continuous state,
its periodic updates) run in its process on a Simulator with the inputs of the sample before
held, and its updates at t_k see the inputs of t_k, so a law that samples itself at T gives
the rows it gives in-process (tests/test_isolation.py). A continuous law is sampled at T.

A law that raises, answers NaN or another size, stays silent past ``baseline.law_timeout``
seconds of a trial or writes more than OUTPUT_LIMIT bytes to its stdout and stderr is stopped:
the trial raises LawFailure naming the law and why (a trial that ends so is not a divergence:
mm-drake run and the bench say "failed")."""

from __future__ import annotations

import dataclasses as dc
import json
import os
import pathlib
import socket
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..config.nominal import nominal_config
from ..config.schema import Config, TasksConfig
from ..core.factories import portable
from . import law_protocol as P
from .law_sandbox import SCRUBBED_ENV, preexec

OUTPUT_LIMIT = 1_000_000  # bytes a law may print, all trials together
START_TIMEOUT = 120.0  # s for the law's process to import the package (then law_timeout)
_HIDDEN: list = []  # results folders masked from the laws started now (hidden_paths)


class LawFailure(RuntimeError):
    """An isolated law stopped: `reason` says why, in one line."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


class hidden_paths:
    """Within `with hidden_paths([folder]):` the laws started are not shown `folder` (a run's
    results directory: its config.yaml, logs, a bench's secret)."""

    def __init__(self, paths):
        self.paths = [str(p) for p in paths if p is not None]

    def __enter__(self):
        _HIDDEN.extend(self.paths)
        return self

    def __exit__(self, *exc):
        del _HIDDEN[len(_HIDDEN) - len(self.paths) :]


def law_source(factory: str) -> dict:
    """What the worker is sent to build the law `factory`: a file's text (it reads no file of
    the run), or a module's name and the sys.path entry it is found under."""
    import importlib.util

    from ..core.factories import split_factory

    where, _ = split_factory(factory)
    if where.endswith(".py"):
        path = pathlib.Path(where)
        return {"source": path.read_text(), "label": path.name}
    spec = importlib.util.find_spec(where.split(".")[0])
    root = None
    if spec is not None and spec.origin:
        origin = pathlib.Path(spec.origin)
        root = str(origin.parent.parent if origin.name == "__init__.py" else origin.parent)
    return {"source": None, "path": root}


class LawProcess:
    """The law's process and the socket to it; every call is one request and its answer, within
    what is left of the trial's time budget."""

    def __init__(self, name: str, factory: str, config_yaml: str, timeout: float):
        self.name, self.timeout = name, float(timeout)
        self.failure = None
        self._output, self._printed = bytearray(), 0
        self._trial, self._spent = 0, 0.0
        mine, theirs = socket.socketpair()
        self._folder = tempfile.mkdtemp(prefix="mm-drake-law-")
        command = [sys.executable, "-I", "-B", "-m", "mm_drake.systems.law_worker"]
        try:
            self._process = subprocess.Popen(
                [*command, str(theirs.fileno())],
                pass_fds=[theirs.fileno()],
                env=dict(SCRUBBED_ENV),
                cwd=self._folder,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                preexec_fn=preexec(_HIDDEN),
            )
        finally:
            theirs.close()
        self._sock = mine
        self._reader = threading.Thread(target=self._drain, daemon=True)
        self._reader.start()
        self._await_loaded()
        init = {"factory": factory, "config": config_yaml, **law_source(factory)}
        self.ready = P.json_of(self.request(P.INIT, json.dumps(init).encode(), self.timeout))

    def _await_loaded(self) -> None:
        """The worker's LOADED frame: the package imported (START_TIMEOUT), before the law's
        own code runs (which law_timeout bounds)."""
        slow = f"its process did not start within {START_TIMEOUT:g} s"
        self._exchange(None, b"", START_TIMEOUT, (P.LOADED,), slow)

    def _drain(self) -> None:
        stream = self._process.stdout
        while chunk := stream.read1(65536) if hasattr(stream, "read1") else stream.read(65536):
            self._printed += len(chunk)
            self._output = (self._output + chunk)[-400:]
            if self._printed > OUTPUT_LIMIT:
                self.stop(f"flooded its output: more than {OUTPUT_LIMIT} bytes")
                return

    def stop(self, reason: str) -> None:
        if self.failure is None:
            self.failure = f"law {self.name}: {reason}"
        if self._process.poll() is None:
            self._process.kill()

    def start_trial(self, trial: int) -> None:
        self._trial, self._spent = trial, 0.0

    def request(self, kind: int, payload: bytes = b"", timeout: float | None = None) -> bytes:
        """The answer's payload, within `timeout` s or what is left of the trial's budget;
        LawFailure when the law failed, or fails now."""
        budget = timeout if timeout is not None else self.timeout - self._spent
        slow = f"gave no answer within {budget:.3g} s" + (
            f" (trial {self._trial}: baseline.law_timeout)" if timeout is None else ""
        )
        started = time.perf_counter()
        body = self._exchange(kind, payload, budget, (P.READY, P.VALUES), slow)
        if timeout is None:
            self._spent += time.perf_counter() - started
        return body

    def _exchange(self, kind, payload: bytes, budget: float, expected, slow: str) -> bytes:
        """Sends a frame (none for kind None) and returns the answer's payload when it is of an
        `expected` kind; else stops the law, saying why, and raises LawFailure."""
        if self.failure is None:
            try:
                self._sock.settimeout(max(budget, 1e-3))
                if kind is not None:
                    P.send(self._sock, kind, payload)
                answer, body = P.receive(self._sock)
            except TimeoutError:
                self.stop(slow)
            except (OSError, P.ProtocolError):
                time.sleep(0.05)  # the reader sees a flood; a crash leaves its last output
                self.stop(f"its process ended ({self._exit_text()}){self._last_output()}")
            else:
                if answer == P.ERROR:
                    self.stop(f"raised {body.decode('utf-8', 'replace')}")
                elif answer not in expected:
                    self.stop(f"answered a frame of unknown kind {answer}")
                else:
                    return body
        raise LawFailure(self.failure)

    def _exit_text(self) -> str:
        try:
            code = self._process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            return "still running"
        return f"exit status {code}" if code >= 0 else f"killed by signal {-code}"

    def _last_output(self) -> str:
        text = " ".join(bytes(self._output).decode("utf-8", "replace").split())
        return f"; its last output: {text[-200:]}" if text else ""

    def values(self, kind: int, payload: bytes = b"") -> np.ndarray:
        return np.frombuffer(self.request(kind, payload), dtype=np.float64).copy()

    def close(self) -> None:
        if self._process.poll() is None:
            try:
                self._sock.settimeout(1.0)
                P.send(self._sock, P.CLOSE)
                self._process.wait(timeout=2)
            except (OSError, subprocess.TimeoutExpired):
                self._process.kill()
        self._sock.close()
        try:
            os.rmdir(self._folder)
        except OSError:
            pass

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


class IsolatedLaw(LeafSystem):
    """The law of `factory`, in its own process, in the compensator's place (the module's
    text). `config` is the run's resolved config; the law is sent only its nominal form."""

    sampled = True  # it holds v itself: the diagram adds no hold after it

    def __init__(self, config, name: str | None = None):
        super().__init__()
        b = config.baseline
        self.period = config.loop.period if config.loop.rate == "sampled" else b.exchange_period
        nominal = nominal_config(config)
        fields = {f.name: getattr(nominal, f.name) for f in dc.fields(Config)}
        plain = Config(**{**fields, "tasks": TasksConfig()})  # no task family's draws
        self.law_name = name or portable(b.factory)
        self.process = LawProcess(self.law_name, b.factory, plain.to_yaml(), b.law_timeout)
        ready = self.process.ready
        sizes = config.team().sizes
        if ready["v"] != sizes.joints:  # the worker checked the contract; a second look here
            raise LawFailure(f"law {self.law_name}: v has {ready['v']} values, not {sizes.joints}")
        self.hooks = tuple(ready["hooks"])
        self._learned_size = int(ready["learned"])
        self._ports = [
            self.DeclareVectorInputPort(str(port), int(size)) for port, size in ready["inputs"]
        ]
        self.set_name(f"isolated law ({ready['name']})")
        state = self.DeclareDiscreteState(BasicVector(np.zeros(sizes.joints)))
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._exchange)
        self.DeclareStateOutputPort("v", state)
        self._n = sizes.joints

    def _exchange(self, context, discrete_state) -> None:
        parts = [np.array([context.get_time()])]
        parts += [port.Eval(context) for port in self._ports]
        v = self.process.values(P.STEP, np.concatenate(parts).tobytes())
        if v.size != self._n or not np.all(np.isfinite(v)):
            what = f"{v.size} values" if v.size != self._n else "a value that is not finite"
            self.process.stop(f"answered {what} for v at t = {context.get_time():.4f} s")
            raise LawFailure(self.process.failure)
        discrete_state.set_value(v)

    # ---- the trial runner's hooks (mm_drake.experiment.trial_runner)
    @property
    def failure(self):
        return self.process.failure

    def start_trial(self, context, trial: int) -> None:
        self.process.start_trial(trial)
        self.process.request(P.START_TRIAL, json.dumps({"trial": int(trial)}).encode())

    def end_trial(self, context, times, delta_v) -> None:
        if "end_trial" in self.hooks:
            times = np.asarray(times, dtype=float)
            payload = np.concatenate([[times.size], times, np.asarray(delta_v, float).ravel()])
            self.process.request(P.END_TRIAL, payload.tobytes())

    def set_learning(self, context, learning: bool) -> None:
        payload = json.dumps({"learning": bool(learning)}).encode()
        self.process.request(P.SET_LEARNING, payload)

    def learned_state(self, context) -> np.ndarray:
        return self.process.values(P.LEARNED)

    def set_learned_state(self, context, values) -> None:
        values = np.asarray(values, dtype=float).reshape(-1)
        if values.size != self._learned_size:
            raise ValueError(f"the law's state has {self._learned_size} values, got {values.size}")
        self.process.request(P.SET_LEARNED, values.tobytes())
