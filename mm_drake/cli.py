"""The `mm-drake` command: run the repeated-trial experiment, draw its figures, measure the
paper's claims, run sweeps, print the README's tables and diagrams, list and resolve configs.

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

from .exits import (  # noqa: F401
    EXIT_BAD_INPUT,
    EXIT_CODES,
    EXIT_DIVERGED,
    EXIT_INTERRUPTED,
    EXIT_WRITE_FAILED,
    SEEDS,
)

# What each kind of compensator learns, as the progress lines name its change in a trial.
CHANGE_WORDS = {"network": "dTheta", "adaptive": "d(V,W)", "ilc": "dtable", "custom": "dstate"}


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


def _progress(row, total, kind: str = "network"):
    change = (
        f"  {CHANGE_WORDS[kind]} {row['max_weight_change']:.2e}" if kind in CHANGE_WORDS else ""
    )
    print(
        f"trial {row['trial']:4d}/{total}  mu {row['mu']:.4f}"
        f"  position {row['position_error']:.5f}  force {row['force_error']:.4f}{change}"
        f"  ({row['wall_time']:.2f} s)",
        flush=True,
    )


def _overrides(args) -> list[str]:
    """The run's overrides: the named scenario's, then --set, then --trials and --seed."""
    overrides = list(args.set)
    if getattr(args, "trials", None) is not None:
        overrides.append(f"trials={args.trials}")
    if getattr(args, "seed", None) is not None:
        overrides += [f"{key}={args.seed}" for key in SEEDS]
    if getattr(args, "scenario", None):
        from .config import load_config
        from .named_scenarios import scenario_overrides

        sizes = load_config(args.config, overrides).team().sizes
        overrides = scenario_overrides(args.scenario, sizes) + overrides
    return overrides


def _load(args):
    from .config import load_config

    return load_config(args.config, _overrides(args))


def _what(args, config) -> str:
    """The first line's account of the config: where it starts, the scenario, the overrides."""
    from .config import config_origin

    text = config_origin(args.config)
    if getattr(args, "scenario", None):
        text += f", scenario {args.scenario}"
    if args.set:
        text += f", {len(args.set)} --set"
    if getattr(args, "seed", None) is not None:
        text += f", seed {args.seed} ({', '.join(SEEDS)})"
    return f"{text}; compensator: {_compensator_words(config)}"


def _compensator_words(config) -> str:
    kind = config.compensator_kind()
    if kind == "custom":
        return f"custom ({config.baseline.factory})"
    return {
        "network": "the network",
        "ilc": "ILC",
        "adaptive": "Lewis's adaptive network",
        "none": "none (v = 0)",
    }[kind]


def _set_quiet_logging() -> None:
    import logging

    from pydrake.common import configure_logging  # noqa: F401  (sets up drake's logger)

    logging.getLogger("drake").setLevel(logging.WARNING)


def _positive(kind):
    """An argparse type: a number > 0."""

    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}") from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}")
        return value

    return parse


def _check_out(path: pathlib.Path) -> None:
    """--out must be a directory or a path where one can be made: not a file, not under one."""
    from .results import ResultsError

    for where in (path, *path.parents):
        if where.exists():
            if not where.is_dir():
                raise ResultsError(
                    f"--out: {where} is a file, not a directory"
                    + ("" if where == path else f" (in {path})")
                )
            return


def _stand_in_preconditioner(config):
    """--check builds the diagram without the sensitivity probes (they run trials): P = I in
    the shape network.preconditioner asks for; None when it asks for none."""
    sizes = config.team().sizes
    import numpy as np

    P = np.eye(sizes.independent + sizes.constraints)
    return {"none": None, "probe": P, "probe_time": (P[None], 1.0)}[config.network.preconditioner]


