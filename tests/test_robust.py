"""The `robust` config against the named `wear` scenario (the comparison sweep's): it keeps
learning where `working` drives robot 1 to a singular pose in trial 1."""

import pytest

from mm_drake.config import load_config
from mm_drake.config.scenarios import scenario_overrides
from mm_drake.studies.run import TrialDiverged, TrialRunner


def wear_overrides():
    return scenario_overrides("wear")


@pytest.mark.slow
def test_robust_learns_through_growing_friction_where_working_fails():
    runner = TrialRunner(load_config("working", wear_overrides()))
    with pytest.raises(TrialDiverged) as error:
        runner.run_trial(1)
    assert error.value.trial == 1
    runner = TrialRunner(load_config("robust", wear_overrides()))
    mu = [runner.run_trial(p).metrics()["mu"] for p in range(1, 21)]
    assert mu[-1] < 0.5 * mu[0]
