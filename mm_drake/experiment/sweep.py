"""Sweeps: many configs run in parallel on Dask distributed (`mm-drake sweep SWEEP.yaml`).

A sweep file lists variants (a named config or YAML file plus overrides: a controller, a
scenario), optionally crossed with a grid of overrides and with random draws. Each task builds
its own diagram from its config, in its own worker process, and writes a results directory of
its own (so a sweep resumes task by task). The tables: OUT/sweep.csv (every trial of every
task) and OUT/summary.csv (one row per task); `mm-drake sweep` then draws the comparison
figures into OUT/figures/ and `mm-drake table comparison OUT` prints the summary as markdown.
`OUT/seeds.csv` aggregates the summary over seeds (mm_drake.experiment.seeds.seed_aggregate: median,
min and max per variant and scenario).

    trials: 250                # for every task (a variant may override: set: ["trials=10"])
    workers: 2                 # optional: local worker processes (--workers overrides)
    variants:                  # keys: config (required), name, set, grid, scenario
      - {name: network, config: working}
      - {name: worn, config: robust, scenario: wear}   # a named scenario for it alone
      - {name: ilc, config: ilc, set: ["baseline.ilc_gain=0.5"]}
      - {name: mine, config: mine.yaml, set: "network.learning_rate=1e-3"}  # one override
      - {name: robust, config: robust, grid: {network.seed: [0, 1, 2, 3, 4]}}  # its own grid
    scenarios:                 # optional, crossed with every variant: NAME@SCENARIO
      - ideal                  # a named scenario (mm_drake.config.scenarios)
      - wear
      - {name: noisy, set: ["scenario.noise_q=0.0005"]}      # keys: name, scenario, set
      - {name: worn-fast, scenario: wear, set: ["scenario.friction_growth=0.05"]}
    grid:                      # optional, crossed with every variant (and its own grid)
      network.seed: [0, 1]
    random:                    # optional: n draws, crossed with every variant
      n: 4
      seed: 0
      ranges: {network.learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}}

A YAML file named by a variant is relative to the sweep file. `set` is a list of overrides or
one override as a string. Unknown keys are refused. A task's overrides are the variant's, then
the scenario's, then the swept values. OUT/summary.csv has each task's `status` (done,
diverged at trial P, t = T s, failed: ...) and `reason` (why it diverged or failed; empty when
done).
"""

from __future__ import annotations

import csv
import dataclasses as dc
import itertools
import math
import pathlib
import time

import numpy as np

from ..config.resolve import resolve
from ..config.scenarios import scenario_names, scenario_overrides
from ..config.schema import ConfigError, load_config
from ..core.checks import read_yaml_file
from ..core.exits import EXIT_WORKERS_LOST
from ..core.metrics import mu_rises, trials_to_half
from .cluster import (
    CONNECT_TIMEOUT,
    WORKER_TIMEOUT,
    SweepError,
    WorkersLost,
    check_address,
    client_for,
    completed,
    positive_seconds,
)


@dc.dataclass(frozen=True)
class Task:
    name: str
    variant: str
    scenario: str
    config: str
    overrides: tuple
    swept: tuple  # ((key, value), ...) from the grid or the random draws


