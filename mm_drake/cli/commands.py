"""The `mm-drake` commands, one function each (NAME_command(args) -> exit code), and what they
share; the parser (mm_drake.cli.parser) names them."""

from __future__ import annotations

import contextlib
import dataclasses
import pathlib
import signal

from ..core.exits import (
    EXIT_UNVERIFIED,
    SEEDS,
)
from .signals import StopAfterTrial

# What each kind of compensator learns, as the progress lines name its change in a trial.
CHANGE_WORDS = {"network": "dTheta", "adaptive": "d(V,W)", "ilc": "dtable", "custom": "dstate"}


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
    """The config of --config, --scenario, --set, --trials and --seed, loaded (its fields
    checked) and resolved for its team (mm_drake.config.resolve: its task's poses, path, draws
    and loop), once."""
    from ..config.resolve import resolve
    from ..config.schema import load_config

    if args.config is None:  # run's --config: unstated, the default
        args.config = "working"
    scenario = getattr(args, "scenario", None)
    if not scenario:
        return resolve(load_config(args.config, _overrides(args))).config
    from ..config.scenarios import scenario_overrides

    config = load_config(
        args.config,
        _overrides(args),
        sized_overrides=lambda sizes: scenario_overrides(scenario, sizes),
    )
    return resolve(config).config


def _what(args, config) -> str:
    """The first line's account of the config: where it starts, the scenario, the overrides."""
    from ..config.schema import config_origin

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


def check_out(path: pathlib.Path) -> None:
    """--out must be a directory or a path where one can be made: not a file, not under one."""
    from ..experiment.results import ResultsError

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
    from ..experiment.results import ResultsError, check_resume, read_saved, read_trials_csv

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
            from ..core.checks import check_number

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


def run_command(args) -> int:
    from ..core.out_dir import refuse_links, refuse_links_in, writer
    from ..experiment.results import leftovers, read_trials_csv
    from ..studies.run import TrialDiverged, TrialRunner, run_experiment
    from ..systems.custom import stand_in

    check_out(args.out)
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
    stop = StopAfterTrial()
    live = None
    if args.meshcat:  # a Meshcat server for the run; each finished trial is replayed there
        live = live_view(config)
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


def figures_command(args) -> int:
    from ..experiment.results import check_inputs
    from ..report.figures import make_figures

    check_inputs(args.dir, args.accept_changed)
    for path in make_figures(args.dir, animate=args.animation):
        print(f"wrote {path}")
    return 0


def sweep_command(args) -> int:
    from ..experiment.sweep import load_sweep, run_sweep
    from ..report.sweep_figures import sweep_figures

    check_out(args.out)
    if args.scheduler:
        from ..experiment.cluster import check_address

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


def bench_command(args) -> int:
    """mm-drake bench (mm_drake.studies.bench): every law on a fixed suite, ranked."""
    from ..experiment.results import ResultsError
    from ..report.bench_board import compare
    from ..studies.bench import plan, read_bench, run_bench

    if args.compare and args.check:
        print(f"mm-drake: check: --compare {' '.join(map(str, args.compare))}: nothing read")
        return 0
    if args.verify is not None and args.check:
        print(f"mm-drake: check: --verify {args.verify}: nothing read")
        return 0
    if args.verify is not None:
        from ..studies.verify import file_digest, verify

        problems = verify(args.verify)
        for line in problems:
            print(f"mm-drake: --verify: {args.verify}: {line}")
        digest = file_digest(args.verify / "bench.json")
        if problems:
            print(f"mm-drake: --verify: {args.verify}: does not verify ({len(problems)} found)")
            return EXIT_UNVERIFIED
        print(
            f"verified {args.verify}: every cell and score from its logs; bench.json "
            f"sha256 {digest}"
        )
        return 0
    if args.compare:
        paths = [p / "bench.json" if p.is_dir() else p for p in args.compare]
        boards = [read_bench(path) for path in paths]
        if not args.unverified:
            from ..studies.verify import verify

            for path in paths:
                problems = (
                    verify(path.parent)
                    if path.name == "bench.json"
                    else [f"{path.name} is not the bench.json of a bench directory"]
                )
                if problems:
                    raise ResultsError(
                        f"--compare: {path} does not verify ({problems[0]}; {len(problems)} "
                        "found: mm-drake bench --verify DIR); --unverified compares it anyway"
                    )
        print(compare(*boards, *args.compare), end="")
        return 0
    if args.out is None:
        raise ResultsError("--out: required (the bench's directory), unless --compare A B")
    check_out(args.out)
    if args.scheduler:
        from ..experiment.cluster import check_address

        check_address(args.scheduler)
    if args.check:
        from ..studies.bench import check_laws

        suite, laws, tasks = plan(args.laws, args.suite, args.only)
        _, failed = check_laws(tasks)
        if failed:  # a check names the first law that fails (a run goes on without it)
            law, reason = next(iter(failed.items()))
            from ..core.checks import ConfigError

            raise ConfigError(f"LAW {law}: {reason}")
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
    from ..report.bench_board import ranking

    for rank, name, entry in ranking(data):
        if data.get("only") == "transfer":
            entry = entry["transfer"]
        score = f"{entry['score']:.3g}" if entry["ranked"] else "not ranked"
        print(f"bench: {rank or '-'} {name}: {score}")
    print(f"wrote {args.out / 'leaderboard.md'}, leaderboard.html and bench.json")
    return 0


