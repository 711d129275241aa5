"""Compiles the kernels that the shipped teams' runs use into numba's on-disk cache, so that a
fresh clone's first `mm-drake run` loads them instead of compiling them (about 30 s of CPU for the
paper's pair, 20 s for a planar team, 10 s for the spatial pair on this project's machine).

    python -m mm_drake.studies.precompile            # only when the cache is missing or stale
    python -m mm_drake.studies.precompile --force    # run the warm-up anyway

scripts/setup.sh runs the first form. It returns at once when the stamp beside the cache
(mm_drake-precompiled.json in kernel_cache.cache_directory()) records this source's
KERNEL_DIGEST, numba's and Python's versions; else it runs, for each team kind (WARM_CONFIGS), what
`mm-drake run --trials 1` runs (the experiment, claims.md and the figures, into a temporary
directory) with a trial of a few steps, then writes the stamp. The cache itself is numba's:
kernel_cache stamps every entry with the digest of the kernel modules, so an edit recompiles.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import platform
import sys
import tempfile
import time
from importlib.metadata import version

from ..core.kernel_cache import KERNEL_DIGEST, cache_directory

# one config per team kind: the paper's pair (Appendix G) with the network, a planar team from
# a description, the spatial pair (MultibodyPlant)
WARM_CONFIGS = ("working", "three-arms", "spatial-pair")
STAMP_NAME = "mm_drake-precompiled.json"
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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mm_drake.studies.precompile", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--force", action="store_true", help="run even when the cache is fresh")
    args = parser.parse_args(argv)
    if not args.force and is_fresh():
        print(f"precompile: the kernel cache is fresh ({stamp_path()})")
        return 0
    total, cpu = time.perf_counter(), time.process_time()
    with tempfile.TemporaryDirectory(prefix="mm_drake_precompile_") as tmp:
        for name in WARM_CONFIGS:
            started, started_cpu = time.perf_counter(), time.process_time()
            warm(name, pathlib.Path(tmp) / name)
            print(
                f"precompile: {name}: {time.perf_counter() - started:.1f} s "
                f"({time.process_time() - started_cpu:.1f} s CPU)",
                flush=True,
            )
    stamp_path().write_text(json.dumps(stamp(), indent=1) + "\n")
    print(
        f"precompile: the kernels of {', '.join(WARM_CONFIGS)} cached in {cache_directory()} "
        f"in {time.perf_counter() - total:.1f} s ({time.process_time() - cpu:.1f} s CPU)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