def yaml_scalar(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(yaml_scalar(v) for v in value) + "]"
    return str(value)


def load_sweep(path) -> tuple[list[Task], dict]:
    """The tasks of a sweep file, each config loaded and resolved once to check it (its task's
    poses, path and draws included: mm_drake.config.resolve). Raises ConfigError."""
    path = pathlib.Path(path)
    spec = read_yaml_file(path, "sweep") or {}
    allowed = {"trials", "variants", "scenarios", "grid", "random", "workers"}
    if not isinstance(spec, dict) or not set(spec) <= allowed:
        raise ConfigError(
            f"sweep: {str(path)!r} must be a mapping with keys among {', '.join(sorted(allowed))}"
        )
    for key, low in (("trials", 1), ("workers", 1)):
        if spec.get(key) is not None:
            _whole_number(spec[key], f"sweep.{key}", low)
    variants = spec.get("variants") or [{"name": "working", "config": "working"}]
    base_dir = path.parent
    points = _grid(spec.get("grid") or {}) or [()]
    scenarios = spec.get("scenarios") or [{"name": ""}]
    for key, value in (("variants", variants), ("scenarios", scenarios)):
        if not isinstance(value, list):
            raise ConfigError(f"sweep.{key}: must be a list of mappings, got {value!r}")
    for index, scenario in enumerate(scenarios):
        if isinstance(scenario, str):  # a named scenario
            scenarios[index] = scenario = {"name": scenario, "scenario": scenario}
        if not isinstance(scenario, dict) or "name" not in scenario:
            raise ConfigError(
                f"sweep.scenarios[{index}]: needs `name` (and `set`, `scenario`), "
                f"or the name of a scenario ({', '.join(scenario_names())}), got "
                f"{scenario!r}"
            )
        _known_keys(scenario, SCENARIO_KEYS, f"sweep.scenarios[{index}]")
        _check_entry(scenario, f"sweep.scenarios[{index}]", ("name", "scenario"))
        if scenario["name"]:
            check_name(scenario["name"], f"sweep.scenarios[{index}].name")
        scenario["set"] = _overrides(scenario.get("set"))
        if "scenario" in scenario:
            _check_scenario_name(scenario["scenario"], f"sweep.scenarios[{index}].scenario")
    draws = _draws(spec.get("random")) or [()]
    tasks = []
    for index, variant in enumerate(variants):
        if not isinstance(variant, dict) or "config" not in variant:
            raise ConfigError(
                f"sweep.variants[{index}]: needs at least `config` (and `name`, "
                f"`set`), got {variant!r}"
            )
        _known_keys(variant, VARIANT_KEYS, f"sweep.variants[{index}]")
        _check_entry(variant, f"sweep.variants[{index}]", ("name", "config"))
        name = str(variant.get("name", variant["config"]))
        check_name(name, f"sweep.variants[{index}].name")
        config = str(variant["config"])
        if config.endswith((".yaml", ".yml")) and not pathlib.Path(config).is_absolute():
            config = str(base_dir / config)
        overrides = _overrides(variant.get("set"))
        if "trials" in spec:
            overrides.insert(0, f"trials={int(spec['trials'])}")
        sizes = None
        own = _grid(variant.get("grid") or {}, f"sweep.variants[{index}].grid") or [()]
        mine_only = _own_scenario(variant, index, spec)
        for scenario, point, mine, draw in itertools.product(
            mine_only or scenarios, points, own, draws
        ):
            swept = tuple(point) + tuple(mine) + tuple(draw)
            named = []
            if "scenario" in scenario:  # sized from the variant's system
                if sizes is None:
                    try:
                        sizes = load_config(config, overrides).team().sizes
                    except ConfigError as error:
                        raise ConfigError(f"sweep variant {name}: {error}") from None
                named = scenario_overrides(scenario["scenario"], sizes)
            task_overrides = tuple(
                overrides + named + scenario["set"] + [f"{k}={yaml_scalar(v)}" for k, v in swept]
            )
            head = f"{name}@{scenario['name']}" if scenario["name"] else name
            label = "__".join([head] + [f"{k.split('.')[-1]}={yaml_scalar(v)}" for k, v in swept])
            check_name(label, f"sweep task {label[:60]!r}")
            try:
                resolve(load_config(config, task_overrides))
            except ConfigError as error:
                raise ConfigError(f"sweep task {label}: {error}") from None
            tasks.append(
                Task(
                    label.replace("/", "_").replace(" ", ""),
                    name,
                    str(scenario["name"]),
                    config,
                    task_overrides,
                    swept,
                )
            )
    names = [t.name for t in tasks]
    if len(set(names)) != len(names):
        raise ConfigError("sweep: two tasks share a name; give the variants distinct names")
    return tasks, spec


VARIANT_KEYS = ("name", "config", "set", "grid", "scenario")
NAME_BYTES = 200  # a task's name is a folder's name (OUT/tasks/NAME): at most 255 bytes


def check_name(name: str, where: str) -> None:
    """A variant's, a scenario's or a task's name: the name of the task's folder
    (OUT/tasks/NAME, with '/' and spaces taken out), so printable text without control
    characters, not '.' or '..', at most NAME_BYTES bytes. ConfigError otherwise."""
    bad = next((c for c in name if not c.isprintable() or c == "\\"), None)
    if bad is not None:
        raise ConfigError(
            f"{where}: {name!r} holds {bad!r}; a name is printable text (it names the task's "
            "folder), without control characters or backslashes"
        )
    if not name.strip() or name.strip(".") == "" or len(name.encode()) > NAME_BYTES:
        raise ConfigError(
            f"{where}: {name!r} cannot name a folder; a name is printable text of 1 to "
            f"{NAME_BYTES} bytes, not '.' or '..'"
        )


def _check_scenario_name(name, where: str) -> None:
    if name not in scenario_names():
        raise ConfigError(
            f"{where}: unknown name {name!r}; named scenarios are {', '.join(scenario_names())}"
        )


def _own_scenario(variant: dict, index: int, spec: dict) -> list[dict] | None:
    """A variant's `scenario: NAME`: that named scenario for this variant alone (its tasks are
    NAME@SCENARIO, as if crossed with `scenarios: [NAME]`); None when it names none."""
    if "scenario" not in variant:
        return None
    where = f"sweep.variants[{index}].scenario"
    name = variant["scenario"]
    _check_scenario_name(name, where)
    if spec.get("scenarios"):
        raise ConfigError(
            f"{where}: {name!r} cannot be crossed with sweep.scenarios; give a variant its own "
            "scenario or cross every variant with scenarios:, not both"
        )
    return [{"name": name, "scenario": name, "set": []}]


SCENARIO_KEYS = ("name", "scenario", "set")
RANDOM_KEYS = ("n", "seed", "ranges")
RANGE_KEYS = ("low", "high", "log")


def _known_keys(entry: dict, allowed, where: str) -> None:
    unknown = [key for key in entry if key not in allowed]
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(allowed)}")


