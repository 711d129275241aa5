"""Robustness scenarios change the true plant and the sensors, and nothing else."""

import numpy as np
import pytest

from mm_drake.config.schema import ConfigError, load_config
from mm_drake.diagram.closed_loop import build_diagram
from mm_drake.paper import dynamics, kinematics
from mm_drake.paper.table_i import TABLE_I_TRUE
from mm_drake.studies.run import TrialRunner
from mm_drake.systems import faults


def destinations(diagram, system_name):
    """(system name, input port name) fed by any output of the named system."""
    source = diagram.GetSubsystemByName(system_name)
    out = set()
    for (dst, dst_port), (src, _) in diagram.connection_map().items():
        if src.get_name() == source.get_name():
            out.add((dst.get_name(), dst.get_input_port(dst_port).get_name()))
    return out


FRICTION = [
    "scenario.friction_viscous=[0.5, 0.5, 0.5, 0.5, 0.5]",
    "scenario.friction_coulomb=[0.2, 0.2, 0.2, 0.2, 0.2]",
]
NOISE = [
    "scenario.noise_q=0.001",
    "scenario.noise_qdot=0.01",
    "scenario.noise_lambda=0.1",
    "force_sensor.time_constant=0.03",
]


def test_friction_enters_the_plant_and_nowhere_else():
    diagram = build_diagram(load_config("working", FRICTION))
    assert destinations(diagram, "friction") == {("joint_torque", "u1")}
    assert destinations(diagram, "joint_torque") == {("plant", "tau")}
    assert ("joint_torque", "u0") in destinations(diagram, "controller")


def test_noise_enters_the_sensors_and_nowhere_else():
    diagram = build_diagram(load_config("working", NOISE))
    assert destinations(diagram, "measured_state") == {
        ("controller", "state"),
        ("estimator", "state"),
        ("compensator", "state"),
    }
    assert destinations(diagram, "measured_lambda") == {("force_sensor", "u0")}
    plant_state_readers = {d for d, _ in destinations(diagram, "plant")}
    assert "controller" not in plant_state_readers and "estimator" not in plant_state_readers
    # the loggers and the monitor read the true plant
    assert ("state_log", "data") in destinations(diagram, "plant")


def test_noise_is_drawn_afresh_each_trial_and_reproducibly():
    def two_trials():
        runner = TrialRunner(load_config("no-compensator", NOISE))
        return [runner.run_trial(p).metrics()["mu"] for p in (1, 2)]

    first, again = two_trials(), two_trials()
    assert first == again
    assert first[0] != first[1]
    clean = TrialRunner(load_config("no-compensator")).run_trial(1).metrics()["mu"]
    assert first[0] != pytest.approx(clean, rel=1e-3)


def test_friction_grows_over_trials():
    config = load_config("no-compensator", FRICTION + ["scenario.friction_growth=0.5"])
    runner = TrialRunner(config)
    errors = [runner.run_trial(p).metrics()["position_error"] for p in (1, 2, 3)]
    assert errors[0] < errors[1] < errors[2]
    assert faults.friction_scale(3, 0.5) == 2.0


def test_friction_torque_opposes_motion():
    qdot = np.array([1.0, -2.0, 0.0, 0.5, -1e-4])
    tau = faults.friction_torque(qdot, [0.5] * 5, [0.2] * 5)
    assert np.all(tau * qdot <= 0) and tau[2] == 0
    assert tau[0] == pytest.approx(-0.5 - 0.2, abs=1e-6)


def test_payload_adds_the_kinetic_energy_of_a_tip_mass(rng):
    """KE(with payload) - KE = 1/2 (m/2) |v_tip1|^2 + 1/2 (m/2) |v_tip2|^2, for any qdot."""
    mass, eps = 3.0, 1e-6
    heavy = faults.with_payload(TABLE_I_TRUE, mass)
    for _ in range(10):
        q, qdot = rng.uniform(-3, 3, 5), rng.uniform(-2, 2, 5)
        v1, v2 = [
            (a - b) / (2 * eps)
            for a, b in zip(
                kinematics.tip_positions(q + eps * qdot), kinematics.tip_positions(q - eps * qdot)
            )
        ]
        extra = 0.25 * mass * (v1 @ v1 + v2 @ v2)
        difference = dynamics.kinetic_energy(q, qdot, heavy) - dynamics.kinetic_energy(
            q, qdot, TABLE_I_TRUE
        )
        assert difference == pytest.approx(extra, rel=1e-6)


def test_payload_changes_the_plant_from_its_trial():
    runner = TrialRunner(
        load_config("no-compensator", ["scenario.payload_mass=2", "scenario.payload_trial=2"])
    )
    mu = [runner.run_trial(p).metrics()["mu"] for p in (1, 2, 3)]
    assert mu[0] == pytest.approx(7.10, rel=0.01)
    assert mu[1] == mu[2] and abs(mu[1] - mu[0]) > 0.1


def test_different_starting_pose():
    runner = TrialRunner(load_config("no-compensator", ["scenario.initial_offset_deg=[2, -2]"]))
    log = runner.run_trial(1)
    np.testing.assert_allclose(np.degrees(log.state[3:5, 0]), [92, 28], atol=1e-9)
    assert (
        log.metrics()["position_error"]
        > 1.2 * TrialRunner(load_config("no-compensator")).run_trial(1).metrics()["position_error"]
    )


def test_force_noise_needs_a_sensor():
    with pytest.raises(ConfigError, match="scenario.noise_lambda"):
        load_config("working", ["scenario.noise_lambda=0.1"])
