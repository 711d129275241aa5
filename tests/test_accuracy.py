"""The fast configuration is accurate: mu trial by trial agrees within 1 % with a reference run
at a tight accuracy (RK3 at a ten times smaller step, 0.5 ms), and the constraint residual
stays under 1e-5.

Checked for the `working` config as shipped (runge_kutta3 at the 5 ms step). Measured over 20
trials: within 3.1e-3 of the reference. RK2 at 5 ms, 1.6x cheaper, is 2.4e-2 off with
`working`'s learning rate of 8e-3 (it was within 2e-3 at 5e-4: the learning amplifies the
integration error), and explicit Euler breaks the residual bound; the no-compensator loop, which
does not learn, is checked with RK2 too.
"""

import numpy as np
import pytest

from mm_drake.config import load_config
from mm_drake.studies.run import TrialRunner

REFERENCE = ("simulation.integration_scheme=runge_kutta3", "simulation.step=0.0005")
FAST = {"shipped": ()}


_RUNS = {}  # overrides -> (runner, mu per trial, peak residual per trial), extended on demand


def run(overrides: tuple, trials: int):
    """(mu per trial, peak constraint residual) of the first `trials` trials of `working`."""
    if overrides not in _RUNS:
        _RUNS[overrides] = (TrialRunner(load_config("working", list(overrides))), [], [])
    runner, mus, residuals = _RUNS[overrides]
    for trial in range(len(mus) + 1, trials + 1):
        metrics = runner.run_trial(trial).metrics()
        mus.append(metrics["mu"])
        residuals.append(metrics["peak_residual"])
    return np.array(mus[:trials]), max(residuals[:trials])


def check(fast: str, trials: int):
    mu_ref, _ = run(REFERENCE, trials)
    mu, residual = run(FAST[fast], trials)
    relative = np.abs(mu - mu_ref) / mu_ref
    print(
        f"{fast}: mu {mu[-1]:.6f} vs reference {mu_ref[-1]:.6f} at trial {trials}; "
        f"worst relative difference {relative.max():.2e}; peak residual {residual:.2e}"
    )
    assert relative.max() < 0.01
    assert residual < 1e-5
    assert mu[-1] < mu[0], "the network must learn over these trials for the check to mean much"


def test_rk2_is_accurate_without_learning():
    config = ["network.enabled=false"]
    mu_ref, _ = run(tuple(config) + REFERENCE, 1)
    mu, residual = run(tuple(config) + ("simulation.integration_scheme=runge_kutta2",), 1)
    assert abs(mu[0] - mu_ref[0]) < 1e-3 * mu_ref[0]
    assert residual < 1e-5


@pytest.mark.parametrize("fast", FAST)
def test_mu_matches_a_tight_reference_over_three_trials(fast):
    check(fast, 3)


@pytest.mark.slow
@pytest.mark.parametrize("fast", FAST)
def test_mu_matches_a_tight_reference_over_twenty_trials(fast):
    check(fast, 20)