def _run(args) -> int:
    from .trials import TrialDiverged, TrialRunner, run_experiment

    _check_out(args.out)
    config = _load(args)
    say = (lambda *a, **k: None) if args.quiet else print
    if args.check:
        runner = TrialRunner(config, preconditioner=_stand_in_preconditioner(config))
        print(
            f"mm-drake: check: config {_what(args, config)}, {config.trials} trials; valid, the "
            f"diagram builds ({len(runner.diagram.GetSystems())} subsystems); nothing run, "
            f"nothing written to {args.out}"
        )
        return 0
    if args.quiet:
        _set_quiet_logging()
    say(f"mm-drake: config {_what(args, config)}; {config.trials} trials -> {args.out}", flush=True)
    stop = _StopAfterTrial()
    live = None
    if args.meshcat:  # a Meshcat server for the run; each finished trial is replayed there
        live = _live_view(config)
        print(f"mm-drake: live view (Meshcat) at {live.url}", flush=True)

    kind = config.compensator_kind()

    def progress(row, total):  # called once each trial is on disk
        if not args.quiet:
            _progress(row, total, kind)
        stop.check()

    handled = (signal.SIGINT, signal.SIGTERM)
    previous = [signal.signal(number, stop) for number in handled]
    diverged = None
    try:
        rows = run_experiment(
            config,
            args.out,
            resume=args.resume,
            progress=progress,
            on_log=live.offer if live else None,
        )
        if live:
            live.finish()
    except TrialDiverged as error:  # keep what finished: claims and figures, then exit 3
        diverged, rows = error, []
    finally:
        for number, handler in zip(handled, previous):
            signal.signal(number, handler)
    if rows:
        say(
            f"mm-drake: done, trial {rows[-1]['trial']} mu {rows[-1]['mu']:.4f}; "
            f"{sum(r['wall_time'] for r in rows):.1f} s of trials"
        )
    from .results import read_trials_csv

    if read_trials_csv(args.out / "trials.csv"):
        from .claims import report

        text = report(args.out)
        (args.out / "claims.md").write_text(text + "\n")
        say(text)
    if not args.no_figures:
        _draw(args.out, args.animation, say)
    if diverged is not None:
        raise diverged
    if live:
        live.wait()
    return 0


def _draw(directory, animate: bool, say=print) -> None:
    from .figures import make_figures

    paths = make_figures(directory, animate=animate)
    folders = sorted({str(path.parent) for path in paths})
    say(
        f"mm-drake: wrote {len(paths)} figure files into {', '.join(folders) or directory}"
        + ("" if animate else " (animations: --animation)")
    )


def _figures(args) -> int:
    from .figures import make_figures

    for path in make_figures(args.dir, animate=args.animation):
        print(f"wrote {path}")
    return 0


def _sweep(args) -> int:
    from .sweep import check_custom_compensators, load_sweep, run_sweep
    from .sweep_figures import sweep_figures

    _check_out(args.out)
    if args.check:
        tasks, spec = load_sweep(args.file)
        check_custom_compensators(tasks)
        for task in tasks:
            print(f"  {task.name}: {task.config} {' '.join(task.overrides)}")
        print(
            f"mm-drake: check: {args.file}: {len(tasks)} tasks, every config valid; nothing "
            f"run, nothing written to {args.out}"
        )
        return 0
    results, summary = run_sweep(
        args.file, args.out, workers=args.workers, scheduler=args.scheduler
    )
    print(f"wrote {args.out / 'summary.csv'} and {args.out / 'sweep.csv'}")
    for path in sweep_figures(args.out, results, summary):
        print(f"wrote {path}")
    return 0


def _table(args) -> int:
    from .tables import TABLES

    print(TABLES[args.kind](args.dirs))
    return 0


def _configs(args) -> int:
    from .config import named_configs
    from .docs import config_summary
    from .named_scenarios import SCENARIOS

    width = max(len(name) for name in named_configs()) + 2
    for name in named_configs():
        comment = config_summary(name)
        default = " [mm-drake run's default]" if name == "working" else ""
        print(f"{name:{width}s}{comment}{default}")
    print(
        "a YAML file of your own: `base: NAME` starts it from one of these; without `base:` "
        "it starts from paper (the defaults)"
    )
    print("scenarios (--scenario NAME): " + ", ".join(SCENARIOS))
    return 0


def _config(args) -> int:
    config = _load(args)
    print(
        f"# mm-drake config {_what(args, config)}\n# resolved, every field; loadable "
        "with --config FILE\n" + config.to_yaml(),
        end="",
    )
    return 0


# ---- mm-drake pose (mm_drake.start_pose)


def _pose(args) -> int:
    from .description import DescriptionError
    from .kinematics import PoseError
    from .spatial_description import PoseDescription, is_spatial
    from .start_pose import find_pose
    from .team import load_team

    if not is_spatial(args.description):
        raise DescriptionError(
            f"pose: {args.description!r} is not a spatial description (kind: spatial); "
            "the pose search is for arms from model files"
        )
    team = load_team(args.description)
    pose = PoseDescription(xyz=list(args.xyz), rpy_deg=list(args.rpy_deg))
    if args.check:
        print(
            f"mm-drake: check: {args.description}: {team.sizes.joints} joints, "
            f"{team.sizes.constraints} constraints, {team.sizes.independent} independent; "
            "valid; nothing searched"
        )
        return 0
    try:
        found = find_pose(team, pose, starts=args.starts, seed=args.seed)
    except PoseError as error:
        raise DescriptionError(f"pose: {error}") from None
    header = (
        f"mm-drake pose {args.description} --xyz {' '.join(f'{x:g}' for x in args.xyz)} "
        f"--rpy-deg {' '.join(f'{x:g}' for x in args.rpy_deg)}"
    )
    print(found.yaml(header), end="")
    return 0


