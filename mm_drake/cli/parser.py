"""The `mm-drake` command line: every subcommand, its options and the function that runs it
(mm_drake.cli.commands)."""

from __future__ import annotations

import argparse
import math
import pathlib

from ..core.exits import (
    EXIT_BAD_INPUT,
    EXIT_CODES,
    SEEDS,
)
from . import commands


def positive(kind):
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
    pose.add_argument("--starts", type=positive(int), default=40, help="solves (default 40)")
    pose.add_argument("--seed", type=int, default=0, help="of the random starts (default 0)")
    pose.add_argument("--check", action="store_true", help="check the description only")
    pose.set_defaults(func=commands.pose_command)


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
    from ..config.schema import named_configs

    command.add_argument(
        "--config",
        help=f"a named config ({', '.join(named_configs())}; `mm-drake "
        f"configs` lists them) or a YAML file, which may start from one "
        f"with `base: NAME` (without: from paper) (default: {default}; with --resume: "
        "the config the results directory holds)",
    )
    _override_options(command, seed)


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
        "(baseline.kind: custom): import it, i.e. run its code (docs/TRUST.md)",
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
    run.set_defaults(func=commands.run_command)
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
    fig.set_defaults(func=commands.figures_command)
    claims = sub.add_parser("claims", help="measure the paper's claims on a results directory")
    claims.add_argument("dir", type=pathlib.Path)
    _accept_changed(claims)
    claims.set_defaults(func=commands.claims_command)
    sweep = sub.add_parser("sweep", help="run a sweep file's configs in parallel on Dask")
    sweep.add_argument(
        "file", type=pathlib.Path, help="the sweep YAML (docs/REFERENCE.md, the sweep file)"
    )
    sweep.add_argument("--out", required=True, type=pathlib.Path, help="results directory")
    sweep.add_argument(
        "--workers",
        type=positive(int),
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
        help="load the sweep file and resolve every task's config, then stop",
    )
    sweep.set_defaults(func=commands.sweep_command)
    bench = sub.add_parser(
        "bench",
        help="rank learning laws on a fixed suite (docs/BENCHMARK.md): leaderboard.md, "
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
    where.add_argument("--workers", type=positive(int), help="local worker processes (default 2)")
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
        help="what changed between two bench.json (each must pass --verify, beside its "
        "bench directory, unless --unverified)",
    )
    bench.add_argument(
        "--unverified",
        action="store_true",
        help="with --compare: compare bench.json files that do not verify (say so)",
    )
    bench.add_argument(
        "--verify",
        type=pathlib.Path,
        metavar="DIR",
        help="compute every cell and score of DIR/bench.json again from its logs and secret; "
        "name each edited file and cell, exit 1 if any",
    )
    bench.set_defaults(func=commands.bench_command)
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
    table.set_defaults(func=commands.table_command)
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
    diagram.set_defaults(func=commands.diagram_command)
    sensitivity = sub.add_parser(
        "sensitivity",
        help="measure D = d(Delta_v)/dv of the closed "
        "loop with constant v probes (docs/AMBITION.md)",
    )
    sensitivity.add_argument("--config", default="no-compensator")
    sensitivity.add_argument(
        "--eps", type=positive(float), default=0.05, help="size of the constant v probe"
    )
    sensitivity.set_defaults(func=commands.sensitivity_command)
    configs = sub.add_parser("configs", help="list the named configs, one line each")
    configs.set_defaults(func=commands.configs_command)
    config = sub.add_parser(
        "config",
        help="print a config resolved (its bases, the scenario, --set), as YAML, without running",
    )
    config.add_argument("config", metavar="NAME_OR_YAML", help="a named config or a YAML file")
    _override_options(config)
    config.set_defaults(func=commands.config_command)
    docs = sub.add_parser(
        "docs",
        help="print the reference (every config field, the sweep file, "
        "the results directory, your own compensator) as markdown: "
        "docs/REFERENCE.md",
    )
    docs.set_defaults(func=commands.docs_command)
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
    from ..experiment.cluster import CONNECT_TIMEOUT, WORKER_TIMEOUT

    command.add_argument(
        "--connect-timeout",
        type=positive(float),
        default=CONNECT_TIMEOUT,
        metavar="SECONDS",
        help=f"how long to wait for --scheduler to answer (default {CONNECT_TIMEOUT:g})",
    )
    command.add_argument(
        "--worker-timeout",
        type=positive(float),
        default=WORKER_TIMEOUT,
        metavar="SECONDS",
        help="how long to wait with no worker before the sweep stops, the finished tasks "
        f"kept (default {WORKER_TIMEOUT:g})",
    )


def _override_options(command, seed: bool = True) -> None:
    """--scenario, --set, --trials and (with `seed`) --seed: a config's overrides."""
    from ..config.scenarios import SCENARIOS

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
