"""What running a law apart from the plant costs (mm_drake.systems.isolated): s per trial of the
paper's pair (`working`, 2 s trials) with a custom law in-process and isolated, and the start of
the law's process; then the project's network in-process and through the interface on a 200 Hz
sampled loop, mu per trial. Prints tables; nothing is asserted (tests/test_isolation.py checks
the rows of a law that samples itself).

    .venv/bin/python scripts/benchmark_isolation.py [--trials N]
"""

import argparse
import time

from mm_drake.config.schema import load_config
from mm_drake.experiment.trial_runner import TrialRunner

LAWS = {
    "integral (continuous state)": "mm_drake.examples.integral:make_compensator",
    "discrete (5 ms updates)": "tests/custom_laws.py:discrete",
}


def config(factory: str, isolated: bool, period: float):
    return load_config(
        "working",
        [
            "network.enabled=false",
            "baseline.kind=custom",
            f'baseline.factory="{factory}"',
            f"baseline.isolated={'true' if isolated else 'false'}",
            f"baseline.exchange_period={period}",
        ],
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=5)
    args = parser.parse_args()
    print("| law | where | exchange period | build (s) | s per trial |")
    print("|---|---|---|---|---|")
    for label, factory in LAWS.items():
        for isolated, period in ((False, 0.001), (True, 0.005), (True, 0.001)):
            started = time.perf_counter()
            runner = TrialRunner(config(factory, isolated, period))
            build = time.perf_counter() - started
            started = time.perf_counter()
            for trial in range(1, args.trials + 1):
                runner.run_trial(trial)
            per_trial = (time.perf_counter() - started) / args.trials
            where = "isolated" if isolated else "in-process"
            shown = f"{period * 1e3:g} ms" if isolated else "-"
            print(f"| {label} | {where} | {shown} | {build:.2f} | {per_trial:.3f} |")
    sampled = ["loop.rate=sampled", "loop.period=0.005", "force_sensor.time_constant=0.03"]
    through = [
        "network.enabled=false",
        "baseline.kind=custom",
        'baseline.factory="tests/custom_laws.py:working_network"',
        "baseline.isolated=true",
    ]
    print("\n| the network, 200 Hz loop | " + " | ".join(f"mu_{p}" for p in (1, 2, 3)) + " |")
    print("|---|---|---|---|")
    for label, sets in (("in-process", sampled), ("through the interface", sampled + through)):
        runner = TrialRunner(load_config("working", sets))
        mu = [runner.run_trial(p).metrics()["mu"] for p in (1, 2, 3)]
        print(f"| {label} | " + " | ".join(f"{m:.4f}" for m in mu) + " |")


if __name__ == "__main__":
    main()
