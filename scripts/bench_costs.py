"""What a bench suite costs: per team and law, the CPU time of building its diagram and of one
trial (measured in this process: time.process_time, which a loaded machine inflates far less
than the wall clock), and the suite's total estimated for an idle machine of N cores.

    .venv/bin/python scripts/bench_costs.py --suite standard --cores 2 [--trials 2]

Each (team, law) is measured on seed 0 of its first scenario (`ideal`); the estimate is
sum over the suite's runs of (build + trials x per-trial CPU), divided by the cores (the
tasks are independent, one per worker process). CPU time on a machine shared with other work
is still inflated (caches, hyper-threads): compare one team's figure with the idle one in the
README. Prints figures; asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import time

from mm_drake.config import load_config
from mm_drake.studies.bench import plan
from mm_drake.studies.run import TrialRunner


def measure(task, trials: int) -> tuple[float, float]:
    """(CPU s to build the runner, median CPU s per trial over `trials` trials)."""
    config = load_config(task.config, task.overrides)
    started = time.process_time()
    runner = TrialRunner(config, preconditioner=None)
    build = time.process_time() - started
    costs = []
    for trial in range(1, trials + 1):
        started = time.process_time()
        runner.run_trial(trial)
        costs.append(time.process_time() - started)
    return build, statistics.median(costs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--suite", default="standard")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--trials", type=int, default=2, help="trials measured per law and team")
    args = parser.parse_args()
    suite, laws, tasks = plan([], args.suite)
    runs = {}
    for task in tasks:
        runs.setdefault((task.variant, task.config), []).append(task)
    total = 0.0
    trials_of = {team.config: team.trials for team in suite.teams}
    print(f"suite {suite.version}: {len(tasks)} runs; CPU seconds measured in one process")
    for (law, config), group in runs.items():
        build, per_trial = measure(group[0], args.trials)
        cost = len(group) * (build + trials_of[config] * per_trial)
        total += cost
        print(
            f"  {config:14s} {law:15s} build {build:5.2f} s, {per_trial:6.3f} s per trial x "
            f"{trials_of[config]} trials x {len(group)} runs = {cost:7.1f} s"
        )
    print(
        f"total {total:.0f} CPU s at these costs; on {args.cores} cores ~ "
        f"{total / args.cores / 60:.1f} min (plus the cluster's start, ~10 s, and each task's "
        "own: reading its config, writing its directory)"
    )


if __name__ == "__main__":
    main()
