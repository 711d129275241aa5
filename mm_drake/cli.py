"""The `mm-drake` command: run the repeated-trial experiment, draw its figures, measure the
paper's claims, run sweeps, print the README's tables and diagrams, list and resolve configs.

Exit codes (mm_drake.core.exits.EXIT_CODES): 0 done; 2 bad input (config, option, sweep file,
results directory); 3 a trial diverged; 4 the results could not be written (a full disk, no
permission); 130 interrupted (Ctrl-C or SIGTERM: a run stops once the current trial is on disk,
at once on a second signal). Finished trials are always on disk.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import pathlib
import signal
import sys

from .core.exits import (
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
    """The run's overrides: --set, then --trials and --seed (a named scenario's go before
    them: _load)."""
    overrides = list(args.set)
    if getattr(args, "trials", None) is not None:
        overrides.append(f"trials={args.trials}")
    if getattr(args, "seed", None) is not None:
        overrides += [f"{key}={args.seed}" for key in SEEDS]
    return overrides


def _load(args):
    """The config of --config, --scenario, --set, --trials and --seed, loaded and validated
    once."""
    from .config.schema import load_config

    if args.config is None:  # run's --config: unstated, the default
        args.config = "working"
    scenario = getattr(args, "scenario", None)
    if not scenario:
        return load_config(args.config, _overrides(args))
    from .config.scenarios import scenario_overrides

    return load_config(
        args.config,
        _overrides(args),
        sized_overrides=lambda sizes: scenario_overrides(scenario, sizes),
    )


def _what(args, config) -> str:
    """The first line's account of the config: where it starts, the scenario, the overrides."""
    from .config.schema import config_origin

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
    from .experiment.results import ResultsError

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


def _stated(args) -> bool:
    """Whether the user states a config (--config, --scenario, --set or --seed)."""
    return bool(args.config is not None or args.set or args.scenario or args.seed is not None)


def _resume_plan(args):
    """(config, first line) of `run --resume`: the config the directory holds, --trials N
    extending it, unless the user states one (which must then be that config: the results
    directory's check). Refuses a plain --resume of a missing directory (one with a config
    stated starts that run), and a factory the user does not trust."""
    from .experiment.results import ResultsError, check_resume, read_saved, read_trials_csv

    saved_path = args.out / "config.yaml"
    if not saved_path.exists() and not (args.out / "trials.csv").exists():
        if not _stated(args):  # nothing to resume, and no config to start one with
            raise ResultsError(
                f"--resume: {args.out}: "
                + (
                    "holds no run (no config.yaml, no trials.csv)"
                    if args.out.is_dir()
                    else "no such directory"
                )
                + "; --resume continues a run there: start one without --resume"
            )
        config = _load(args)  # the config stated: a run-or-continue (scripts/main.sh)
        return config, (
            f"mm-drake: config {_what(args, config)}; {config.trials} trials -> {args.out} "
            "(--resume: no run there yet, it starts at trial 1)"
        )
    saved, section = read_saved(saved_path)
    rows = read_trials_csv(args.out / "trials.csv")
    done = rows[-1]["trial"] if rows else 0
    if _stated(args):
        config = _load(args)  # the results directory refuses another config
        what = f"config {_what(args, config)}"
    else:
        config = saved
        if args.trials is not None:
            from .core.checks import check_number

            check_number("--trials", args.trials, 1, 100000)
            config = dataclasses.replace(saved, trials=args.trials)
        what = (
            f"the config it holds ({section['config']}; compensator: {_compensator_words(config)})"
        )
        if config.compensator_kind() == "custom" and not args.trust_factory:
            raise ResultsError(
                f"--resume: {saved_path} names the factory {config.baseline.factory} (code "
                "that would run): pass --trust-factory to import it, or the --config that "
                "names it"
            )
    if config.trials < done:
        raise ResultsError(
            f"--trials {config.trials}: the run in {args.out} already has {done} finished "
            "trials; extend it with a larger --trials"
        )
    check_resume(args.out, saved, section, config, args.accept_changed)  # before any import
    left = (
        "nothing left to run"
        if config.trials <= done
        else f"trial {config.trials} to run"
        if config.trials == done + 1
        else f"trials {done + 1} to {config.trials} to run"
    )
    extend = (
        f", --trials {args.trials} extends it"
        if args.trials is not None and args.trials != saved.trials
        else " (--trials N extends it)"
        if config.trials <= done
        else ""
    )
    return config, (
        f"mm-drake: resume {args.out}: {what}; {done} of {saved.trials} trials "
        f"finished{extend}; {left}"
    )


