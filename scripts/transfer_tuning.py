"""The network's tuning for transfer (mm_drake.studies.transfer_tuning): each variant trained on
task-family's family and scored on its held-out tasks against the uncompensated loop, on the
tuning seeds 100 and 101 only (the suites use 0 to 4). Prints a table; asserts nothing.

    .venv/bin/python scripts/transfer_tuning.py [--base task-family] [--workers 2]
"""

from __future__ import annotations

import argparse
import time

from mm_drake.studies.transfer_tuning import tune

# name -> (law, settings laid over it): the hypotheses of why the network trails (BASELINES.md)
VARIANTS = {
    "network (working)": ("network", []),
    "robust": ("robust", []),
    "ilc": ("ilc", []),
    "network, rate / 10": ("network", ["network.learning_rate=8e-4"]),
    "network, desired acceleration": ("network", ["network.acceleration_input=desired"]),
    "network, per-trial update": ("network", ["network.update=per_trial"]),
    "network, dead zone 5": ("network", ["network.dead_zone=5.0"]),
    "network, probe preconditioner": ("network", ["network.preconditioner=probe"]),
    "network, projection |Theta - Theta0| <= 2": (
        "network",
        ["network.weight_bound=2.0", "network.leakage_target=initial"],
    ),
    "robust, probe preconditioner": ("robust", ["network.preconditioner=probe"]),
    "robust, rate / 10": ("robust", ["network.learning_rate=9e-7"]),
    # round 2: the rate, found the main factor in round 1
    "robust, rate / 3": ("robust", ["network.learning_rate=3e-6"]),
    "robust, rate / 30": ("robust", ["network.learning_rate=3e-7"]),
    "robust, rate / 100": ("robust", ["network.learning_rate=9e-8"]),
    "network, rate / 30": ("network", ["network.learning_rate=2.7e-4"]),
    "network, rate / 100": ("network", ["network.learning_rate=8e-5"]),
    "robust, rate / 10, harmonic schedule": (
        "robust",
        ["network.learning_rate=9e-7", "network.rate_schedule=harmonic", "network.rate_trials=10"],
    ),
    "robust, rate / 10, e-modification 0.01": (
        "robust",
        ["network.learning_rate=9e-7", "network.e_modification=0.01"],
    ),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="task-family")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--only", nargs="*", help="variant names (default: all)")
    args = parser.parse_args()
    variants = {k: v for k, v in VARIANTS.items() if not args.only or k in args.only}
    started = time.perf_counter()
    results = tune(args.base, variants, workers=args.workers)
    print(f"| variant ({args.base}, tuning seeds 100, 101) | transfer | per seed |")
    print("|---|---|---|")
    for name, (score, runs) in sorted(results.items(), key=lambda kv: kv[1][0]):
        seeds = ", ".join(f"{r:.3g}" + (f" (diverged at {d})" if d else "") for r, d in runs)
        print(f"| {name} | {score:.3g} | {seeds} |")
    print(f"({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
