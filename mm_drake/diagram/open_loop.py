"""The plant alone under sinusoidal joint torques: a diagram to inspect and exercise it."""

from __future__ import annotations

import numpy as np
from pydrake.systems.analysis import SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, Sine

from ..paper import kinematics
from ..paper.dynamics import parameter_constants
from ..paper.table_i import TABLE_I_TRUE, ModelParameters
from ..systems.cooperative import CooperativePlant
from ..teams.planar import PAPER_TEAM
from .closed_loop import make_simulator

INITIAL_Q2 = np.radians([90.0, 30.0])


def build_open_loop_diagram(
    params: ModelParameters = TABLE_I_TRUE,
    amplitudes=(6.0, -4.0, 2.0, 5.0, -3.0),
    frequencies=(3.0, 5.0, 7.0, 4.0, 6.0),
    publish_period: float = 0.005,
):
    """plant (the paper's pair, CooperativePlant) driven by torques (Sine); logs of state and
    constraint residual."""
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem(
        "plant", CooperativePlant(PAPER_TEAM, np.array(parameter_constants(params)))
    )
    torques = builder.AddNamedSystem(
        "torques",
        Sine(amplitudes=list(amplitudes), frequencies=list(frequencies), phases=[0.0] * 5),
    )
    builder.Connect(torques.get_output_port(0), plant.GetInputPort("tau"))
    LogVectorOutput(plant.GetOutputPort("state"), builder, publish_period).set_name("state_log")
    LogVectorOutput(plant.GetOutputPort("constraint_residual"), builder, publish_period).set_name(
        "residual_log"
    )
    return builder.Build()


def simulate_open_loop(duration: float = 2.0, step: float = 0.005):
    """Runs the open-loop diagram from the paper's initial pose with RK3 at a fixed step.

    Returns (diagram, worst absolute constraint residual over the run)."""
    diagram = build_open_loop_diagram()
    simulator = make_simulator(
        diagram,
        SimulatorConfig(
            integration_scheme="runge_kutta3", max_step_size=step, use_error_control=False
        ),
    )
    context = simulator.get_mutable_context()
    plant = diagram.GetSubsystemByName("plant")
    plant.SetPose(
        plant.GetMyMutableContextFromRoot(context), kinematics.closed_chain_pose(INITIAL_Q2)
    )
    simulator.Initialize()
    simulator.AdvanceTo(duration)
    log = diagram.GetSubsystemByName("residual_log").FindLog(context)
    return diagram, float(np.abs(log.data()).max())
