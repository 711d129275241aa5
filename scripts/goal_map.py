"""Where the paper's uncompensated loop survives a changed goal: one trial of `no-compensator`
(the nominal controller, v = 0) to each goal q2 on a grid around (70, 60) deg, printed as a map
(. finished, X diverged, - refused by the config's checks: out of reach or singular). Asserts
nothing.

    .venv/bin/python scripts/goal_map.py [--step 2]
"""

from __future__ import annotations

import argparse

import numpy as np

from mm_drake.config.schema import ConfigError, load_config
from mm_drake.experiment.trial_runner import TrialDiverged, TrialRunner


def cell(q21: float, q22: float) -> str:
    try:
        config = load_config("no-compensator", [f"trajectory.q2_final_deg=[{q21}, {q22}]"])
        TrialRunner(config).run_trial(1)
    except TrialDiverged:
        return "X"
    except ConfigError:
        return "-"
    return "."


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--step", type=float, default=2.0, help="grid step (deg)")
    args = parser.parse_args()
    columns = np.arange(52.0, 68.0 + 1e-9, args.step)
    print("goal q21 (rows) x q22 (columns) in deg; the paper's goal is (70, 60)")
    print("      " + " ".join(f"{b:4.0f}" for b in columns))
    for a in np.arange(62.0, 78.0 + 1e-9, args.step):
        print(f"{a:4.0f}: " + " ".join(f"{cell(a, b):>4}" for b in columns), flush=True)


if __name__ == "__main__":
    main()
