"""--cold: numba's cold start per team kind, the set-up's precompile and the first run after it
(scripts/benchmark.py runs it; prints figures, asserts nothing)."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

from bench_end_to_end import _children_cpu, _timed_subprocess

# ---------------------------------------------------------------- --cold

COLD_CONFIGS = ("working", "three-arms", "spatial-pair")

# Runs `mm-drake ARGS` (mm_drake.cli.main) in this fresh interpreter with a listener on numba's
# compile events, then writes to argv[1] (JSON): the CPU time of the top-level compiles, the
# kernels compiled (every nested compile counted), the own compile CPU of the costliest ones and
# the command's exit code.
_COLD_PROBE = """
import json, sys, time
from numba.core import event
stack, own, count = [], {}, 0
class Listener(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        stack.append([f"{f.__module__}.{f.__qualname__}", time.process_time(), 0.0])
    def on_end(self, ev):
        global count
        name, started, nested = stack.pop()
        spent = time.process_time() - started
        own[name] = own.get(name, 0.0) + spent - nested
        count += 1
        if stack:
            stack[-1][2] += spent
event.register("numba:compile", Listener())
from mm_drake.cli import main
code = main(sys.argv[2:])
top = sorted(own.items(), key=lambda item: -item[1])
with open(sys.argv[1], "w") as out:
    json.dump({"compile_cpu": sum(own.values()), "compiled": count, "top": top[:6],
               "code": code}, out)
"""


def _probe_run(args, cache: str, tmp: pathlib.Path, label: str) -> dict:
    """`mm-drake ARGS` in a fresh interpreter (NUMBA_CACHE_DIR=cache if given): wall and CPU time
    (s) and _COLD_PROBE's figures."""
    report = tmp / f"{label}.json"
    env = {**os.environ, **({"NUMBA_CACHE_DIR": cache} if cache else {})}
    started, cpu = time.perf_counter(), _children_cpu()
    done = subprocess.run(
        [sys.executable, "-c", _COLD_PROBE, str(report), *map(str, args)],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    wall, cpu = time.perf_counter() - started, _children_cpu() - cpu
    if done.returncode or not report.exists():
        raise SystemExit(f"benchmark: mm-drake {' '.join(map(str, args))}: {done.stderr.strip()}")
    return {**json.loads(report.read_text()), "wall": wall, "cpu": cpu}


def _cold_row(label: str, run: dict) -> str:
    top = ", ".join(f"{name.split('.', 1)[1]} {spent:.1f}" for name, spent in run["top"][:4])
    return (
        f"    {label}: {run['wall']:.1f} s wall, {run['cpu']:.1f} s CPU; "
        f"{run['compiled']} kernels compiled in "
        f"{run['compile_cpu']:.1f} s CPU" + (f" (most: {top})" if top else "")
    )


def _import_costs() -> str:
    """The start-up pieces, each the best of 2 fresh interpreters (its start included): s of
    wall time."""
    pieces = {
        "python": "pass",
        "numba": "import numba",
        "pydrake (systems, multibody)": "import pydrake.systems.framework, pydrake.multibody.plant",
        "torch (not imported by a run)": "import torch",
        "mm_drake's run path": "import mm_drake.cli, mm_drake.config.schema, mm_drake.studies.run",
    }
    costs = []
    for name, code in pieces.items():
        wall = _timed_subprocess([sys.executable, "-c", code], repeat=2)[0]
        costs.append(f"{name} {wall:.2f}")
    return ", ".join(costs)


def cold_start(configs) -> None:
    """Per team kind: `mm-drake run --trials 1 --no-figures` with an empty numba cache, then
    again with the cache it filled; then what scripts/setup.sh does (python -m
    mm_drake.studies.precompile into an empty cache) and the first `mm-drake run --trials 3` after
    it."""
    print(
        f"--- cold start: load average (1, 5, 15 min) "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores (a shared "
        "machine: CPU time is the steadier figure)"
    )
    print(f"    start-up imports, s wall: {_import_costs()}")
    with tempfile.TemporaryDirectory(prefix="mm_drake_cold_") as tmp:
        tmp = pathlib.Path(tmp)
        for name in configs:
            cache = tempfile.mkdtemp(dir=tmp, prefix="numba_")
            args = ["run", "--config", name, "--trials", "1", "--no-figures", "--quiet"]
            print(f"--- {name}: mm-drake {' '.join(args)} --out DIR")
            cold = _probe_run([*args, "--out", tmp / f"{name}-cold"], cache, tmp, f"{name}-c")
            print(_cold_row("empty numba cache", cold))
            warm = _probe_run([*args, "--out", tmp / f"{name}-warm"], cache, tmp, f"{name}-w")
            print(_cold_row("again, with that cache", warm))
        cache = tempfile.mkdtemp(dir=tmp, prefix="numba_")
        print(
            "--- after the set-up: python -m mm_drake.studies.precompile into an empty cache, then"
        )
        print("    mm-drake run --trials 3 --out DIR")
        wall, cpu, out = _timed_subprocess(
            [sys.executable, "-m", "mm_drake.studies.precompile"],
            env={**os.environ, "NUMBA_CACHE_DIR": cache},
        )
        print(f"    precompile: {wall:.1f} s wall, {cpu:.1f} s CPU")
        for line in out.splitlines():
            print(f"      {line}")
        first = _probe_run(["run", "--trials", "3", "--out", tmp / "first"], cache, tmp, "first")
        print(_cold_row("the first run", first))
