"""The descent measurement (mm_drake.experiment.descent) on short trials: with the weights frozen
within a
trial (network.update: per_trial) the step's trial and a frozen trial at the same weights have
the same mu; a zero rate leaves the weights where they were; bad input is one line, exit 2."""

import dataclasses as dc

import numpy as np

from mm_drake.config import load_config
from mm_drake.experiment import descent
from mm_drake.experiment.trial_runner import TrialRunner

SHORT = ["simulation.trial_duration=0.2", "simulation.publish_period=0.01"]


def test_the_step_s_trial_is_the_frozen_trial_at_the_same_weights():
    config = load_config("working", SHORT)
    direction, mu = descent.step_direction(config)
    frozen = dc.replace(config, network=dc.replace(config.network, learning_rate=0.0))
    theta = TrialRunner(frozen).weights()[: len(direction)]  # the initial weights
    assert np.linalg.norm(direction) > 0
    assert descent.mu_squared(config, theta) == np.float64(mu) ** 2


def test_bad_input_is_one_line_and_exit_2(capsys):
    assert descent.main(["--config", "working", "--set", "network.learning_rate=-1"]) == 2
    out = capsys.readouterr().out.strip()
    assert out.startswith("mm_drake.experiment.descent: error: network.learning_rate")
    assert "\n" not in out