def _overrides(value) -> list[str]:
    """`set:` (checked by _check_entry) as a list of key.path=value strings; one string is one
    override."""
    if value is None:
        return []
    return [value] if isinstance(value, str) else list(value)


def _whole_number(value, name: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigError(f"{name}: must be an integer >= {low}, got {value!r}")
    return value


def _real(value, name: str) -> float:
    """A finite number (YAML 1.1 reads 1e-5 as text: taken as the number it is)."""
    number = None
    if isinstance(value, (int, float, str)) and not isinstance(value, bool):
        try:
            number = float(value)
        except ValueError:
            pass
    if number is None or not math.isfinite(number):
        raise ConfigError(f"{name}: must be a finite number, got {value!r}")
    return number


def _check_entry(entry: dict, name: str, texts) -> None:
    """A variant's or a scenario's values: `texts` strings, `set` a list of key.path=value."""
    for key in texts:
        if key in entry and not isinstance(entry[key], str):
            raise ConfigError(f"{name}.{key}: must be a string, got {entry[key]!r}")
    overrides = entry.get("set")
    if (
        overrides is not None
        and not isinstance(overrides, str)
        and (not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides))
    ):
        raise ConfigError(
            f"{name}.set: must be a list of key.path=value strings, got {overrides!r}"
        )


def _grid(grid: dict, where: str = "sweep.grid"):
    if not isinstance(grid, dict):
        raise ConfigError(f"{where}: must map keys to lists of values, got {grid!r}")
    keys = list(grid)
    for key in keys:
        if not isinstance(grid[key], list) or not grid[key]:
            raise ConfigError(f"{where}.{key}: must be a non-empty list, got {grid[key]!r}")
    return [tuple(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))]


def _draws(random):
    if not random:
        return []
    if not isinstance(random, dict):
        raise ConfigError(f"sweep.random: must be a mapping (n, seed, ranges), got {random!r}")
    _known_keys(random, RANDOM_KEYS, "sweep.random")
    if isinstance(random.get("ranges"), dict):
        for key, r in random["ranges"].items():
            if isinstance(r, dict):
                _known_keys(r, RANGE_KEYS, f"sweep.random.ranges.{key}")
    n = _whole_number(random.get("n", 1), "sweep.random.n", 1)
    seed = _whole_number(random.get("seed", 0), "sweep.random.seed", 0)
    ranges = random.get("ranges")
    if not isinstance(ranges, dict) or not ranges:
        raise ConfigError("sweep.random.ranges: must map keys to {low, high, log}")
    for key, r in ranges.items():
        name = f"sweep.random.ranges.{key}"
        if not isinstance(r, dict) or not {"low", "high"} <= set(r) <= {"low", "high", "log"}:
            raise ConfigError(f"{name}: must be a mapping with low, high (and log), got {r!r}")
        _real(r["low"], f"{name}.low"), _real(r["high"], f"{name}.high")
        if not isinstance(r.get("log", False), bool):
            raise ConfigError(f"{name}.log: must be true or false, got {r['log']!r}")
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        draw = []
        for key, r in ranges.items():
            low, high, log = float(r["low"]), float(r["high"]), bool(r.get("log", False))
            if not (
                math.isfinite(low) and math.isfinite(high) and low < high and (low > 0 or not log)
            ):
                raise ConfigError(
                    f"sweep.random.ranges.{key}: needs finite low < high (> 0 with log), got {r!r}"
                )
            u = rng.uniform()
            value = (
                math.exp(math.log(low) + u * (math.log(high) - math.log(low)))
                if log
                else low + u * (high - low)
            )
            draw.append((key, float(f"{value:.4g}")))
        out.append(tuple(draw))
    return out


