import pathlib

import pytest

from mm_drake.config import load_config
from mm_drake.diagram import build_diagram
from mm_drake.graphviz import graphviz_string

DIAGRAMS = pathlib.Path(__file__).parents[1] / "diagrams"


def test_committed_closed_loop_graphviz_matches_the_code():
    committed = (DIAGRAMS / "closed_loop.dot").read_text()
    current = graphviz_string(build_diagram(load_config("working")), max_depth=1)
    assert committed == current, ("diagrams/closed_loop.dot is stale: run "
                                  "python scripts/closed_loop_diagram.py")


@pytest.mark.parametrize("name", ["paper", "working", "no-compensator", "exact-model"])
def test_named_subsystems_and_no_algebraic_loop(name):
    diagram = build_diagram(load_config(name))  # Build() refuses an algebraic loop
    names = {diagram.GetSubsystemByName(n).get_name()
             for n in ("plant", "controller", "reference", "estimator")}
    assert names == {"plant", "controller", "reference", "estimator"}
    assert diagram.HasSubsystemNamed("compensator") == (name in ("paper", "working"))


def test_force_sensor_variant_builds():
    diagram = build_diagram(load_config("working", ["force_sensor.time_constant=0.03"]))
    assert diagram.HasSubsystemNamed("force_sensor")