def table_command(args) -> int:
    from ..experiment.results import check_inputs
    from ..report.tables import TABLES

    if args.kind == "claims":
        for directory in args.dirs:
            check_inputs(directory, args.accept_changed)
    print(TABLES[args.kind](args.dirs))
    return 0


def configs_command(args) -> int:
    from ..config.scenarios import SCENARIOS
    from ..config.schema import named_configs
    from ..report.docs import config_summary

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


def config_command(args) -> int:
    config = _load(args)
    print(
        f"# mm-drake config {_what(args, config)}\n# resolved, every field; loadable "
        "with --config FILE\n" + config.to_yaml(),
        end="",
    )
    return 0


def pose_command(args) -> int:
    from ..paper.kinematics import PoseError
    from ..teams.description import DescriptionError
    from ..teams.planar import load_team
    from ..teams.spatial_description import PoseDescription, is_spatial
    from ..teams.start_pose import degrees_text, find_pose, nearest_pose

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


def docs_command(args) -> int:
    from ..report.docs import reference

    print(reference(), end="")
    return 0


def diagram_command(args) -> int:
    from ..config.schema import load_config
    from ..diagram.closed_loop import build_diagram
    from ..diagram.open_loop import build_open_loop_diagram
    from ..report.graphviz import write_graphviz

    check_out(args.out)
    config = load_config(args.config)
    written = write_graphviz(build_diagram(config), args.out / "closed_loop", max_depth=1)
    written += write_graphviz(build_open_loop_diagram(), args.out / "plant")
    for path in written:
        print(f"wrote {path}")
    return 0


def sensitivity_command(args) -> int:
    import numpy as np

    from ..config.schema import load_config
    from ..experiment.sensitivity import control_error_sensitivity

    D, _, _ = control_error_sensitivity(load_config(args.config), args.eps)
    np.set_printoptions(precision=3, suppress=True)
    print("D = d(Delta_v)/dv averaged over the trial (t >= 0.1 s):")
    print(D)
    print("eigenvalues of D:", np.sort_complex(np.linalg.eigvals(D)))
    print("eigenvalues of (D + D^T)/2:", np.linalg.eigvalsh(0.5 * (D + D.T)))
    return 0


def claims_command(args) -> int:
    from ..experiment.results import check_inputs
    from ..report.claims import report

    check_inputs(args.dir, args.accept_changed)
    print(report(args.dir))
    return 0


def live_view(config):
    """`--meshcat`'s view of the config's team (in 2D or 3D, as in the recordings); the desired
    object path drawn from the reference."""
    from ..report.plotting import desired_task
    from ..viewer.meshcat_scene import LiveView

    def desired_path(times):
        return desired_task(config, times)["tip"]

    return LiveView(config.team(), desired_path=desired_path)