def _pose_parser(sub) -> None:
    pose = sub.add_parser(
        "pose",
        help="find joint angles closing a spatial team's chain with the object at a pose "
        "(Drake's InverseKinematics), printed as YAML to paste",
    )
    pose.add_argument("description", metavar="DESCRIPTION", help="a spatial description")
    pose.add_argument(
        "--xyz",
        type=float,
        nargs=3,
        default=[0.0, 0.0, 0.5],
        metavar="M",
        help="the object frame's origin in the world (m; default 0 0 0.5)",
    )
    pose.add_argument(
        "--rpy-deg",
        type=float,
        nargs=3,
        default=[0.0, 0.0, 0.0],
        metavar="DEG",
        help="its roll, pitch, yaw about the world's x, y, z (deg; default 0 0 0)",
    )
    pose.add_argument("--starts", type=_positive(int), default=40, help="solves (default 40)")
    pose.add_argument("--seed", type=int, default=0, help="of the random starts (default 0)")
    pose.add_argument("--check", action="store_true", help="check the description only")
    pose.set_defaults(func=_pose)


def _docs(args) -> int:
    from .docs import reference

    print(reference(), end="")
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


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (and exit code 2)."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("mm_drake")
    except PackageNotFoundError:
        return "unknown (not installed)"


def _config_options(command, default: str, seed: bool = True) -> None:
    from .config import named_configs
    from .named_scenarios import SCENARIOS

    command.add_argument(
        "--config",
        default=default,
        help=f"a named config ({', '.join(named_configs())}; `mm-drake "
        f"configs` lists them) or a YAML file, which may start from one "
        f"with `base: NAME` (without: from paper) (default: {default})",
    )
    command.add_argument(
        "--scenario",
        choices=list(SCENARIOS),
        metavar="NAME",
        help=f"a named robustness scenario ({', '.join(SCENARIOS)}), applied before --set",
    )
    command.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a config field (repeatable), e.g. network.learning_rate=1e-4",
    )
    command.add_argument("--trials", type=int, help="number of trials (overrides the config)")
    if seed:
        command.add_argument(
            "--seed", type=int, help=f"seed of every random part: sets {', '.join(SEEDS)}"
        )


