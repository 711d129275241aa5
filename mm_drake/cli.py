"""The `mm-drake` command: run the repeated-trial experiment, draw its figures.

Exit codes: 0 done; 2 bad input (config, option, results directory); 3 a trial diverged;
130 interrupted (Ctrl-C or SIGTERM: a run stops once the current trial is on disk, at once on a
second signal). Finished trials are always on disk.
"""
from __future__ import annotations

import argparse
import pathlib
import signal
import sys

EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3
EXIT_INTERRUPTED = 130


class _Interrupted(Exception):
    pass


def _on_sigterm(signum, frame):
    raise _Interrupted()


class _StopAfterTrial:
    """The SIGINT / SIGTERM handler while trials run: the first signal asks to stop once the
    current trial is on disk (an exception raised at an arbitrary point inside Drake's Python
    callbacks can surface as an unrelated TypeError from pybind's argument conversion); a
    second one stops at once."""

    def __init__(self):
        self.requested = False

    def __call__(self, signum, frame):
        if self.requested:
            raise _Interrupted()
        self.requested = True

    def check(self) -> None:
        if self.requested:
            raise _Interrupted()


def _progress(row, total):
    print(f"trial {row['trial']:4d}/{total}  mu {row['mu']:.4f}  position {row['position_error']:.5f}"
          f"  force {row['force_error']:.4f}  dTheta {row['max_weight_change']:.2e}"
          f"  ({row['wall_time']:.2f} s)", flush=True)


def _run(args) -> int:
    from .config import load_config
    from .trials import run_experiment
    overrides = list(args.set)
    if args.trials is not None:
        overrides.append(f"trials={args.trials}")
    if args.seed is not None:
        overrides.append(f"network.seed={args.seed}")
    config = load_config(args.config, overrides)
    print(f"mm-drake: {args.config}, {config.trials} trials -> {args.out}", flush=True)
    stop = _StopAfterTrial()
    live = None
    if args.meshcat:  # a Meshcat server for the run; each finished trial is replayed there
        from .meshcat_scene import LiveView
        live = LiveView()
        print(f"mm-drake: live view (Meshcat) at {live.url}", flush=True)

    def progress(row, total):  # called once each trial is on disk
        if not args.quiet:
            _progress(row, total)
        stop.check()
    handled = (signal.SIGINT, signal.SIGTERM)
    previous = [signal.signal(number, stop) for number in handled]
    try:
        rows = run_experiment(config, args.out, resume=args.resume, progress=progress,
                              on_log=live.offer if live else None)
        if live:
            live.finish()
    finally:
        for number, handler in zip(handled, previous):
            signal.signal(number, handler)
    if rows:
        print(f"mm-drake: done, trial {rows[-1]['trial']} mu {rows[-1]['mu']:.4f}; "
              f"{sum(r['wall_time'] for r in rows):.1f} s of trials")
    from .claims import report
    text = report(args.out)
    (args.out / "claims.md").write_text(text + "\n")
    print(text)
    if not args.no_figures:
        from .figures import make_figures
        for path in make_figures(args.out, animate=not args.no_animation):
            print(f"wrote {path}")
    if live:
        live.wait()
    return 0


def _figures(args) -> int:
    from .figures import make_figures
    for path in make_figures(args.dir, animate=not args.no_animation):
        print(f"wrote {path}")
    return 0


def _sweep(args) -> int:
    from .sweep import run_sweep
    run_sweep(args.file, args.out, workers=args.workers, scheduler=args.scheduler)
    print(f"wrote {args.out / 'summary.csv'} and {args.out / 'sweep.csv'}")
    return 0


def _claims(args) -> int:
    from .claims import report
    print(report(args.dir))
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mm-drake", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the repeated-trial experiment")
    run.add_argument("--config", default="working",
                     help="a named config (paper, working, no-compensator, exact-model) or a "
                          "YAML file (default: working)")
    run.add_argument("--trials", type=int, help="number of trials (overrides the config)")
    run.add_argument("--seed", type=int, help="network seed (overrides network.seed)")
    run.add_argument("--out", required=True, type=pathlib.Path, help="results directory")
    run.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                     help="override a config field (repeatable), e.g. network.learning_rate=1e-4")
    run.add_argument("--resume", action="store_true",
                     help="continue the run in --out from its last finished trial")
    run.add_argument("--no-figures", action="store_true", help="skip the figures at the end")
    run.add_argument("--no-animation", action="store_true",
                     help="skip the animations (GIFs and Meshcat recordings)")
    run.add_argument("--meshcat", action="store_true",
                     help="a live view: a Meshcat server on localhost, its address printed, "
                          "where each finished trial is replayed")
    run.add_argument("--quiet", action="store_true", help="no per-trial progress lines")
    run.set_defaults(func=_run)
    fig = sub.add_parser("figures", help="draw the paper's figures from a results directory")
    fig.add_argument("dir", type=pathlib.Path)
    fig.add_argument("--no-animation", action="store_true",
                     help="skip the animations (GIFs and Meshcat recordings)")
    fig.set_defaults(func=_figures)
    claims = sub.add_parser("claims", help="measure the paper's claims on a results directory")
    claims.add_argument("dir", type=pathlib.Path)
    claims.set_defaults(func=_claims)
    sweep = sub.add_parser("sweep", help="run a sweep file's configs in parallel on Dask")
    sweep.add_argument("file", type=pathlib.Path, help="the sweep YAML (see mm_drake.sweep)")
    sweep.add_argument("--out", required=True, type=pathlib.Path, help="results directory")
    sweep.add_argument("--workers", type=int, help="local worker processes (default: the "
                       "file's `workers`, else 2)")
    sweep.add_argument("--scheduler", help="address of a running Dask scheduler to use "
                       "instead of a local cluster, e.g. tcp://10.0.0.5:8786")
    sweep.set_defaults(func=_sweep)
    return p


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    from .config import ConfigError
    from .trials import ResultsError, TrialDiverged
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return args.func(args)
    except (ConfigError, ResultsError, FileNotFoundError) as error:
        print(f"mm-drake: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except TrialDiverged as error:
        print(f"mm-drake: {error}; the finished trials are in {getattr(args, 'out', '')}",
              file=sys.stderr)
        return EXIT_DIVERGED
    except (KeyboardInterrupt, _Interrupted):
        print(f"mm-drake: interrupted; the finished trials are in {getattr(args, 'out', '')}; "
              "continue with --resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