def _run(args) -> int:
    from .core.out_dir import refuse_links, refuse_links_in, writer
    from .experiment.results import leftovers, read_trials_csv
    from .studies.run import TrialDiverged, TrialRunner, run_experiment
    from .systems.custom import stand_in

    _check_out(args.out)
    if args.resume:
        config, first = _resume_plan(args)
    else:
        config = _load(args)
        first = f"mm-drake: config {_what(args, config)}; {config.trials} trials -> {args.out}"
    say = (lambda *a, **k: None) if args.quiet else print
    if args.check:
        custom = config.compensator_kind() == "custom"
        runner = TrialRunner(
            config,
            preconditioner=_stand_in_preconditioner(config),
            compensator=stand_in(config.team().sizes) if custom else None,
        )
        print(
            f"mm-drake: check: config {_what(args, config)}, {config.trials} trials; valid, the "
            f"diagram builds ({len(runner.diagram.GetSystems())} subsystems"
            + (
                f"; the factory {config.baseline.factory} exists, not imported: a zero "
                "compensator stands in for it"
                if custom
                else ""
            )
            + f"); nothing run, nothing written to {args.out}"
        )
        return 0
    if args.out.is_dir():  # the files written after the trials, before any trial runs
        refuse_links(args.out, args.out / "claims.md")
        if not args.no_figures:
            refuse_links_in(args.out, args.out / "figures")
    if args.quiet:
        _set_quiet_logging()
    say(first, flush=True)
    if not args.resume and not read_trials_csv(args.out / "trials.csv"):
        cleared = leftovers(args.out)
        if cleared:
            where = {}
            for path in cleared:
                folder = path.parent.name + "/" if path.parent != args.out else path.name
                where[folder] = where.get(folder, 0) + 1
            say(
                f"mm-drake: a new run into {args.out}: clearing what an earlier run left there ("
                + ", ".join(f"{n} in {f}" if f.endswith("/") else f for f, n in where.items())
                + ")",
                flush=True,
            )
    stop = _StopAfterTrial()
    live = None
    if args.meshcat:  # a Meshcat server for the run; each finished trial is replayed there
        live = _live_view(config)
        print(f"mm-drake: live view (Meshcat) at {live.url}", flush=True)
    try:
        kind = config.compensator_kind()

        def progress(row, total):  # called once each trial is on disk
            if not args.quiet:
                _progress(row, total, kind)
            stop.check()

        lock = contextlib.ExitStack()  # the directory's lock, held to the last figure
        if args.out.is_dir():
            lock.enter_context(writer(args.out))
        handled = (signal.SIGINT, signal.SIGTERM)
        previous = [signal.signal(number, stop) for number in handled]
        diverged = None
        try:  # the trials, then claims.md and the figures (also after a divergence)
            try:
                rows = run_experiment(
                    config,
                    args.out,
                    resume=args.resume,
                    progress=progress,
                    on_log=live.offer if live else None,
                    figures=not args.no_figures,
                    animation=args.animation,
                    origin="" if args.config is None else _what(args, config).split("; comp")[0],
                    accept_changed=args.accept_changed,
                )
                report = rows.report
                if live:
                    live.finish()
            except TrialDiverged as error:  # keep what finished: claims and figures, then exit 3
                diverged, rows, report = error, [], error.report
            finally:
                for number, handler in zip(handled, previous):
                    signal.signal(number, handler)
        finally:
            lock.close()
        if rows:
            say(
                f"mm-drake: done, trial {rows[-1]['trial']} mu {rows[-1]['mu']:.4f}; "
                f"{sum(r['wall_time'] for r in rows):.1f} s of trials"
            )
        if report.claims is not None:
            say(report.claims)
        if not args.no_figures:
            folders = sorted({str(path.parent) for path in report.figures})
            say(
                f"mm-drake: wrote {len(report.figures)} figure files into "
                f"{', '.join(folders) or args.out}"
                + ("" if args.animation else " (animations: --animation)")
            )
        if diverged is not None:
            raise diverged
        if live:
            live.wait()
        return 0
    finally:
        if live:  # its Meshcat is freed here, on this thread (meshcat_scene.free_meshcats)
            live.close()


