"""Compensators for the tests of mm_drake.systems.custom, named by `baseline.factory` as
'tests/custom_laws.py:NAME' (a file path) or given from Python."""

import dataclasses as dc

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from mm_drake.config.schema import BaselineConfig, load_config
from mm_drake.diagram.closed_loop import make_compensator


def working_network(config):
    """`working`'s network on this config's task, built as network.enabled builds it."""
    network = dc.replace(load_config("working").network)
    return make_compensator(dc.replace(config, network=network, baseline=BaselineConfig()))


class NoV(LeafSystem):
    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort("u", 5, lambda c, o: o.SetFromVector(np.zeros(5)))


class WrongSize(LeafSystem):
    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort("v", 4, lambda c, o: o.SetFromVector(np.zeros(4)))


class UnknownInput(LeafSystem):
    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("torque", 5)
        self.DeclareVectorOutputPort(
            "v",
            5,
            lambda c, o: o.SetFromVector(np.zeros(5)),
            prerequisites_of_calc={self.nothing_ticket()},
        )


class Feedthrough(LeafSystem):
    """v = -0.1 delta_v: v depends directly on delta_v, an algebraic loop."""

    def __init__(self):
        super().__init__()
        port = self.DeclareVectorInputPort("delta_v", 5)
        self.DeclareVectorOutputPort("v", 5, lambda c, o: o.SetFromVector(-0.1 * port.Eval(c)))


class Discrete(LeafSystem):
    """v held in a discrete state, updated every 5 ms by v += 0.05 delta_v (no hook)."""

    def __init__(self):
        super().__init__()
        self._delta_v = self.DeclareVectorInputPort("delta_v", 5)
        state = self.DeclareDiscreteState(BasicVector(np.zeros(5)))
        self.DeclarePeriodicDiscreteUpdateEvent(0.005, 0.0, self._update)
        self.DeclareStateOutputPort("v", state)

    def _update(self, context, discrete_state):
        discrete_state.set_value(
            context.get_discrete_state_vector().get_value() + 0.05 * self._delta_v.Eval(context)
        )


def no_v(config):
    return NoV()


def wrong_size(config):
    return WrongSize()


def unknown_input(config):
    return UnknownInput()


def feedthrough(config):
    return Feedthrough()


def raises(config):
    raise RuntimeError("this law is not ready")


def not_a_system(config):
    return 42


def discrete(config):
    return Discrete()


NOT_CALLABLE = 3