def check_custom_compensators(tasks) -> None:
    """Builds the diagram of every task with `baseline.kind: custom`: the config's check sees
    that its factory exists, only building sees its ports (mm_drake.systems.custom's contract); a
    bad
    one is refused here, before any task runs. Raises ConfigError naming the task."""
    from ..diagram.closed_loop import build_diagram

    for task in tasks:
        config = load_config(task.config, task.overrides)
        if config.baseline.kind == "custom":
            try:
                build_diagram(config)
            except ConfigError as error:
                raise ConfigError(f"sweep task {task.name}: {error}") from None


def run_task(task: Task, out_dir: str, on_log=None) -> dict:
    """Runs one task into out_dir/tasks/NAME (resuming what is there); returns its rows.

    Dask runs a task at least once: when a worker dies, the scheduler gives its tasks to
    another (up to distributed.scheduler.allowed-failures deaths). A rerun continues from the
    last trial on disk, so it gives the same rows as one undisturbed run."""
    from .results import read_trials_csv
    from .trial_loop import TrialDiverged, run_trials
    from .trial_runner import LawFailed

    config = load_config(task.config, task.overrides)
    directory = pathlib.Path(out_dir) / "tasks" / task.name
    started = time.perf_counter()
    status, reason = "done", ""
    try:
        run_trials(config, directory, resume=True, on_log=on_log)
    except LawFailed as error:  # an isolated law stopped: the law failed, not the loop
        status = f"failed at trial {error.trial}, t = {error.time:.3f} s"
        reason = error.reason
    except TrialDiverged as error:
        status = f"diverged at trial {error.trial}, t = {error.time:.3f} s"
        reason = error.reason
    return {
        "task": task,
        "rows": read_trials_csv(directory / "trials.csv"),
        "status": status,
        "reason": reason,
        "wall_time": time.perf_counter() - started,
    }


def lost_task(task: Task, out_dir, error) -> dict:
    """The result of a task that the scheduler gave up on (KilledWorker: every worker that ran
    it died): the trials it left on disk; running the sweep again resumes it."""
    from .results import read_trials_csv

    rows = read_trials_csv(pathlib.Path(out_dir) / "tasks" / task.name / "trials.csv")
    deaths = error.allowed_failures + 1
    return {
        "task": task,
        "rows": rows,
        "wall_time": math.nan,
        "status": f"failed: {deaths} worker{'s' if deaths > 1 else ''} died while running "
        f"it (allowed-failures {error.allowed_failures})",
        "reason": "KilledWorker: every worker that ran it died (run the sweep again to resume it)",
    }


def summarise(result: dict) -> dict:
    task, rows = result["task"], result["rows"]
    row = {
        "task": task.name,
        "variant": task.variant,
        "scenario": task.scenario,
        "status": result["status"],
        "reason": result.get("reason", ""),
        "trials": len(rows),
        "wall_time": round(result["wall_time"], 3),
    }
    row.update({key: value for key, value in task.swept})
    for metric in ("mu", "position_error", "force_error"):
        values = [r[metric] for r in rows]
        row[f"{metric}_first"] = values[0] if values else math.nan
        row[f"{metric}_last"] = values[-1] if values else math.nan
        row[f"{metric}_half_at"] = trials_to_half(values) if values else None
    row["mu_rises"] = int(mu_rises([r["mu"] for r in rows]).sum())
    return row


def run_sweep(
    path,
    out_dir,
    workers: int | None = None,
    scheduler: str | None = None,
    progress=print,
    connect_timeout: float = CONNECT_TIMEOUT,
    worker_timeout: float = WORKER_TIMEOUT,
) -> tuple[list[dict], list[dict]]:
    """Runs every task of the sweep file on Dask (a local cluster of `workers` processes, or
    the scheduler at `scheduler`) and writes the tables; returns (results, summary). A task
    whose workers all died is in the tables as failed, with the trials it finished. The
    scheduler's address is checked before the file is read (ConfigError); SweepError
    (mm_drake.experiment.cluster) when the cluster cannot be used or every worker is lost."""
    if scheduler:
        check_address(scheduler)
    tasks, spec = load_sweep(path)
    check_custom_compensators(tasks)
    return run_tasks(
        tasks,
        out_dir,
        workers=int(workers or spec.get("workers") or 2),
        scheduler=scheduler,
        progress=progress,
        connect_timeout=connect_timeout,
        worker_timeout=worker_timeout,
    )


