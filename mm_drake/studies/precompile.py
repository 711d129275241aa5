"""Compiles the kernels that the shipped teams' runs use into numba's on-disk cache, so that a
fresh clone's first `mm-drake run` loads them instead of compiling them (one after the other on
this project's 2-core machine: 36 s of CPU for the paper's pair, 27 s for a planar team, 46 s for
the spatial pair).

    python -m mm_drake.studies.precompile              # only when the cache is missing or stale
    python -m mm_drake.studies.precompile --force      # run the warm-up anyway
    python -m mm_drake.studies.precompile --workers 1  # one team kind after the other

scripts/setup.sh runs the first form. It returns at once when the stamp beside the cache
(mm_drake-precompiled-pyXY.json in kernel_cache.cache_directory()) records this source's
KERNEL_DIGEST, numba's and Python's versions; else it runs, for each team kind (WARM_CONFIGS), what
`mm-drake run --trials 1` runs (the experiment, claims.md and the figures, into a temporary
directory) with a trial of a few steps, then writes the stamp.

The kinds warm up in `--workers` fresh processes at once (default: one per core, at most one per
kind): on the 2-core machine 73 s wall against 110 s in one process (the spatial pair alone in
one process, the planar kinds in the other). Their saves into the cache take turns
(kernel_cache's lock): two processes that compile a shared kernel save its entry twice, and
two overloads of one kernel keep a data file each. A warm-up in one process afterwards loads
every kernel and compiles none. The cache itself is numba's: kernel_cache stamps every entry
with the digest of the kernel modules, so an edit recompiles.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import multiprocessing
import os
import pathlib
import platform
import sys
import tempfile
import time
from importlib.metadata import version

from ..core.kernel_cache import KERNEL_DIGEST, cache_directory

# one config per team kind, in the order one process warms them: the paper's pair (Appendix G)
# with the network, a planar team from a description, the spatial pair (MultibodyPlant; after a
# planar kind in the same process it reuses the shared kernels compiled there)
WARM_CONFIGS = ("working", "three-arms", "spatial-pair")
# the order the workers of a parallel warm-up take them in, the longest alone first: on 2 cores
# spatial-pair in one process (about 70 s), the planar kinds after one another in the other
LONGEST_FIRST = ("spatial-pair", "working", "three-arms")


# one stamp per Python version: two lanes (3.11, 3.12) share the package's cache folder, in which
# numba keeps each version's files apart, and each lane's set-up keeps its own stamp fresh
def stamp_name(version=sys.version_info) -> str:
    """The stamp's file name for a Python version (major, minor, ...)."""
    return f"mm_drake-precompiled-py{version[0]}{version[1]}.json"


STAMP_NAME = stamp_name()
WARM_OVERRIDES = ("trials=1", "simulation.trial_duration=0.05", "simulation.publish_period=0.01")


def stamp() -> dict:
    """What the cache must have been filled for."""
    return {
        "kernel_digest": KERNEL_DIGEST,
        "numba": version("numba"),
        "python": platform.python_version(),
        "configs": list(WARM_CONFIGS),
    }


def stamp_path() -> pathlib.Path:
    return cache_directory() / STAMP_NAME


def is_fresh() -> bool:
    try:
        return json.loads(stamp_path().read_text()) == stamp()
    except (OSError, ValueError):
        return False


def warm(name: str, out_dir: pathlib.Path) -> None:
    """What `mm-drake run --config name --trials 1` runs, with a trial of a few steps."""
    from ..config.schema import load_config
    from ..report.claims import report
    from ..report.figures import make_figures
    from .run import run_experiment

    config = load_config(name, list(WARM_OVERRIDES))
    run_experiment(config, out_dir, progress=lambda row, total: None)
    (out_dir / "claims.md").write_text(report(out_dir) + "\n")
    make_figures(out_dir, animate=False)


def _warm_timed(name: str, out_dir: pathlib.Path) -> tuple[str, float, float]:
    """(name, wall s, CPU s of this process) of warm(name, out_dir)."""
    started, started_cpu = time.perf_counter(), time.process_time()
    warm(name, out_dir)
    return name, time.perf_counter() - started, time.process_time() - started_cpu


def default_workers() -> int:
    """One process per core this process may use, at most one per team kind."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(cores or 1, len(WARM_CONFIGS)))


def warm_all(folder: pathlib.Path, workers: int, executor=None) -> float:
    """Warms every kind of WARM_CONFIGS into folder/NAME, in this process (workers 1) or in
    `workers` fresh processes (`executor`: a concurrent.futures executor to use instead), and
    prints each kind's time as it ends; returns the CPU s of the processes that warmed. A
    failed warm-up raises (after the others have ended)."""
    if workers == 1 and executor is None:
        cpu = 0.0
        for name in WARM_CONFIGS:
            cpu += _report(*_warm_timed(name, folder / name))
        return cpu
    if executor is None:  # fresh interpreters: nothing of this one (a fork's locks) is shared
        executor = concurrent.futures.ProcessPoolExecutor(
            workers, mp_context=multiprocessing.get_context("spawn")
        )
    with executor:
        futures = [executor.submit(_warm_timed, name, folder / name) for name in LONGEST_FIRST]
        cpu = 0.0
        for future in concurrent.futures.as_completed(futures):
            cpu += _report(*future.result())
    return cpu


def _report(name: str, wall: float, cpu: float) -> float:
    print(f"precompile: {name}: {wall:.1f} s ({cpu:.1f} s CPU)", flush=True)
    return cpu


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mm_drake.studies.precompile", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--force", action="store_true", help="run even when the cache is fresh")
    parser.add_argument(
        "--workers",
        type=int,
        default=default_workers(),
        help="team kinds warmed at once, each in a fresh process (default: one per core, at "
        f"most {len(WARM_CONFIGS)}); 1: one after the other in this process",
    )
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers: {args.workers} is not allowed; a whole number >= 1")
    workers = min(args.workers, len(WARM_CONFIGS))  # one kind a process at most
    if not args.force and is_fresh():
        print(f"precompile: the kernel cache is fresh ({stamp_path()})")
        return 0
    total = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mm_drake_precompile_") as tmp:
        cpu = warm_all(pathlib.Path(tmp), workers)
    stamp_path().write_text(json.dumps(stamp(), indent=1) + "\n")
    processes = f"{workers} processes" if workers > 1 else "one process"
    print(
        f"precompile: the kernels of {', '.join(WARM_CONFIGS)} cached in {cache_directory()} "
        f"in {time.perf_counter() - total:.1f} s ({cpu:.1f} s CPU in {processes})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
