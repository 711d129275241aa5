"""The `mm-drake` command: run the repeated-trial experiment, draw its figures, measure the
paper's claims, run sweeps, print the README's tables and diagrams.

Exit codes: 0 done; 2 bad input (config, option, results directory); 3 a trial diverged;
130 interrupted (Ctrl-C or SIGTERM: a run stops once the current trial is on disk, at once on a
second signal). Finished trials are always on disk.
"""
from __future__ import annotations

import argparse
import math
import pathlib
import signal
import sys

EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line, exit 2 (the usage is in --help)."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _positive(kind):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}") from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}")
        return value
    return parse


class _Interrupted(BaseException):
    """Like KeyboardInterrupt, not an Exception: a trial's error handling must not catch it."""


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


def _check_out(path: pathlib.Path) -> None:
    """--out must be a directory or a path where one can be made: not a file, not under one."""
    from .results import ResultsError
    for where in (path, *path.parents):
        if where.exists():
            if not where.is_dir():
                raise ResultsError(f"--out: {where} is a file, not a directory"
                                   + ("" if where == path else f" (in {path})"))
            return


def _run(args) -> int:
    from .config import load_config
    from .trials import run_experiment
    _check_out(args.out)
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
    from .sweep_figures import sweep_figures
    _check_out(args.out)
    results, summary = run_sweep(args.file, args.out, workers=args.workers,
                                 scheduler=args.scheduler)
    print(f"wrote {args.out / 'summary.csv'} and {args.out / 'sweep.csv'}")
    for path in sweep_figures(args.out, results, summary):
        print(f"wrote {path}")
    return 0


def _table(args) -> int:
    from .tables import TABLES
    print(TABLES[args.kind](args.dirs))
    return 0


def _diagram(args) -> int:
    from .config import load_config
    from .diagram import build_diagram
    from .graphviz import write_graphviz
    from .open_loop import build_open_loop_diagram
    _check_out(args.out)
    config = load_config(args.config)
    written = write_graphviz(build_diagram(config), args.out / "closed_loop", max_depth=1)
    written += write_graphviz(build_open_loop_diagram(), args.out / "plant")
    for path in written:
        print(f"wrote {path}")
    return 0


def _sensitivity(args) -> int:
    import numpy as np
    from .config import load_config
    from .sensitivity import control_error_sensitivity
    D, _, _ = control_error_sensitivity(load_config(args.config), args.eps)
    np.set_printoptions(precision=3, suppress=True)
    print("D = d(Delta_v)/dv averaged over the trial (t >= 0.1 s):")
    print(D)
    print("eigenvalues of D:", np.sort_complex(np.linalg.eigvals(D)))
    print("eigenvalues of (D + D^T)/2:", np.linalg.eigvalsh(0.5 * (D + D.T)))
    return 0


def _claims(args) -> int:
    from .claims import report
    print(report(args.dir))
    return 0


def parser() -> argparse.ArgumentParser:
    from .config import named_configs
    p = _Parser(prog="mm-drake", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the repeated-trial experiment")
    run.add_argument("--config", default="working",
                     help=f"a named config ({', '.join(named_configs())}) or a YAML file "
                          "(default: working)")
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
    sweep.add_argument("--workers", type=_positive(int), help="local worker processes (default: "
                       "the file's `workers`, else 2)")
    sweep.add_argument("--scheduler", help="address of a running Dask scheduler to use "
                       "instead of a local cluster, e.g. tcp://10.0.0.5:8786")
    sweep.set_defaults(func=_sweep)
    table = sub.add_parser("table", help="print a README table (markdown) from results "
                           "directories")
    table.add_argument("kind", choices=("claims", "comparison", "ambition"),
                       help="claims: the paper's claims per run directory; comparison and "
                            "ambition: a sweep's summary (its --out directory)")
    table.add_argument("dirs", nargs="+", type=pathlib.Path, metavar="DIR")
    table.set_defaults(func=_table)
    diagram = sub.add_parser("diagram", help="write the graphviz (.dot, and .svg where graphviz "
                             "is installed) of the closed loop and of the plant alone")
    diagram.add_argument("--config", default="working", help="config of the closed loop "
                         "(default: working)")
    diagram.add_argument("--out", type=pathlib.Path, default=pathlib.Path("diagrams"),
                         help="folder (default: diagrams)")
    diagram.set_defaults(func=_diagram)
    sensitivity = sub.add_parser("sensitivity", help="measure D = d(Delta_v)/dv of the closed "
                                 "loop with constant v probes (README, the ambition)")
    sensitivity.add_argument("--config", default="no-compensator")
    sensitivity.add_argument("--eps", type=_positive(float), default=0.05,
                             help="size of the constant v probe")
    sensitivity.set_defaults(func=_sensitivity)
    return p


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    from .config import ConfigError
    from .results import ResultsError
    from .trials import TrialDiverged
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
