"""The plant alone, in a Drake Simulator: constraint kept, energy balanced, force law exact."""

import numpy as np
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, Sine

from mm_drake.paper import dynamics, kinematics
from mm_drake.paper.table_i import TABLE_I_TRUE
from mm_drake.systems.cooperative import CooperativePlant
from mm_drake.teams.planar import PAPER_TEAM

import oracle
from oracle import constrained_dynamics

TRUE = np.array(dynamics.parameter_constants(TABLE_I_TRUE))


class PowerIntegrator(LeafSystem):
    """W(t) = integral of qdot . tau_applied: the work the joint torques do."""

    def __init__(self):
        super().__init__()
        self._state = self.DeclareVectorInputPort("state", 10)
        self._tau = self.DeclareVectorInputPort("tau", 5)
        self.DeclareContinuousState(1)

    def DoCalcTimeDerivatives(self, context, derivatives):
        power = self._state.Eval(context)[5:] @ self._tau.Eval(context)
        derivatives.get_mutable_vector().SetAtIndex(0, power)


def build(accuracy=None):
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", CooperativePlant(PAPER_TEAM, TRUE))
    torques = builder.AddNamedSystem(
        "torques",
        Sine(
            amplitudes=[6.0, -4.0, 2.0, 5.0, -3.0],
            frequencies=[3.0, 5.0, 7.0, 4.0, 6.0],
            phases=[0.0, 0.5, 1.0, 1.5, 2.0],
        ),
    )
    work = builder.AddNamedSystem("work", PowerIntegrator())
    builder.Connect(torques.get_output_port(0), plant.GetInputPort("tau"))
    builder.Connect(plant.GetOutputPort("state"), work.GetInputPort("state"))
    builder.Connect(plant.GetOutputPort("tau_applied"), work.GetInputPort("tau"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    config = (
        SimulatorConfig(
            integration_scheme="runge_kutta3", max_step_size=0.005, use_error_control=False
        )
        if accuracy is None
        else SimulatorConfig(
            integration_scheme="runge_kutta3",
            accuracy=accuracy,
            max_step_size=0.005,
            use_error_control=True,
        )
    )
    ApplySimulatorConfig(config, simulator)
    return diagram, plant, work, simulator


def test_constraint_residual_and_energy_under_sinusoidal_torques(initial_pose):
    diagram, plant, work, simulator = build()
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPose(plant_context, initial_pose)
    worst = [0.0]

    def monitor(root_context):
        residual = plant.GetOutputPort("constraint_residual").Eval(
            plant.GetMyContextFromRoot(root_context)
        )
        worst[0] = max(worst[0], np.abs(residual).max())
        if not worst[0] < 1e-5:
            return EventStatus.Failed(diagram, f"constraint residual {worst[0]:.3g}")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    simulator.AdvanceTo(2.0)
    x = plant_context.get_continuous_state_vector().CopyToVector()
    assert np.abs(x[5:]).max() > 0.3, "the torques must really move the chain"
    print(f"worst constraint residual over 2 s (RK3, 5 ms): {worst[0]:.3g}")
    assert worst[0] < 1.5e-6  # measured 1.5e-7 (the monitor's 1e-5 only stops a runaway)


def test_work_energy_balance(initial_pose):
    """Constraint forces do no work: KE(T) - KE(0) = integral of qdot . tau."""
    diagram, plant, work, simulator = build(accuracy=1e-10)
    context = simulator.get_mutable_context()
    plant.SetPose(plant.GetMyMutableContextFromRoot(context), initial_pose)
    simulator.Initialize()
    simulator.AdvanceTo(2.0)
    x = plant.GetMyContextFromRoot(context).get_continuous_state_vector().CopyToVector()
    energy = dynamics.kinetic_energy(x[:5], x[5:], TABLE_I_TRUE)
    done = work.GetMyContextFromRoot(context).get_continuous_state_vector().GetAtIndex(0)
    assert energy > 1.0
    print(f"KE {energy:.9f} J, work {done:.9f} J, difference {energy - done:.3g} J")
    assert abs(energy - done) < 1e-9  # J; measured 7.8e-11 (KE 2.83 J)


def test_instantaneous_power_balance(rng, initial_pose):
    """d/dt KE = qdot . tau - (J qdot) . lambda at any state (the KKT solve, pointwise)."""
    for _ in range(20):
        q = initial_pose + rng.normal(scale=1e-3, size=5)
        qdot, tau = rng.normal(size=5), rng.normal(scale=5, size=5)
        qddot, lam = constrained_dynamics(q, qdot, tau, TABLE_I_TRUE)
        M = dynamics.mass_matrix(q, TABLE_I_TRUE)
        Mdot = oracle.mass_matrix_rate(q, qdot, TABLE_I_TRUE)
        dke = qdot @ M @ qddot + 0.5 * qdot @ Mdot @ qdot
        expected = qdot @ tau - (kinematics.constraint_jacobian(q) @ qdot) @ lam
        assert dke == pytest.approx(expected, rel=0, abs=5e-12)  # measured 4.5e-13 at most


def test_force_law_input_solves_the_closed_loop(rng, initial_pose):
    """tau = tau0 + G (lambda_d - lambda) solved together with lambda equals the fixed point
    solved by hand (by iterating the loop to convergence with a small gain)."""
    G = rng.normal(scale=0.2, size=(5, 3))
    tau0, lam_d = rng.normal(scale=3, size=5), np.array([5.0, -1.0, 0.5])
    qdot = rng.normal(size=5)
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", CooperativePlant(PAPER_TEAM, TRUE))
    tau_ff = builder.AddSystem(ConstantVectorSource(tau0 + G @ lam_d))
    gain = builder.AddSystem(ConstantVectorSource(G.reshape(-1)))
    builder.Connect(tau_ff.get_output_port(), plant.GetInputPort("tau"))
    builder.Connect(gain.get_output_port(), plant.GetInputPort("force_gain"))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPose(plant_context, initial_pose, qdot)
    lam = plant.GetOutputPort("lambda").Eval(plant_context)
    applied = plant.GetOutputPort("tau_applied").Eval(plant_context)

    # by hand: the fixed point of lambda -> lambda(tau0 + G (lambda_d - lambda))
    guess = np.zeros(3)
    for _ in range(200):
        _, guess = constrained_dynamics(
            initial_pose, qdot, tau0 + G @ (lam_d - guess), TABLE_I_TRUE
        )
    np.testing.assert_allclose(lam, guess, rtol=0, atol=3e-13)  # measured 2.8e-14
    np.testing.assert_allclose(applied, tau0 + G @ (lam_d - lam), rtol=0, atol=1e-13)  # 0
    # and the plant without the force-law input sees tau_ff as it is
    _, open_lam = constrained_dynamics(initial_pose, qdot, tau0 + G @ lam_d, TABLE_I_TRUE)
    assert np.abs(open_lam - lam).max() > 1e-3
