"""The closed loop of eq. (6) without learning, checked against its theory (eqs. 7, 14-15)."""

import numpy as np
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig

from mm_drake.config import load_config
from mm_drake.diagram.closed_loop import build_diagram
from mm_drake.paper.table_i import TABLE_I_ESTIMATED, TABLE_I_TRUE
from mm_drake.studies.run import TrialDiverged, TrialRunner
from mm_drake.systems.estimator import kalman_gain

import oracle

RK3 = "simulation.integration_scheme=runge_kutta3"


def one_trial(name, *overrides):
    runner = TrialRunner(load_config(name, overrides))
    log = runner.run_trial(1)
    return runner, log, log.metrics()


def test_exact_model_has_zero_error_with_the_true_acceleration():
    """Eqs. (14)-(15): with exact parameters and v = 0, Delta_v = 0 and so do the errors."""
    # RK3: the theory's zero is then limited by the integrator at 1e-5 deg (RK2: 4e-4 deg)
    _, log, m = one_trial("exact-model", "estimator.kind=exact", RK3)
    # measured: Delta_v 6.2e-5, 9.7e-6 deg, 4.6e-6 N, residual 1.5e-8
    assert np.abs(log.delta_v).max() < 1e-4
    assert m["peak_position_error_deg"] < 1e-5
    assert m["peak_force_error"] < 5e-5
    assert m["peak_residual"] < 2e-7


def test_exact_model_with_the_kalman_estimate():
    """The motion and force are exact; Delta_v is limited only by the estimator's lag."""
    _, _, exact = one_trial("exact-model", RK3)
    _, _, nominal = one_trial("no-compensator")
    assert exact["peak_position_error_deg"] < 1e-4  # measured 9.7e-6
    assert exact["peak_force_error"] < 5e-5  # measured 4.6e-6
    assert exact["mu"] < 0.05 * nominal["mu"]  # measured 0.030


def test_nominal_model_error_matches_the_notes():
    """v = 0, Table I "Estimated": mu 7.11, peak joint errors 1.7 and 2.8 deg, force 0.98."""
    _, log, m = one_trial("no-compensator", "estimator.kind=exact")
    assert m["mu"] == pytest.approx(7.11, rel=0.01)
    assert m["force_error"] == pytest.approx(0.98, rel=0.02)
    peak = np.degrees(np.abs(log.q2_desired - log.state[3:5]).max(axis=1))
    np.testing.assert_allclose(peak, [1.7, 2.8], atol=0.06)
    assert m["peak_residual"] < 1e-7  # measured 9.0e-9
    # the Kalman estimate changes mu only a little: the motion is the same, only Delta_v's
    # acceleration term differs
    _, _, kalman = one_trial("no-compensator")
    assert kalman["position_error"] == pytest.approx(m["position_error"], rel=1e-9)
    assert kalman["mu"] == pytest.approx(m["mu"], rel=0.01)  # measured 8.2e-4


def test_delta_v_equals_eta_minus_v_from_the_true_model():
    """Eq. (7): the measured Delta_v equals eta - v computed with the true parameters."""
    config = load_config(
        "working",
        [
            "estimator.kind=exact",
            "network.acceleration_input=desired",
            "network.init_scale=[1.0, 1.0, 0.05]",
            "network.output_scale=[15, 15, 15, 15, 15]",
            "network.learning_rate=5e-4",
        ],
    )
    diagram = build_diagram(config)
    simulator = Simulator(diagram)
    ApplySimulatorConfig(
        SimulatorConfig(
            integration_scheme="runge_kutta3", max_step_size=0.005, use_error_control=False
        ),
        simulator,
    )
    context = simulator.get_mutable_context()
    plant = diagram.GetSubsystemByName("plant")
    runner_pose = TrialRunner(load_config("no-compensator")).initial_pose
    plant.SetPose(plant.GetMyMutableContextFromRoot(context), runner_pose)
    simulator.Initialize()
    largest_v = 0.0
    for t in (0.1, 0.3, 0.7, 1.2):
        simulator.AdvanceTo(t)
        x = diagram.GetOutputPort("state").Eval(context)
        qddot = plant.GetOutputPort("qddot").Eval(plant.GetMyContextFromRoot(context))
        v = diagram.GetOutputPort("v").Eval(context)
        eta = oracle.model_error(x[3:5], x[8:10], qddot[3:5], TABLE_I_ESTIMATED, TABLE_I_TRUE)
        delta_v = diagram.GetOutputPort("delta_v").Eval(context)
        # equal up to the plant's drift stabilisation (phi ~ 1e-8 off the manifold)
        np.testing.assert_allclose(delta_v, eta - v, rtol=1e-5, atol=1e-5)
        largest_v = max(largest_v, np.abs(v).max())
    assert largest_v > 0.1, "v must be far from zero for this check to mean anything"


def test_monitor_stops_a_diverging_trial():
    runner = TrialRunner(load_config("no-compensator", ["simulation.residual_bound=1e-12"]))
    with pytest.raises(TrialDiverged, match=r"trial 1 diverged at t = .*constraint residual"):
        runner.run_trial(1)


def test_force_sensor_model_changes_only_the_force():
    """A 30 ms first-order force sensor: the motion and mu are those of the exact loop (the
    force term has no E2 component) and the force error changes by under 1.5 %."""
    _, _, exact = one_trial("no-compensator")
    _, _, sensed = one_trial("no-compensator", "force_sensor.time_constant=0.03")
    assert sensed["position_error"] == pytest.approx(exact["position_error"], rel=1e-8)  # 1.1e-9
    assert sensed["force_error"] == pytest.approx(exact["force_error"], rel=0.015)
    assert sensed["force_error"] != exact["force_error"]


def test_kalman_gain_is_the_butterworth_pair():
    for w in (20.0, 100.0, 400.0):
        np.testing.assert_allclose(kalman_gain(w), [np.sqrt(2) * w, w * w], rtol=1e-6)


def test_estimator_error_on_the_nominal_trial():
    """Relative L2 error of the Kalman acceleration estimate at bandwidth 100: about 0.13."""
    runner = TrialRunner(load_config("no-compensator"))
    diagram, context = runner.diagram, runner.context
    plant, estimator = runner.plant, diagram.GetSubsystemByName("estimator")
    runner._reset()
    runner.simulator.Initialize()
    true, est = [], []
    for t in np.arange(0.005, 2.0, 0.005):
        runner.simulator.AdvanceTo(t)
        true.append(plant.GetOutputPort("qddot").Eval(plant.GetMyContextFromRoot(context))[3:])
        est.append(
            estimator.GetOutputPort("acceleration").Eval(estimator.GetMyContextFromRoot(context))
        )
    true, est = np.array(true), np.array(est)
    relative = np.linalg.norm(est - true) / np.linalg.norm(true)
    print(f"Kalman (w = 100) relative L2 acceleration error: {relative:.3f}")
    assert 0.05 < relative < 0.2
