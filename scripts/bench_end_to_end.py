"""--end-to-end: the whole `mm-drake run` against the plain numpy loop, and its phases
(scripts/benchmark.py runs it; prints figures, asserts nothing)."""

from __future__ import annotations

import os
import pathlib
import re
import resource
import subprocess
import sys
import tempfile
import time
from unittest import mock

import numpy as np

from mm_drake.config import load_config
from mm_drake.experiment.results import ResultsDirectory
from mm_drake.experiment.trial_loop import run_trials
from mm_drake.studies.run import TrialRunner

# ---------------------------------------------------------------- --end-to-end


class _Stopwatch:
    """Wraps methods of a class to add their wall and CPU times to a named phase while in
    use."""

    def __init__(self):
        self.totals: dict[str, float] = {}
        self.cpu: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self._patches = []

    def wrap(self, owner, method: str, phase: str) -> None:
        original = getattr(owner, method)

        def timed(*args, **kwargs):
            started, cpu = time.perf_counter(), time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                self.totals[phase] = self.totals.get(phase, 0.0) + time.perf_counter() - started
                self.cpu[phase] = self.cpu.get(phase, 0.0) + time.process_time() - cpu
                self.calls[phase] = self.calls.get(phase, 0) + 1

        self._patches.append(mock.patch.object(owner, method, timed))

    def __enter__(self):
        for patch in self._patches:
            patch.start()
        return self

    def __exit__(self, *exc):
        for patch in self._patches:
            patch.stop()


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed_subprocess(command, repeat: int = 1, env=None) -> tuple[float, float, str]:
    """(the smallest wall time over `repeat` runs in s, the CPU time of that run in s, the last
    run's stdout); raises on a non-zero exit with the command's stderr."""
    best, best_cpu, out = float("inf"), 0.0, ""
    for _ in range(repeat):
        started, cpu = time.perf_counter(), _children_cpu()
        done = subprocess.run(command, check=False, capture_output=True, text=True, env=env)
        wall = time.perf_counter() - started
        if wall < best:
            best, best_cpu = wall, _children_cpu() - cpu
        if done.returncode:
            raise SystemExit(
                f"benchmark: {' '.join(map(str, command))} exited "
                f"{done.returncode}: {done.stderr.strip()}"
            )
        out = done.stdout
    return best, best_cpu, out


# What the CLI's `run` imports before its first trial (mm_drake.cli, then in _run config and
# trials), timed inside a fresh interpreter.
_IMPORTS = (
    "import time; t = time.perf_counter(); import mm_drake.cli; "
    "from mm_drake.config.schema import load_config; from mm_drake.studies.run import "
    "run_experiment; "
    "print(time.perf_counter() - t)"
)


def end_to_end(overrides, trials: int) -> None:
    from mm_drake.testing.numpy_loop import run_numpy_loop

    python = sys.executable
    command = pathlib.Path(python).with_name("mm-drake")
    sets = [item for o in overrides for item in ("--set", o)]
    print(
        f"--- end to end: mm-drake run --config working --trials {trials} {' '.join(sets)}".rstrip()
    )
    print(
        f"    load average (1, 5, 15 min) {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
        f"on {os.cpu_count()} cores (a shared machine: other jobs change these figures)"
    )
    with tempfile.TemporaryDirectory(prefix="mm_drake_benchmark_") as tmp:
        tmp = pathlib.Path(tmp)
        # the real command, as a user runs it
        wall, wall_cpu, out = _timed_subprocess(
            [
                command,
                "run",
                "--config",
                "working",
                "--trials",
                str(trials),
                "--out",
                tmp / "cli",
                *sets,
            ]
        )
        found = re.search(r"([\d.]+) s of trials", out)
        own = f"; it reports {found.group(1)} s of trials" if found else ""
        print(f"    the command: {wall:.2f} s wall ({wall_cpu:.2f} s CPU{own})")

        # its phases, in this process, in the CLI's order
        interpreter = _timed_subprocess([python, "-c", "pass"], repeat=3)[0]
        imports = min(float(_timed_subprocess([python, "-c", _IMPORTS])[2]) for _ in range(3))
        out_dir = tmp / "phases"
        started = time.perf_counter()
        config = load_config("working", [*overrides, f"trials={trials}"])
        configured = time.perf_counter() - started
        watch = _Stopwatch()
        watch.wrap(ResultsDirectory, "start", "results")
        watch.wrap(TrialRunner, "__init__", "build")
        watch.wrap(TrialRunner, "run_trial", "trials")
        watch.wrap(ResultsDirectory, "record", "results")
        started = time.perf_counter()
        with watch:
            rows = run_trials(config, out_dir, progress=lambda row, total: None)
        experiment = time.perf_counter() - started
        figures_imported = "matplotlib" in sys.modules
        started = time.perf_counter()
        from mm_drake.report.claims import report

        (out_dir / "claims.md").write_text(report(out_dir) + "\n")
        claims = time.perf_counter() - started
        started = time.perf_counter()
        from mm_drake.report import animation
        from mm_drake.report.figures import make_figures

        drawing = _Stopwatch()  # make_figures imports animate_trial when it animates
        drawing.wrap(animation, "animate_trial", "animations")
        with drawing:
            written = make_figures(out_dir, animate=True)
        figures = time.perf_counter() - started
        animations = drawing.totals.get("animations", 0.0)

        # the plain numpy loop, the same trials
        cpu = time.process_time()
        numpy = run_numpy_loop(config, trials)
        numpy_cpu = time.process_time() - cpu

    t = watch.totals
    simulated = t["trials"]
    rest = experiment - t["build"] - simulated - t["results"]
    startup = interpreter + imports + configured + t["build"]
    phases = startup + simulated + t["results"] + rest + claims + figures
    print(
        f"    phases (in process): start-up {startup:.2f} s (interpreter {interpreter:.2f}, "
        f"imports {imports:.2f}, load_config {configured:.3f}, build {t['build']:.2f}); "
        f"trials {simulated:.2f} s ({watch.cpu['trials']:.2f} s CPU; "
        f"{simulated / trials:.3f} s each, {len(rows)} run); "
        f"writing results {t['results']:.3f} s ({watch.calls['results'] - 1} records); "
        f"metrics and bookkeeping {rest:.3f} s; "
        f"claims {claims:.2f} s; figures {figures:.2f} s ({len(written)} files, of which "
        f"{drawing.calls.get('animations', 0)} animations {animations:.2f} s"
        f"{'' if figures_imported else '; the import of matplotlib included'}); "
        f"sum {phases:.2f} s"
    )
    per_trial = np.array([r["wall_time"] for r in numpy.rows])
    print(
        f"    plain numpy loop (RK4 at {1e3 * config.simulation.step:g} ms): "
        f"{numpy.wall_time:.2f} s for {trials} trials ({numpy_cpu:.2f} s CPU; "
        f"{np.median(per_trial):.3f} s per trial, "
        f"median; 250 trials ~ {250 * np.median(per_trial):.0f} s); last mu "
        f"{numpy.rows[-1]['mu']:.4f} (diagram {rows[-1]['mu']:.4f})"
    )
    print(
        f"    ratio numpy loop / the command {numpy.wall_time / wall:.2f} wall, "
        f"{numpy_cpu / wall_cpu:.2f} CPU; numpy loop / the diagram's trials alone "
        f"{numpy.wall_time / simulated:.2f} wall, {numpy_cpu / watch.cpu['trials']:.2f} CPU"
    )
