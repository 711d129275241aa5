"""`mm-drake bench --verify OUT`: every cell and score of OUT/bench.json computed again, in this
process, from the trial logs the trusted workers wrote (each task's trials.csv and peak torques,
OUT/summary.csv's statuses) and the recorded secret; nothing a law's process wrote is read.

It names, one line each, with the file and the cell:
- a file under OUT/tasks or OUT/bench-plan.json changed, missing or added since the run (the
  sha256 of each is in bench.json's `files`, written when the run ended);
- a value of bench.json (a score, a cell, a run, a law, the hidden plants) other than what the
  logs give;
- a line of leaderboard.md, or cells.csv, other than what bench.json gives; leaderboard.html
  other than it;
- a task's saved config whose hidden plant is not the recorded secret's draw.

What it cannot see: an edit that changes a log, its digest in bench.json and every number that
follows from it consistently; only running the laws again shows that. The sha256 of bench.json,
printed by the bench and by --verify, is what to publish beside a board.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import pathlib
import tempfile
import types

from ..experiment.bench_suite import Law, load_suite
from ..experiment.hidden import draw
from ..experiment.results import ResultsError, read_trials_csv
from .bench import file_digests, measure, read_bench, suite_column, write_csv_cells

VALUES = ("scores", "cells", "transfer_cells", "laws", "suite", "suite_digest", "seeds", "teams")


def file_digest(path) -> str:
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def verify(out) -> list[str]:
    """The problems found in the bench directory `out` (empty: it verifies)."""
    out = pathlib.Path(out)
    if not (out / "bench.json").is_file():
        raise ResultsError(f"--verify: {out} holds no bench.json")
    data = read_bench(out / "bench.json", "--verify")
    problems = _files(out, data)
    suite = load_suite(data["suite"].rsplit("-", 1)[0])
    if suite.version != data["suite"] or suite.digest != data.get("suite_digest"):
        return problems + [
            f"bench.json: suite {data['suite']} is not this package's ({suite.version}, "
            "another file): verify it with the version that ran it"
        ]
    try:
        plan = json.loads((out / "bench-plan.json").read_text())
        again, unreadable = _measure_again(out, suite, data, plan)
    except (OSError, ValueError, KeyError, csv.Error) as error:  # a file gone or not ours
        what = getattr(error, "filename", None) or type(error).__name__
        return problems + [f"cannot compute the board again: {what}: {error}"]
    problems += unreadable
    for key in VALUES:
        problems += _differences("bench.json", key, data.get(key), again.get(key))
    problems += _hidden(out, suite, data)
    problems += _boards(out, data)
    return problems


def _files(out: pathlib.Path, data: dict) -> list[str]:
    recorded = data.get("files")
    if not isinstance(recorded, dict):
        return ["bench.json: no `files` digests (a bench before --verify, or edited)"]
    found = file_digests(out)
    problems = []
    for name in sorted(set(recorded) | set(found)):
        if name not in found:
            problems.append(f"{name}: missing (bench.json lists it)")
        elif name not in recorded:
            problems.append(f"{name}: not part of the run (bench.json does not list it)")
        elif found[name] != recorded[name]:
            problems.append(f"{name}: changed since the run (its sha256 is not bench.json's)")
    return problems


def _measure_again(out: pathlib.Path, suite, data: dict, plan: dict) -> dict:
    statuses = {}
    with open(out / "summary.csv", newline="") as handle:
        for row in csv.DictReader(handle):
            statuses[row["task"]] = (row["status"], row.get("reason", ""))
    results, unreadable = [], []
    for task, (status, reason) in statuses.items():
        try:
            rows = read_trials_csv(out / "tasks" / task / "trials.csv")
        except ResultsError as error:
            unreadable.append(f"tasks/{task}/trials.csv: {' '.join(str(error).split())[:200]}")
            rows = []
        results.append(
            {
                "task": types.SimpleNamespace(name=task),
                "rows": rows,
                "status": status,
                "reason": reason,
            }
        )
    laws = [
        Law(law["name"], law["kind"], law["source"], law["about"], (), law["digest"])
        for law in data["laws"]
    ]
    suite = suite_column(suite, data.get("only"))
    again = measure(suite, laws, [], results, plan.get("configs", {}), out)
    for law, entry in data["scores"].items():  # a law left out at its check: its line, as run
        if "failed" in entry and law in again["scores"]:
            again["scores"][law].setdefault("failed", entry["failed"])
    return json.loads(json.dumps(_nulls(again), allow_nan=False)), unreadable


def _nulls(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _nulls(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_nulls(v) for v in value]
    return value


def _differences(file: str, where: str, theirs, mine) -> list[str]:
    """One line per value that differs, naming where (a cell by its law, team and scenario)."""
    if isinstance(theirs, dict) and isinstance(mine, dict):
        out = []
        for key in sorted(set(theirs) | set(mine), key=str):
            out += _differences(file, f"{where}.{key}", theirs.get(key), mine.get(key))
        return out
    if isinstance(theirs, list) and isinstance(mine, list) and len(theirs) == len(mine):
        out = []
        for index, (a, b) in enumerate(zip(theirs, mine)):
            label = _label(b) or str(index)
            out += _differences(file, f"{where}[{label}]", a, b)
        return out
    if _same(theirs, mine):
        return []
    return [f"{file}: {where} is {_short(theirs)}, the logs give {_short(mine)}"]


def _label(item) -> str:
    if isinstance(item, dict):
        if "law" in item and "team" in item:
            return f"{item['law']}@{item['team']}@{item.get('scenario', 'transfer')}"
        if "task" in item:
            return str(item["task"])
        if "name" in item:
            return str(item["name"])
    return ""


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-300)
    return a == b


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _hidden(out: pathlib.Path, suite, data: dict) -> list[str]:
    from ..config.schema import ConfigError, load_config

    if suite.hidden is None:
        return ["bench.json: has hidden plants, the suite none"] if "hidden" in data else []
    hidden = data.get("hidden")
    if not isinstance(hidden, dict) or not isinstance(hidden.get("secret"), str):
        return ["bench.json: hidden: no recorded secret (the suite hides the plant)"]
    problems, plants = [], hidden.get("plants", {})
    for key, plant in plants.items():
        team, _, seed = key.partition("__seed=")
        joints = len(plant.get("base_viscous", []))
        expected = draw(hidden["secret"], suite.version, team, int(seed), suite.hidden, joints)
        if plant != expected:
            problems.append(f"bench.json: hidden.plants[{key}] is not the secret's draw")
    for folder in sorted((out / "tasks").iterdir()) if (out / "tasks").is_dir() else []:
        team = folder.name.split("@")[1]
        seed = folder.name.rpartition("__seed=")[2]
        expected = plants.get(f"{team}__seed={seed}")
        try:
            config = load_config(str(folder / "config.yaml"))
        except (OSError, ConfigError) as error:
            problems.append(f"tasks/{folder.name}/config.yaml: unreadable ({error})")
            continue
        sc = config.scenario
        given = {
            "mass_scale": sc.mass_scale,
            "base_payload": sc.base_payload,
            "base_viscous": list(sc.base_viscous),
        }
        if expected is None or given != expected:
            problems.append(
                f"tasks/{folder.name}/config.yaml: its plant is not the hidden draw of "
                f"{team} seed {seed}"
            )
    return problems


def _boards(out: pathlib.Path, data: dict) -> list[str]:
    from ..report.bench_board import html_page, markdown

    with tempfile.TemporaryDirectory() as folder:
        again = pathlib.Path(folder) / "cells.csv"
        write_csv_cells(data, again)
        cells = again.read_text()
    problems = []
    for name, text in (
        ("leaderboard.md", markdown(data)),
        ("leaderboard.html", html_page(data)),
        ("cells.csv", cells),
    ):
        path = out / name
        if not path.is_file():
            problems.append(f"{name}: missing")
        elif (line := _first_difference(path.read_text(), text)) is not None:
            problems.append(f"{name}: {line}")
    return problems


def _first_difference(theirs: str, mine: str) -> str | None:
    """Where the file's text first departs from what bench.json gives; None where it does not."""
    theirs, mine = theirs.splitlines(), mine.splitlines()
    for number, (a, b) in enumerate(zip(theirs, mine), start=1):
        if a != b:
            return f"line {number} is not what bench.json gives"
    if len(mine) != len(theirs):
        return f"{len(theirs)} lines, bench.json gives {len(mine)}"
    return None