def run_tasks(
    tasks,
    out_dir,
    workers: int = 2,
    scheduler: str | None = None,
    progress=print,
    connect_timeout: float = CONNECT_TIMEOUT,
    worker_timeout: float = WORKER_TIMEOUT,
    function=None,
) -> tuple[list[dict], list[dict]]:
    """Runs `tasks` with `function` (default run_task; a module-level function of (task,
    out_dir) returning run_task's dict) on Dask and writes OUT's tables; returns (results,
    summary). With no worker left for `worker_timeout` s the sweep stops: the tables hold the
    finished tasks and, as failed, the others with the trials they left on disk; then
    SweepError (EXIT_WORKERS_LOST)."""
    from dask.distributed import KilledWorker

    if scheduler:
        check_address(scheduler)
    connect_timeout = positive_seconds(connect_timeout, "--connect-timeout")
    worker_timeout = positive_seconds(worker_timeout, "--worker-timeout")
    function = function or run_task
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    results, lost = [], None
    with client_for(scheduler, workers, connect_timeout) as client:
        futures = [
            client.submit(function, task, str(out), key=f"task-{task.name}", pure=False)
            for task in tasks
        ]
        task_of = {future.key: task for future, task in zip(futures, tasks)}

        def report(result):
            results.append(result)
            if progress:
                progress(
                    f"sweep: {result['task'].name}: {result['status']}, "
                    f"{len(result['rows'])} trials, {result['wall_time']:.1f} s "
                    f"({len(results)}/{len(tasks)})"
                )

        try:
            for future in completed(client, futures, worker_timeout):
                try:
                    result = future.result()
                except KilledWorker as error:
                    result = lost_task(task_of[future.key], out, error)
                report(result)
        except WorkersLost as error:
            lost = error
            client.cancel(list(error.pending))
            for future in sorted(error.pending, key=lambda f: f.key):
                report(stranded_task(task_of[future.key], out, error.waited))
    order = {task.name: index for index, task in enumerate(tasks)}
    results.sort(key=lambda r: order[r["task"].name])
    summary = [summarise(r) for r in results]
    _write_tables(out, results, summary)
    where = f"the scheduler at {scheduler}" if scheduler else f"{workers} workers"
    if lost is not None:
        error = SweepError(
            f"sweep: no worker for {lost.waited:.0f} s (--worker-timeout) on {where}: stopped "
            f"with {len(tasks) - len(lost.pending)} of {len(tasks)} tasks finished; the tables "
            f"in {out} hold them; run the same sweep again to resume the rest",
            EXIT_WORKERS_LOST,
        )
        error.results = results  # what finished, and the stranded tasks as failed
        raise error
    if progress:
        progress(
            f"sweep: {len(tasks)} tasks on {where} in "
            f"{time.perf_counter() - started:.1f} s -> {out}"
        )
        failed = [row["task"] for row in summary if row["status"].startswith("failed")]
        if failed:
            progress(
                f"sweep: {len(failed)} failed ({', '.join(failed)}): run the same sweep "
                "again to resume them"
            )
    return results, summary


def stranded_task(task: Task, out_dir, waited: float) -> dict:
    """The result of a task left pending when every worker was lost: the trials it left on
    disk; running the sweep again resumes it."""
    from .results import read_trials_csv

    rows = read_trials_csv(pathlib.Path(out_dir) / "tasks" / task.name / "trials.csv")
    return {
        "task": task,
        "rows": rows,
        "wall_time": math.nan,
        "status": f"failed: no worker for {waited:.0f} s",
        "reason": "every worker was lost (run the sweep again to resume it)",
    }


def _write_tables(out: pathlib.Path, results, summary) -> None:
    swept_keys = sorted({k for r in results for k, _ in r["task"].swept})
    with (out / "sweep.csv").open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            [
                "task",
                "variant",
                "scenario",
                *swept_keys,
                "trial",
                "mu",
                "position_error",
                "force_error",
            ]
        )
        for r in results:
            swept = dict(r["task"].swept)
            for row in r["rows"]:
                writer.writerow(
                    [
                        r["task"].name,
                        r["task"].variant,
                        r["task"].scenario,
                        *[swept.get(k, "") for k in swept_keys],
                        row["trial"],
                        repr(row["mu"]),
                        repr(row["position_error"]),
                        repr(row["force_error"]),
                    ]
                )
    columns = list(dict.fromkeys(k for row in summary for k in row))
    with (out / "summary.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, columns)
        writer.writeheader()
        writer.writerows(summary)
    from .seeds import write_seed_aggregate

    write_seed_aggregate(out / "seeds.csv", out / "summary.csv")
