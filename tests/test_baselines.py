"""The baselines in the compensator's place, on a few trials."""

import numpy as np
import pytest

from mm_drake.config.schema import ConfigError, load_config
from mm_drake.studies.run import run_experiment
from mm_drake.systems.ilc import ilc_update


def test_ilc_reduces_the_error_of_a_repeated_trial():
    rows = run_experiment(load_config("ilc", ["trials=4"]))
    mu = [r["mu"] for r in rows]
    assert mu[0] == pytest.approx(7.10, rel=0.01)  # trial 1: nothing learned yet
    assert all(b < 0.8 * a for a, b in zip(mu, mu[1:]))
    assert rows[-1]["position_error"] < 0.5 * rows[0]["position_error"]
    assert rows[-1]["force_error"] < 0.5 * rows[0]["force_error"]


def test_ilc_update_is_a_zero_phase_filtered_step():
    table = np.zeros((5, 11))
    delta_v = np.tile(np.arange(11.0), (5, 1))
    np.testing.assert_allclose(ilc_update(table, delta_v, 0.5, 1), 0.5 * delta_v)
    smoothed = ilc_update(table, delta_v, 1.0, 3)
    np.testing.assert_allclose(smoothed[:, 1:-1], delta_v[:, 1:-1])  # a ramp is kept: no lag
    spike = np.zeros((5, 11))
    spike[:, 5] = 3.0
    np.testing.assert_allclose(ilc_update(table, spike, 1.0, 3)[:, 4:7], 1.0)


def test_exact_model_baseline_stays_at_zero_error():
    # RK3: the theory's zero is then limited by the integrator at 1e-5 deg (RK2: 4e-4 deg)
    rows = run_experiment(
        load_config(
            "exact-model",
            ["trials=2", "estimator.kind=exact", "simulation.integration_scheme=runge_kutta3"],
        )
    )
    assert max(r["peak_position_error_deg"] for r in rows) < 1e-5
    assert max(r["peak_force_error"] for r in rows) < 1e-4


def test_adaptive_baseline_learns_and_stays_bounded():
    rows = run_experiment(load_config("adaptive", ["trials=3"]))
    assert rows[-1]["mu"] < 0.8 * rows[0]["mu"]
    assert all(np.isfinite(r["weight_norm"]) and r["weight_norm"] < 100 for r in rows)


def test_baseline_needs_the_network_off():
    with pytest.raises(ConfigError, match="baseline.kind"):
        load_config("working", ["baseline.kind=ilc"])


def test_ilc_table_survives_resume(tmp_path):
    full = run_experiment(load_config("ilc", ["trials=3"]), tmp_path / "a")
    run_experiment(load_config("ilc", ["trials=2"]), tmp_path / "b")
    rest = run_experiment(load_config("ilc", ["trials=3"]), tmp_path / "b", resume=True)
    assert [r["trial"] for r in rest] == [3]
    assert rest[0]["mu"] == full[2]["mu"]


def test_per_trial_update_holds_the_weights_within_a_trial(tmp_path):
    """network.update=per_trial: the weights are constant during a trial and change at its end
    by what eq. (16) accumulated; trial 1 (output layer 0, so v = 0) is the uncompensated loop."""
    config = load_config(
        "working",
        ["trials=2", "network.update=per_trial", "network.learning_rate=5e-4", "keep_logs=[1]"],
    )
    rows = run_experiment(config, tmp_path)
    with np.load(tmp_path / "logs" / "trial_0001.npz") as log:
        weights = log["weights"]
    np.testing.assert_array_equal(weights, weights[:, :1] * np.ones((1, weights.shape[1])))
    uncompensated = run_experiment(load_config("no-compensator", ["trials=1"]))[0]["mu"]
    assert rows[0]["mu"] == pytest.approx(uncompensated, rel=1e-12)
    assert rows[0]["max_weight_change"] > 1e-4
    assert rows[1]["mu"] < rows[0]["mu"]
    saved = np.load(tmp_path / "weights" / "trial_0001.npy")
    np.testing.assert_array_equal(saved[weights.shape[0] :], 0.0)  # nothing left accumulated
    np.testing.assert_array_equal(
        saved[: weights.shape[0]], np.load(tmp_path / "logs" / "trial_0002.npz")["weights"][:, 0]
    )
