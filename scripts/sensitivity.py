"""Measures D = d(Delta_v)/dv of the closed loop (mm_drake.sensitivity) for a config and prints
it with its eigenvalues and those of its symmetric part (README, "The ambition")."""
import argparse

import numpy as np

from mm_drake.config import load_config
from mm_drake.sensitivity import control_error_sensitivity


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--config", default="no-compensator")
    parser.add_argument("--eps", type=float, default=0.05, help="size of the constant v probe")
    args = parser.parse_args()
    D, _, _ = control_error_sensitivity(load_config(args.config), args.eps)
    np.set_printoptions(precision=3, suppress=True)
    print("D = d(Delta_v)/dv averaged over the trial (t >= 0.1 s):")
    print(D)
    print("eigenvalues of D:", np.sort_complex(np.linalg.eigvals(D)))
    print("eigenvalues of (D + D^T)/2:", np.linalg.eigvalsh(0.5 * (D + D.T)))


if __name__ == "__main__":
    main()
