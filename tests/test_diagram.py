import pathlib

import numpy as np
import pytest

from mm_drake.config import load_config
from mm_drake.core.trajectory import third_order_exponential
from mm_drake.diagram.closed_loop import build_diagram
from mm_drake.report.graphviz import graphviz_string

DIAGRAMS = pathlib.Path(__file__).parents[1] / "diagrams"


def test_committed_closed_loop_graphviz_matches_the_code():
    committed = (DIAGRAMS / "closed_loop.dot").read_text()
    current = graphviz_string(build_diagram(load_config("working")), max_depth=1)
    assert committed == current, "diagrams/closed_loop.dot is stale: run mm-drake diagram"


def test_committed_real_loop_graphviz_matches_the_code_and_shows_its_blocks():
    """The real loop's diagram (ur5-pair's shipped loop): the holds, the delays and the
    saturation appear as Drake's blocks."""
    committed = (DIAGRAMS / "real_loop" / "closed_loop.dot").read_text()
    current = graphviz_string(build_diagram(load_config("ur5-pair")), max_depth=1)
    assert committed == current, (
        "diagrams/real_loop/closed_loop.dot is stale: run "
        "mm-drake diagram --config ur5-pair --out diagrams/real_loop"
    )
    for block, kind in (
        ("hold_reference", "ZeroOrderHold"),
        ("delay_state", "DiscreteTimeDelay"),
        ("delay_lambda", "DiscreteTimeDelay"),
        ("actuation_delay", "ZeroOrderHold"),
        ("saturation", "Saturation"),
    ):
        assert f"<B>{kind}</B><BR/>\nname={block}\n" in current, block


@pytest.mark.parametrize("name", ["paper", "working", "no-compensator", "exact-model"])
def test_named_subsystems_and_no_algebraic_loop(name):
    diagram = build_diagram(load_config(name))  # Build() refuses an algebraic loop
    names = {
        diagram.GetSubsystemByName(n).get_name()
        for n in ("plant", "controller", "reference", "estimator")
    }
    assert names == {"plant", "controller", "reference", "estimator"}
    assert diagram.HasSubsystemNamed("compensator") == (name in ("paper", "working"))


def test_force_sensor_variant_builds():
    diagram = build_diagram(load_config("working", ["force_sensor.time_constant=0.03"]))
    assert diagram.HasSubsystemNamed("force_sensor")


@pytest.mark.parametrize("source", ["estimated", "desired"])
def test_network_acceleration_input(source):
    """network.acceleration_input: the estimator's output, or q2ddot^d selected from the
    reference's 9 entries."""
    config = load_config("working", [f"network.acceleration_input={source}"])
    diagram = build_diagram(config)
    context = diagram.CreateDefaultContext()
    context.SetTime(0.3)
    t = config.trajectory
    compensator = diagram.GetSubsystemByName("compensator")
    fed = compensator.GetInputPort("acceleration").Eval(compensator.GetMyContextFromRoot(context))
    desired = third_order_exponential(
        0.3, np.radians(t.q2_initial_deg), np.radians(t.q2_final_deg), t.alpha
    )[2]
    estimator = diagram.GetSubsystemByName("estimator")
    estimated = estimator.GetOutputPort("acceleration").Eval(
        estimator.GetMyContextFromRoot(context)
    )
    np.testing.assert_allclose(fed, desired if source == "desired" else estimated, rtol=1e-14)
    assert np.abs(desired - estimated).max() > 1.0  # the two differ here: the check can fail