def _figures(args) -> int:
    from .experiment.results import check_inputs
    from .report.figures import make_figures

    check_inputs(args.dir, args.accept_changed)
    for path in make_figures(args.dir, animate=args.animation):
        print(f"wrote {path}")
    return 0


def _sweep(args) -> int:
    from .experiment.sweep import load_sweep, run_sweep
    from .report.sweep_figures import sweep_figures

    _check_out(args.out)
    if args.scheduler:
        from .experiment.cluster import check_address

        check_address(args.scheduler)
    if args.check:  # every task's config loaded: a factory's spelling and file, not imported
        tasks, spec = load_sweep(args.file)
        for task in tasks:
            print(f"  {task.name}: {task.config} {' '.join(task.overrides)}")
        print(
            f"mm-drake: check: {args.file}: {len(tasks)} tasks, every config valid; nothing "
            f"run, nothing written to {args.out}"
        )
        return 0
    results, summary = run_sweep(
        args.file,
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        connect_timeout=args.connect_timeout,
        worker_timeout=args.worker_timeout,
    )
    print(f"wrote {args.out / 'summary.csv'} and {args.out / 'sweep.csv'}")
    for path in sweep_figures(args.out, results, summary):
        print(f"wrote {path}")
    return 0


def _bench(args) -> int:
    """mm-drake bench (mm_drake.studies.bench): every law on a fixed suite, ranked."""
    from .experiment.results import ResultsError
    from .report.bench_board import compare
    from .studies.bench import plan, read_bench, run_bench

    if args.compare and args.check:
        print(f"mm-drake: check: --compare {' '.join(map(str, args.compare))}: nothing read")
        return 0
    if args.compare:
        print(compare(*(read_bench(path) for path in args.compare), *args.compare), end="")
        return 0
    if args.out is None:
        raise ResultsError("--out: required (the bench's directory), unless --compare A B")
    _check_out(args.out)
    if args.scheduler:
        from .experiment.cluster import check_address

        check_address(args.scheduler)
    if args.check:
        from .studies.bench import check_laws

        suite, laws, tasks = plan(args.laws, args.suite, args.only)
        check_laws(tasks)
        names = ", ".join(law.name for law in laws)
        print(
            f"mm-drake: check: suite {suite.version}: {len(laws)} laws ({names}), {len(tasks)} "
            f"runs, every config valid; nothing run, nothing written to {args.out}"
        )
        return 0
    data = run_bench(
        args.laws,
        args.suite,
        args.out,
        workers=args.workers or 2,
        scheduler=args.scheduler,
        resume=args.resume,
        connect_timeout=args.connect_timeout,
        worker_timeout=args.worker_timeout,
        only=args.only,
    )
    from .report.bench_board import ranking

    for rank, name, entry in ranking(data):
        if data.get("only") == "transfer":
            entry = entry["transfer"]
        score = f"{entry['score']:.3g}" if entry["ranked"] else "not ranked"
        print(f"bench: {rank or '-'} {name}: {score}")
    print(f"wrote {args.out / 'leaderboard.md'}, leaderboard.html and bench.json")
    return 0


def _table(args) -> int:
    from .experiment.results import check_inputs
    from .report.tables import TABLES

    if args.kind == "claims":
        for directory in args.dirs:
            check_inputs(directory, args.accept_changed)
    print(TABLES[args.kind](args.dirs))
    return 0


def _configs(args) -> int:
    from .config.scenarios import SCENARIOS
    from .config.schema import named_configs
    from .report.docs import config_summary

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


# ---- mm-drake pose (mm_drake.teams.start_pose)


def _pose(args) -> int:
    from .paper.kinematics import PoseError
    from .teams.description import DescriptionError
    from .teams.planar import load_team
    from .teams.spatial_description import PoseDescription, is_spatial
    from .teams.start_pose import degrees_text, find_pose, nearest_pose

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
    if args.final_xyz is not None:
        final = PoseDescription(xyz=list(args.final_xyz), rpy_deg=list(args.final_rpy_deg))
        try:
            q = nearest_pose(team, final, found.q, "end")
        except PoseError as error:
            raise DescriptionError(f"pose: --final-xyz: {error}") from None
        print(
            f"q2_final_deg: {degrees_text(q[list(team.independent)])}  # the closed pose nearest "
            f"the one above with the object at xyz {' '.join(f'{x:g}' for x in args.final_xyz)}"
            f", rpy_deg {' '.join(f'{x:g}' for x in args.final_rpy_deg)}"
        )
    return 0


