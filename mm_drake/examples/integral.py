"""A worked example of your own compensator: the integral law v' = k Delta_v.

Since Delta_v = eta - v (eq. 7), v' = k (eta - v): v follows the model error eta with the time
constant 1/k. The state (v) carries over from trial to trial like the network's weights: it is
what this law "learns", saved after every trial in weights/ and restored by --resume.
docs/BASELINES.md ("Your own compensator against the network") measures it against the
network.

Run it: `mm-drake run --config mm_drake/examples/integral.yaml --trials 10 --out results/integral`
(the gain: `--set baseline.parameters.gain=50`); from Python: `run_experiment(
load_config("working"), "results/integral", compensator=IntegralCompensator(5, 10.0))`.
"""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, LeafSystem

PARAMETERS = {"gain": 10.0}  # k, 1/s: the names baseline.parameters may set, and defaults


class IntegralCompensator(LeafSystem):
    """v' = k Delta_v, v the state.

    .. pydrake_system::

        name: IntegralCompensator
        input_ports:
        - delta_v
        output_ports:
        - v

    ``delta_v`` (n, rad/s^2) and ``v`` (n, rad/s^2) in x order (dependent joints first: see
    mm_drake.systems.custom); n = 5 for the paper's pair. ``v`` is the state: it does not depend
    directly on ``delta_v``, so there is no algebraic loop."""

    def __init__(self, joints: int, gain: float, v0=None):
        super().__init__()
        self._gain = float(gain)
        self._delta_v = self.DeclareVectorInputPort("delta_v", joints)
        state = self.DeclareContinuousState(BasicVector([0.0] * joints if v0 is None else list(v0)))
        self.DeclareStateOutputPort("v", state)

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        derivatives.get_mutable_vector().SetFromVector(
            self._gain * self._delta_v.Eval(context)
        )  # v' = k Delta_v


def make_compensator(config) -> IntegralCompensator:
    """The factory `baseline.factory: mm_drake.examples.integral:make_compensator` names:
    sized from the config's system, k from baseline.parameters.gain."""
    parameters = {**PARAMETERS, **config.baseline.parameters}
    unknown = sorted(set(parameters) - set(PARAMETERS))
    if unknown:
        raise ValueError(
            f"baseline.parameters: unknown {unknown}; this law takes {sorted(PARAMETERS)}"
        )
    if not parameters["gain"] > 0:
        raise ValueError(f"baseline.parameters.gain: must be > 0, got {parameters['gain']!r}")
    return IntegralCompensator(config.team().sizes.joints, parameters["gain"])
