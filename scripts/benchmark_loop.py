"""What the real control loop costs (docs/PERFORMANCE.md, "The real loop"): s per trial of
one team's loop, continuous and sampled, in the same process one after the other, with how many
times the controller's model and the plant's solve run per trial and how many integrator steps
a trial takes. Prints figures, asserts nothing.

    python scripts/benchmark_loop.py --config ur5-pair --trials 5
    python scripts/benchmark.py --loop 5            (the same, from the benchmark's entry)
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mm_drake.config.scenarios import IDEAL_LOOP, REAL_LOOP
from mm_drake.config.schema import load_config
from mm_drake.studies.run import TrialRunner

RK2 = "simulation.simulator.integration_scheme=runge_kutta2"
# label -> overrides laid over the config (ideal loop first: the config's own may be real)
CASES = {
    "continuous, ideal (the paper's loop; RK3, 5 ms step)": IDEAL_LOOP,
    "continuous, 30 ms force sensor": [*IDEAL_LOOP, "force_sensor.time_constant=0.03"],
    "continuous, 30 ms force sensor, 1 ms step": [
        *IDEAL_LOOP,
        "force_sensor.time_constant=0.03",
        "simulation.simulator.max_step_size=0.001",
    ],
    "sampled 1 kHz, no delay, 30 ms force sensor": [
        *IDEAL_LOOP,
        "loop.rate=sampled",
        "force_sensor.time_constant=0.03",
    ],
    "sampled 1 kHz, the real loop (real-loop)": REAL_LOOP,
    "sampled 1 kHz, the real loop, RK2": [*REAL_LOOP, RK2],
}


def _counted(obj, name: str, counts: dict, key: str):
    real = getattr(obj, name)

    def wrapper(*args, **kwargs):
        counts[key] += 1
        return real(*args, **kwargs)

    setattr(obj, name, wrapper)


def measure(config_name: str, overrides, trials: int) -> dict:
    """Median s per trial over `trials` trials (after one untimed), and per trial: the
    controller's model calls, the plant's solves and the integrator's steps; mu of the last."""
    runner = TrialRunner(load_config(config_name, list(overrides)))
    runner.run_trial(1)  # compiled kernels loaded, caches warm
    team = runner.team
    counts = {"controller": 0, "plant": 0}
    _counted(team, "controller_model", counts, "controller")
    _counted(team, "plant_outputs", counts, "plant")
    times = []
    for trial in range(2, trials + 2):
        runner.simulator.ResetStatistics()
        start = time.perf_counter()
        log = runner.run_trial(trial)
        times.append(time.perf_counter() - start)
    steps = runner.simulator.get_num_steps_taken()  # the last trial's
    return {
        "s_per_trial": float(np.median(times)),
        "controller": counts["controller"] / trials,
        "plant": counts["plant"] / trials,
        "steps": steps,
        "mu": log.metrics()["mu"],
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="ur5-pair", help="a team's config (default ur5-pair)")
    parser.add_argument("--trials", type=int, default=5, help="trials timed per case (default 5)")
    args = parser.parse_args(argv)
    print(f"{args.config}: s per trial (median of {args.trials}), per trial counts\n")
    print(
        "| loop | s / trial | x the paper's loop | controller evaluations | plant solves | "
        "integrator steps | mu (last trial) |"
    )
    print("|---|---|---|---|---|---|---|")
    base = None
    for label, overrides in CASES.items():
        m = measure(args.config, overrides, args.trials)
        base = base or m["s_per_trial"]
        print(
            f"| {label} | {m['s_per_trial']:.3f} | {m['s_per_trial'] / base:.2f} | "
            f"{m['controller']:.0f} | {m['plant']:.0f} | {m['steps']} | {m['mu']:.4f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