def parser() -> argparse.ArgumentParser:
    first = __doc__.split("\n\n")[0].replace("\n", " ")
    p = _Parser(
        prog="mm-drake",
        description=first,
        epilog=EXIT_CODES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"mm-drake {_version()}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser(
        "run",
        help="run the repeated-trial experiment",
        epilog=EXIT_CODES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _config_options(run, "working")
    run.add_argument("--out", required=True, type=pathlib.Path, help="results directory")
    run.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in --out from its last finished trial",
    )
    run.add_argument(
        "--check",
        action="store_true",
        help="load and validate the config and build the diagram, then stop: "
        "nothing is simulated or written",
    )
    run.add_argument("--no-figures", action="store_true", help="skip the figures at the end")
    animation = run.add_mutually_exclusive_group()
    animation.add_argument(
        "--animation",
        action="store_true",
        help="also the animations: GIFs of the first and last logged trial "
        "and a Meshcat recording of every logged trial (~3 s)",
    )
    animation.add_argument(
        "--no-animation", action="store_true", help="no animations (the default)"
    )
    run.add_argument(
        "--meshcat",
        action="store_true",
        help="a live view: a Meshcat server on localhost, its address printed, "
        "where each finished trial is replayed",
    )
    run.add_argument(
        "--quiet", action="store_true", help="print nothing but errors (and --meshcat's address)"
    )
    run.set_defaults(func=_run)
    fig = sub.add_parser("figures", help="draw the paper's figures from a results directory")
    fig.add_argument("dir", type=pathlib.Path)
    animation = fig.add_mutually_exclusive_group()
    animation.add_argument(
        "--animation", action="store_true", help="also the animations (GIFs and Meshcat recordings)"
    )
    animation.add_argument(
        "--no-animation", action="store_true", help="no animations (the default)"
    )
    fig.set_defaults(func=_figures)
    claims = sub.add_parser("claims", help="measure the paper's claims on a results directory")
    claims.add_argument("dir", type=pathlib.Path)
    claims.set_defaults(func=_claims)
    sweep = sub.add_parser("sweep", help="run a sweep file's configs in parallel on Dask")
    sweep.add_argument(
        "file", type=pathlib.Path, help="the sweep YAML (mm_drake/REFERENCE.md, the sweep file)"
    )
    sweep.add_argument("--out", required=True, type=pathlib.Path, help="results directory")
    sweep.add_argument(
        "--workers",
        type=_positive(int),
        help="local worker processes (default: the file's `workers`, else 2)",
    )
    sweep.add_argument(
        "--scheduler",
        help="address of a running Dask scheduler to use "
        "instead of a local cluster, e.g. tcp://10.0.0.5:8786",
    )
    sweep.add_argument(
        "--check",
        action="store_true",
        help="load the sweep file and validate every task's config, then stop",
    )
    sweep.set_defaults(func=_sweep)
    table = sub.add_parser("table", help="print a README table (markdown) from results directories")
    table.add_argument(
        "kind",
        choices=("claims", "comparison", "ambition"),
        help="claims: the paper's claims per run directory; comparison and "
        "ambition: a sweep's summary (its --out directory)",
    )
    table.add_argument("dirs", nargs="+", type=pathlib.Path, metavar="DIR")
    table.set_defaults(func=_table)
    diagram = sub.add_parser(
        "diagram",
        help="write the graphviz (.dot, and .svg where graphviz "
        "is installed) of the closed loop and of the plant alone",
    )
    diagram.add_argument(
        "--config", default="working", help="config of the closed loop (default: working)"
    )
    diagram.add_argument(
        "--out",
        type=pathlib.Path,
        default=pathlib.Path("diagrams"),
        help="folder (default: diagrams)",
    )
    diagram.set_defaults(func=_diagram)
    sensitivity = sub.add_parser(
        "sensitivity",
        help="measure D = d(Delta_v)/dv of the closed "
        "loop with constant v probes (README, the ambition)",
    )
    sensitivity.add_argument("--config", default="no-compensator")
    sensitivity.add_argument(
        "--eps", type=_positive(float), default=0.05, help="size of the constant v probe"
    )
    sensitivity.set_defaults(func=_sensitivity)
    configs = sub.add_parser("configs", help="list the named configs, one line each")
    configs.set_defaults(func=_configs)
    config = sub.add_parser(
        "config",
        help="print a config resolved (its bases, the scenario, --set), as YAML, without running",
    )
    config.add_argument("config", metavar="NAME_OR_YAML", help="a named config or a YAML file")
    _config_options_without_config(config)
    config.set_defaults(func=_config)
    docs = sub.add_parser(
        "docs",
        help="print the reference (every config field, the sweep file, "
        "the results directory, your own compensator) as markdown: "
        "mm_drake/REFERENCE.md",
    )
    docs.set_defaults(func=_docs)
    _pose_parser(sub)
    return p


def _config_options_without_config(command) -> None:
    from .named_scenarios import SCENARIOS

    command.add_argument(
        "--scenario",
        choices=list(SCENARIOS),
        metavar="NAME",
        help=f"a named scenario ({', '.join(SCENARIOS)}), applied before --set",
    )
    command.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a config field (repeatable)",
    )
    command.add_argument("--trials", type=int, help="number of trials")
    command.add_argument("--seed", type=int, help=f"sets {', '.join(SEEDS)}")


def _live_view(config):
    """`--meshcat`'s view of the config's team: planar teams as drawn in the recordings, a
    spatial team in 3D; the desired object path drawn from the reference."""
    from .meshcat_scene import LiveView, drawing_team
    from .plotting import desired_task

    team = config.team()

    def desired_path(times):
        return desired_task(config, times)["tip"]

    if getattr(team, "spatial", False):
        from .spatial_scene import SpatialLiveView

        return SpatialLiveView(team, desired_path=desired_path)
    return LiveView(drawing_team(team), desired_path=desired_path)


def main(argv=None) -> int:
    """The command; returns its exit code (EXIT_CODES), --help and --version included."""
    try:
        args = parser().parse_args(argv)
    except SystemExit as stop:  # --help, --version, an option's error (one line, code 2)
        return stop.code if isinstance(stop.code, int) else 0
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
    except (KeyboardInterrupt, _Interrupted):
        print(
            f"mm-drake: interrupted; the finished trials are in {getattr(args, 'out', '')}; "
            "continue with --resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
