"""Is a learning law's step a descent direction for mu_p^2? Measured on the closed loop.

In the setting of Theorem 2's proof the weights hold still within a trial and change by
Delta_Theta = lambda_p integral (dv/dTheta)^T P Delta_v dt at its end (`network.update:
per_trial`). To first order, mu_(p+1)^2 - mu_p^2 = lambda_p s, with s the directional derivative
of mu^2 along the step's direction d = Delta_Theta / lambda_p. This measures d (one trial) and s
by a central difference (two trials with frozen weights at Theta +- h d / |d|), for the law of
`config` (its preconditioner, dead zone, ...): s < 0 where the step lowers mu^2.

    python -m mm_drake.experiment.descent --config working --set network.preconditioner=probe
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from ..config.schema import Config
from .sensitivity import probe_preconditioner
from .trial_runner import TrialRunner


def _frozen(config: Config, rate: float) -> Config:
    return dc.replace(
        config, network=dc.replace(config.network, update="per_trial", learning_rate=rate)
    )


def step_direction(config: Config, theta=None, preconditioner=None) -> tuple[np.ndarray, float]:
    """(d, mu at Theta): the per-trial step of config's law from Theta (default: its initial
    weights) divided by its rate, and trial 1's mu there. `preconditioner`: what the law asks
    for (mm_drake.experiment.sensitivity.probe_preconditioner)."""
    runner = TrialRunner(_frozen(config, 1.0), preconditioner=preconditioner)
    n = runner.compensator.spec.size
    start = runner.weights()[:n] if theta is None else np.asarray(theta, dtype=float)
    runner.set_weights(np.concatenate([start, np.zeros(n)]))
    log = runner.run_trial(1)
    return runner.weights()[:n] - start, log.metrics()["mu"]


def mu_squared(config: Config, theta, preconditioner=None) -> float:
    """mu^2 of trial 1 with the weights frozen at theta."""
    runner = TrialRunner(_frozen(config, 0.0), preconditioner=preconditioner)
    runner.set_weights(np.concatenate([theta, np.zeros(len(theta))]))
    return runner.run_trial(1).metrics()["mu"] ** 2


def descent_slope(config: Config, theta=None, h: float = 1e-3) -> dict:
    """The step's direction d from theta and s = d(mu^2)/d(step) along d / |d| (central
    difference, step h in weight space); s |d| is d(mu^2)/d(lambda) at lambda = 0."""
    P = probe_preconditioner(config)  # measured once, the same for every trial here
    direction, mu = step_direction(config, theta, P)
    if theta is None:
        theta = TrialRunner(_frozen(config, 0.0), preconditioner=P).weights()[: len(direction)]
    norm = float(np.linalg.norm(direction))
    unit = direction / norm
    slope = (mu_squared(config, theta + h * unit, P) - mu_squared(config, theta - h * unit, P)) / (
        2 * h
    )
    return {"mu": mu, "step_norm": norm, "slope": slope, "rate_slope": slope * norm}


def main(argv=None) -> int:
    import argparse

    from ..config.schema import ConfigError, load_config

    parser = argparse.ArgumentParser(
        prog="python -m mm_drake.experiment.descent", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--config", default="working")
    parser.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    parser.add_argument("--h", type=float, default=1e-3, help="finite-difference step")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config, args.set)
    except ConfigError as error:
        print(f"mm_drake.experiment.descent: error: {error}")
        return 2
    result = descent_slope(config, h=args.h)
    print(
        f"mu at Theta_0 {result['mu']:.4f}; |d| {result['step_norm']:.4g}; "
        f"d(mu^2)/d(step) along d {result['slope']:.4g} "
        f"({'descent' if result['slope'] < 0 else 'ascent'}); "
        f"d(mu^2)/d(lambda) {result['rate_slope']:.4g}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