def _pose_parser(sub) -> None:
    pose = sub.add_parser(
        "pose",
        help="find joint angles closing a spatial team's chain with the object at a pose "
        "(Drake's InverseKinematics), printed as YAML to paste",
    )
    pose.add_argument("description", metavar="DESCRIPTION", help="a spatial description")
    vectors = (
        ("--xyz", "M", [0.0, 0.0, 0.5],
         "the object frame's origin in the world (m; default 0 0 0.5)"),
        ("--rpy-deg", "DEG", [0.0, 0.0, 0.0],
         "its roll, pitch, yaw about the world's x, y, z (deg; default 0 0 0)"),
        ("--final-xyz", "M", None,
         "also the task's end: the object's origin there (m); prints q2_final_deg, the closed "
         "pose nearest the start found (the config's trajectory.object_final_xyz does the same "
         "from the description's start_deg)"),
        ("--final-rpy-deg", "DEG", [0.0, 0.0, 0.0],
         "its roll, pitch, yaw at the end (deg; default 0 0 0)"),
    )  # fmt: skip
    for option, unit, default, text in vectors:
        pose.add_argument(option, type=float, nargs=3, default=default, metavar=unit, help=text)
    pose.add_argument("--starts", type=_positive(int), default=40, help="solves (default 40)")
    pose.add_argument("--seed", type=int, default=0, help="of the random starts (default 0)")
    pose.add_argument("--check", action="store_true", help="check the description only")
    pose.set_defaults(func=_pose)


def _docs(args) -> int:
    from .report.docs import reference

    print(reference(), end="")
    return 0


def _diagram(args) -> int:
    from .config.schema import load_config
    from .diagram.closed_loop import build_diagram
    from .diagram.open_loop import build_open_loop_diagram
    from .report.graphviz import write_graphviz

    _check_out(args.out)
    config = load_config(args.config)
    written = write_graphviz(build_diagram(config), args.out / "closed_loop", max_depth=1)
    written += write_graphviz(build_open_loop_diagram(), args.out / "plant")
    for path in written:
        print(f"wrote {path}")
    return 0


def _sensitivity(args) -> int:
    import numpy as np

    from .config.schema import load_config
    from .experiment.sensitivity import control_error_sensitivity

    D, _, _ = control_error_sensitivity(load_config(args.config), args.eps)
    np.set_printoptions(precision=3, suppress=True)
    print("D = d(Delta_v)/dv averaged over the trial (t >= 0.1 s):")
    print(D)
    print("eigenvalues of D:", np.sort_complex(np.linalg.eigvals(D)))
    print("eigenvalues of (D + D^T)/2:", np.linalg.eigvalsh(0.5 * (D + D.T)))
    return 0


