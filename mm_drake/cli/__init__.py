"""The `mm-drake` command: run the repeated-trial experiment, draw its figures, measure the
paper's claims, run sweeps, print the README's tables and diagrams, list and resolve configs.

Exit codes (mm_drake.core.exits.EXIT_CODES): 0 done; 2 bad input (config, option, sweep file,
results directory); 3 a trial diverged; 4 the results could not be written (a full disk, no
permission); 130 interrupted (Ctrl-C or SIGTERM: a run stops once the current trial is on disk,
at once on a second signal). Finished trials are always on disk.
"""

from __future__ import annotations

import signal
import sys

from ..core.exits import (
    EXIT_BAD_INPUT,
    EXIT_CODES,
    EXIT_DIVERGED,
    EXIT_INTERRUPTED,
    EXIT_WRITE_FAILED,
)
from .parser import parser
from .signals import Interrupted, on_sigterm

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_CODES",
    "EXIT_DIVERGED",
    "EXIT_INTERRUPTED",
    "EXIT_WRITE_FAILED",
    "main",
    "parser",
]


def main(argv=None) -> int:
    """The command; returns its exit code (EXIT_CODES), --help and --version included."""
    try:
        args = parser().parse_args(argv)
    except SystemExit as stop:  # --help, --version, an option's error (one line, code 2)
        return stop.code if isinstance(stop.code, int) else 0
    from ..config.schema import ConfigError
    from ..experiment.cluster import SweepError
    from ..experiment.results import ResultsError
    from ..studies.run import TrialDiverged

    previous = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        return args.func(args)
    except (ConfigError, ResultsError, FileNotFoundError) as error:
        print(f"mm-drake: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SweepError as error:  # the cluster: its own exit codes (mm_drake.core.exits)
        print(f"mm-drake: error: {error}", file=sys.stderr)
        return error.code
    except TrialDiverged as error:
        kept = f"; its log up to the stop: {error.log_path}" if error.log_path else ""
        print(
            f"mm-drake: {error}; the finished trials are in {getattr(args, 'out', '')}{kept}",
            file=sys.stderr,
        )
        return EXIT_DIVERGED
    except OSError as error:  # after FileNotFoundError (bad input): a full disk, no permission
        where = f"{error.filename}: " if error.filename else ""
        out = getattr(args, "out", None)
        kept = (
            f"; the trials finished before it are in {out}; continue with --resume" if out else ""
        )
        print(
            f"mm-drake: error: cannot write {where}{error.strerror or error}{kept}",
            file=sys.stderr,
        )
        return EXIT_WRITE_FAILED
    except (KeyboardInterrupt, Interrupted):
        print(
            f"mm-drake: interrupted; the finished trials are in {getattr(args, 'out', '')}; "
            "continue with --resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)
