"""The plain numpy closed loop (mm_drake.testing.numpy_loop) against the Drake diagram: an
independent
check of the whole loop (plant, controller, estimator, network and its learning law)."""

import numpy as np
import pytest

from mm_drake.config import load_config
from mm_drake.studies.run import TrialRunner
from mm_drake.testing.numpy_loop import run_numpy_loop


def drake_metrics(config, trials):
    runner = TrialRunner(config)
    return [runner.run_trial(p).metrics() for p in range(1, trials + 1)]


def relative(a, b):
    return abs(a - b) / abs(b)


def test_rk4_loop_agrees_with_the_diagram_over_three_trials_of_working():
    """RK4 (the numpy reference) against the diagram's RK3, both at 5 ms: mu, position and
    force errors of each of the first 3 trials within 1 % (the learning carries over)."""
    config = load_config("working")
    drake = drake_metrics(config, 3)
    numpy = run_numpy_loop(config, 3).rows
    for ours, theirs in zip(numpy, drake):
        for key in ("mu", "position_error", "force_error"):
            assert relative(ours[key], theirs[key]) < 0.01, (ours["trial"], key)
    # the learning acts: trial 2 differs from trial 1 in both loops alike
    assert relative(numpy[1]["mu"], numpy[0]["mu"]) > 0.05


@pytest.mark.parametrize(
    "name, overrides",
    [
        ("working", []),
        (
            "working",
            [
                "estimator.kind=exact",
                "network.acceleration_input=desired",
                "network.hidden_sizes=[8, 6, 7]",
                "network.hidden_scale=1.5",
                "network.init_scale=[1.0, 1.0, 1.0, 0.0]",
            ],
        ),
        (
            "working",
            ["network.biases=false", "network.normalize_inputs=false", "estimator.bandwidth=50"],
        ),
        ("no-compensator", ["estimator.kind=exact", "simulation.baumgarte=5"]),
    ],
)
def test_rk3_loop_equals_the_diagram(name, overrides):
    """With Drake's own RK3 tableau the two loops take the same steps of the same equations:
    mu, position and force errors agree to rounding, trial after trial."""
    config = load_config(name, overrides)
    trials = 2 if config.network.enabled else 1
    drake = drake_metrics(config, trials)
    numpy = run_numpy_loop(config, trials, scheme="rk3").rows
    for ours, theirs in zip(numpy, drake):
        for key in ("mu", "position_error", "force_error", "peak_force_error"):
            assert relative(ours[key], theirs[key]) < 1e-9, (ours["trial"], key)


def test_no_compensator_trial_matches_the_notes():
    """v = 0 on Table I "Estimated": mu 7.11, peak joint errors 1.7 deg (q21) and 2.8 deg (q22),
    L2 force error 0.98 (paper-notes), and the diagram's numbers within 1 %."""
    config = load_config("no-compensator")
    row = run_numpy_loop(config, 1).rows[0]
    assert row["mu"] == pytest.approx(7.11, rel=0.01)
    assert row["peak_position_error_q21_deg"] == pytest.approx(1.7, abs=0.06)
    assert row["peak_position_error_q22_deg"] == pytest.approx(2.8, abs=0.06)
    assert row["force_error"] == pytest.approx(0.98, rel=0.02)
    assert row["peak_residual"] < 1e-5
    theirs = drake_metrics(config, 1)[0]
    for key in ("mu", "position_error", "force_error", "peak_position_error_deg"):
        assert relative(row[key], theirs[key]) < 0.01, key


def test_rows_and_weights():
    config = load_config("working", ["simulation.trial_duration=0.1"])
    run = run_numpy_loop(config, 2)
    assert [r["trial"] for r in run.rows] == [1, 2]
    assert run.wall_time >= sum(r["wall_time"] for r in run.rows) > 0
    assert run.theta.shape == (6 * 20 + 20 + 20 * 20 + 20 + 20 * 5 + 5,)
    assert run.rows[1]["weight_norm"] == pytest.approx(np.linalg.norm(run.theta))
    assert run.rows[0]["max_weight_change"] > 0


@pytest.mark.parametrize(
    "overrides, field",
    [
        (["network.enabled=false", "baseline.kind=ilc"], "baseline.kind"),
        (["scenario.noise_q=0.001"], "scenario.noise_q"),
        (["scenario.payload_mass=1.0", "scenario.payload_trial=2"], "scenario.payload_mass"),
        (["force_sensor.time_constant=0.03"], "force_sensor.time_constant"),
        (["network.update=per_trial"], "network.update"),
        (["simulation.publish_period=0.01"], "simulation.publish_period"),
        (["simulation.trial_duration=0.0123"], "simulation.trial_duration"),
    ],
)
def test_refuses_what_it_does_not_model(overrides, field):
    config = load_config("working", overrides)
    with pytest.raises(ValueError, match=rf"^{field}: the numpy loop supports only") as error:
        run_numpy_loop(config, 1)
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("trials", [0, -1, 1.5, True, "3"])
def test_refuses_a_bad_trial_count(trials):
    with pytest.raises(ValueError, match=r"^trials: must be an integer >= 1"):
        run_numpy_loop(load_config("no-compensator"), trials)


def test_refuses_bad_arguments():
    config = load_config("working")
    with pytest.raises(ValueError, match=r"^scheme: must be one of rk4, rk3, got 'euler'"):
        run_numpy_loop(config, 1, scheme="euler")
    with pytest.raises(ValueError, match=r"^theta0: must have 665 weights"):
        run_numpy_loop(config, 1, theta0=np.zeros(3))
    with pytest.raises(TypeError, match=r"^config: must be a mm_drake.config.schema.Config"):
        run_numpy_loop({"trials": 1}, 1)