def _claims(args) -> int:
    from .experiment.results import check_inputs
    from .report.claims import report

    check_inputs(args.dir, args.accept_changed)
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
    from .config.scenarios import SCENARIOS
    from .config.schema import named_configs

    command.add_argument(
        "--config",
        help=f"a named config ({', '.join(named_configs())}; `mm-drake "
        f"configs` lists them) or a YAML file, which may start from one "
        f"with `base: NAME` (without: from paper) (default: {default}; with --resume: "
        "the config the results directory holds)",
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
        "--trust-factory",
        action="store_true",
        help="with --resume and a results directory whose config names a factory "
        "(baseline.kind: custom): import it, i.e. run its code (mm_drake/TRUST.md)",
    )
    run.add_argument(
        "--accept-changed",
        action="store_true",
        help="with --resume: go on although an input changed since the run (the "
        "description, a model file, the factory's source, the mm_drake version)",
    )
    run.add_argument(
        "--check",
        action="store_true",
        help="load and validate the config and build the diagram, then stop: "
        "nothing is simulated or written (a factory is not imported: a zero "
        "compensator stands in)",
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
    _accept_changed(fig)
    fig.set_defaults(func=_figures)
    claims = sub.add_parser("claims", help="measure the paper's claims on a results directory")
    claims.add_argument("dir", type=pathlib.Path)
    _accept_changed(claims)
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
    _cluster_options(sweep)
    sweep.add_argument(
        "--check",
        action="store_true",
        help="load the sweep file and validate every task's config, then stop",
    )
    sweep.set_defaults(func=_sweep)
    bench = sub.add_parser(
        "bench",
        help="rank learning laws on a fixed suite (mm_drake/BENCHMARK.md): leaderboard.md, "
        "leaderboard.html, bench.json",
        epilog=EXIT_CODES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    bench.add_argument(
        "laws",
        nargs="*",
        metavar="LAW",
        help="a named config, a config file or a factory 'module:callable' (the project's "
        "laws are always on the board)",
    )
    bench.add_argument("--suite", default="quick", help="quick, standard or full (default quick)")
    bench.add_argument("--out", type=pathlib.Path, help="the bench's directory")
    where = bench.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_positive(int), help="local worker processes (default 2)")
    where.add_argument("--scheduler", help="address of a Dask scheduler, tcp://HOST:PORT")
    _cluster_options(bench)
    bench.add_argument("--resume", action="store_true", help="continue the bench in --out")
    bench.add_argument(
        "--only",
        choices=("repetition", "transfer"),
        help="one column of the suite: its scenarios' runs (repetition) or its transfer runs",
    )
    bench.add_argument(
        "--check", action="store_true", help="check the laws and every run's config, then stop"
    )
    bench.add_argument(
        "--compare",
        nargs=2,
        type=pathlib.Path,
        metavar=("A.json", "B.json"),
        help="what changed between two bench.json",
    )
    bench.set_defaults(func=_bench)
    table = sub.add_parser("table", help="print a README table (markdown) from results directories")
    table.add_argument(
        "kind",
        choices=("claims", "comparison", "ambition", "delay"),
        help="claims: the paper's claims per run directory; comparison and "
        "ambition: a sweep's summary (its --out directory); delay: a sweep over the real "
        "loop's delays (scripts/delay_sweep.yaml), each run's learning against its total delay",
    )
    table.add_argument("dirs", nargs="+", type=pathlib.Path, metavar="DIR")
    _accept_changed(table)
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
        "loop with constant v probes (mm_drake/AMBITION.md)",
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


def _accept_changed(command) -> None:
    command.add_argument(
        "--accept-changed",
        action="store_true",
        help="read the directory although its description copy or a model file changed "
        "since the run",
    )


def _cluster_options(command) -> None:
    """--connect-timeout and --worker-timeout of sweep and bench (mm_drake.experiment.cluster)."""
    from .experiment.cluster import CONNECT_TIMEOUT, WORKER_TIMEOUT

    command.add_argument(
        "--connect-timeout",
        type=_positive(float),
        default=CONNECT_TIMEOUT,
        metavar="SECONDS",
        help=f"how long to wait for --scheduler to answer (default {CONNECT_TIMEOUT:g})",
    )
    command.add_argument(
        "--worker-timeout",
        type=_positive(float),
        default=WORKER_TIMEOUT,
        metavar="SECONDS",
        help="how long to wait with no worker before the sweep stops, the finished tasks "
        f"kept (default {WORKER_TIMEOUT:g})",
    )


def _config_options_without_config(command) -> None:
    from .config.scenarios import SCENARIOS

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
    """`--meshcat`'s view of the config's team (in 2D or 3D, as in the recordings); the desired
    object path drawn from the reference."""
    from .report.plotting import desired_task
    from .viewer.meshcat_scene import LiveView

    def desired_path(times):
        return desired_task(config, times)["tip"]

    return LiveView(config.team(), desired_path=desired_path)


def main(argv=None) -> int:
    """The command; returns its exit code (EXIT_CODES), --help and --version included."""
    try:
        args = parser().parse_args(argv)
    except SystemExit as stop:  # --help, --version, an option's error (one line, code 2)
        return stop.code if isinstance(stop.code, int) else 0
    from .config.schema import ConfigError
    from .experiment.cluster import SweepError
    from .experiment.results import ResultsError
    from .studies.run import TrialDiverged

    previous = signal.signal(signal.SIGTERM, _on_sigterm)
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
