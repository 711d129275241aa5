"""On-line learning compensators: a network whose weights are continuous state of the closed
loop. `LearningCompensator` holds what they share (ports, the normalised input Z, the cached
forward pass); `NeuralCompensator` is the paper's network learning by eq. (16)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from ..chain.learning_law import LearningLaw, project_weights
from ..chain.network import NetworkEvaluator, NetworkSpec, normalized_inputs
from ..core.layout import PAPER, STATE


class LearningCompensator(LeafSystem):
    """A network whose weights are continuous state, learning from the control error.

    .. pydrake_system::

        name: LearningCompensator
        input_ports:
        - state
        - acceleration
        - delta_v
        output_ports:
        - v
        - weights

    - ``state`` (10): the measured q (rad), qdot (rad/s), laid out as layout.STATE.
    - ``acceleration`` (2): q21'', q22'' (rad/s^2), estimated or desired.
    - ``delta_v`` (5): the control error of eq. (7) (rad/s^2).
    - ``v`` (5, rad/s^2): depends on the weights, q2, q2dot and the acceleration, not on
      delta_v.
    - ``weights``: the weights (the continuous state).

    The network reads Z = (q21, q22, q21', q22', q21'', q22'') (layout.NETWORK_INPUT),
    normalised as (Z - centre) / half_range. Subclasses give `forward_pass(weights, z) ->
    (v, trace)`, computed once per context in a cache entry, and `weight_rates(weights, trace,
    delta_v)`.

    `set_learning(context, False)` freezes the weights (numeric parameter, 1 by default).

    per_trial: the weights hold still within a trial while their rate accumulates in a second
    half of the state, applied at the trial's end (`end_trial`): the setting of Theorem 2's
    proof, in which the weights change only from trial to trial. The ``weights`` port then
    gives the weights alone."""

    def __init__(
        self,
        weights0,
        centre=None,
        half_range=None,
        per_trial: bool = False,
        sizes=PAPER,
        q2_state=STATE.q2,
        q2dot_state=STATE.q2dot,
    ):
        super().__init__()
        inputs = sizes.network_inputs
        centre = np.zeros(inputs) if centre is None else np.asarray(centre, dtype=float)
        scale = 1.0 / (np.ones(inputs) if half_range is None else np.asarray(half_range, float))
        self._centre, self._scale = centre, scale
        index = np.arange(sizes.state)
        self._q2 = index[q2_state if isinstance(q2_state, slice) else list(q2_state)]
        self._q2dot = index[q2dot_state if isinstance(q2dot_state, slice) else list(q2dot_state)]
        self._state = self.DeclareVectorInputPort("state", sizes.state)
        self._accel = self.DeclareVectorInputPort("acceleration", sizes.independent)
        self._delta_v = self.DeclareVectorInputPort("delta_v", sizes.joints)
        weights0 = np.asarray(weights0, dtype=float)
        self._n = len(weights0)
        self._per_trial = per_trial
        if per_trial:  # (weights, what the trial has accumulated for them)
            state = self.DeclareContinuousState(
                BasicVector(np.concatenate([weights0, np.zeros(self._n)]))
            )
        else:
            state = self.DeclareContinuousState(BasicVector(weights0))
        # 1: the weights learn; 0: frozen (a held-out trial: set_learning)
        self._learning = self.DeclareNumericParameter(BasicVector([1.0]))
        self._forward = self.DeclareCacheEntry(
            "forward",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_forward),
            prerequisites_of_calc={
                self.xc_ticket(),
                self.input_port_ticket(self._state.get_index()),
                self.input_port_ticket(self._accel.get_index()),
            },
        )
        self.DeclareVectorOutputPort(
            "v",
            sizes.joints,
            lambda c, out: out.SetFromVector(self._forward.Eval(c)[0]),
            prerequisites_of_calc={self._forward.ticket()},
        )
        if per_trial:
            self.DeclareVectorOutputPort(
                "weights",
                self._n,
                lambda c, out: out.SetFromVector(self._weights(c)),
                prerequisites_of_calc={self.xc_ticket()},
            )
        else:
            self.DeclareStateOutputPort("weights", state)

    def _weights(self, context):
        return context.get_continuous_state_vector().get_value()[: self._n]

    def end_trial(self, context, times, delta_v) -> None:
        """With per_trial updates, the trial's accumulated change is applied now."""
        if self._per_trial:
            state = context.get_continuous_state_vector().CopyToVector()
            state[: self._n] += state[self._n :]
            state[self._n :] = 0.0
            context.SetContinuousState(state)

    def inputs(self, context) -> np.ndarray:
        """Z normalised, laid out as layout.NETWORK_INPUT."""
        return normalized_inputs(
            self._state.Eval(context),
            self._accel.Eval(context),
            self._q2,
            self._q2dot,
            self._centre,
            self._scale,
        )

    def forward_pass(self, weights, z):
        raise NotImplementedError

    def weight_rates(self, weights, trace, delta_v):
        raise NotImplementedError

    def learning_rates(self, context, weights, trace, delta_v):
        """The weights' rate in `context` (a subclass may read its parameters or the time)."""
        return self.weight_rates(weights, trace, delta_v)

    def _calc_forward(self, context, value) -> None:
        value.set_value(self.forward_pass(self._weights(context), self.inputs(context)))

    def set_learning(self, context, learning: bool) -> None:
        """Lets the weights learn (True) or holds them still (False: their rate is 0, the
        learning frozen, as in a held-out trial of a task family)."""
        context.get_mutable_numeric_parameter(self._learning).SetAtIndex(0, float(learning))

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        if not context.get_numeric_parameter(self._learning).GetAtIndex(0):
            derivatives.get_mutable_vector().SetFromVector(np.zeros(derivatives.size()))
            return
        rates = self.learning_rates(
            context,
            self._weights(context),
            self._forward.Eval(context)[1],
            self._delta_v.Eval(context),
        )
        if self._per_trial:  # the weights hold still; the change accumulates
            rates = np.concatenate([np.zeros(self._n), rates])
        derivatives.get_mutable_vector().SetFromVector(rates)


class NeuralCompensator(LearningCompensator):
    """The paper's network: v = g(Z, Theta) and Theta_dot = lambda_n (dv/dTheta)^T Delta_v
    (eq. 16), evaluated by `network.NetworkEvaluator`. Ports as LearningCompensator's.

    `law` (mm_drake.chain.learning_law.LearningLaw) adds the robust modifications of eq. (16); off
    (the default), the rate is eq. (16) itself. The rate of the current trial, lambda_p, is
    numeric parameter 0 of the context, set by `start_trial` from the law's schedule.

    .. pydrake_system::

        name: NeuralCompensator
        input_ports:
        - state
        - acceleration
        - delta_v
        output_ports:
        - v
        - weights
    """

    def __init__(
        self,
        spec: NetworkSpec,
        theta0,
        learning_rate: float,
        centre=None,
        half_range=None,
        per_trial: bool = False,
        sizes=PAPER,
        q2_state=STATE.q2,
        q2dot_state=STATE.q2dot,
        law: LearningLaw | None = None,
        leakage_target=None,
    ):
        super().__init__(theta0, centre, half_range, per_trial, sizes, q2_state, q2dot_state)
        self._spec = spec
        self._fast = NetworkEvaluator(spec)
        self._rate = float(learning_rate)
        self._law = law or LearningLaw()
        # Theta_ref of the leakage terms and the projection: 0, or the given weights (e.g. the
        # initial ones)
        self._theta_ref = (
            np.zeros(len(theta0))
            if leakage_target is None
            else np.asarray(leakage_target, dtype=float)
        )
        self._rate_parameter = self.DeclareNumericParameter(BasicVector([self._rate]))

    @property
    def spec(self) -> NetworkSpec:
        return self._spec

    def forward_pass(self, weights, z):
        return self._fast.forward(weights, z)

    @property
    def law(self) -> LearningLaw:
        return self._law

    def weight_rates(self, weights, trace, delta_v):
        return self._fast.weight_rate(weights, trace, delta_v, self._rate)

    def trial_rate(self, context) -> float:
        """lambda_p, the rate of the trial under way."""
        return context.get_numeric_parameter(self._rate_parameter).GetAtIndex(0)

    def start_trial(self, context, trial: int) -> None:
        """Sets lambda_p of trial `trial` (1-based) from the law's schedule."""
        context.get_mutable_numeric_parameter(self._rate_parameter).SetAtIndex(
            0, self._law.trial_rate(self._rate, trial)
        )

    def learning_rates(self, context, weights, trace, delta_v):
        if self._law.plain:  # eq. (16)
            return self.weight_rates(weights, trace, delta_v)
        rate = self.trial_rate(context)
        return self._law.rate(
            weights,
            self._theta_ref,
            delta_v,
            lambda error: self._fast.weight_rate(weights, trace, error, rate),
            rate,
            context.get_time(),
        )

    def end_trial(self, context, times, delta_v) -> None:
        super().end_trial(context, times, delta_v)
        if self._per_trial and self._law.weight_bound > 0:  # the discrete projection
            state = context.get_continuous_state_vector().CopyToVector()
            state[: self._n] = self._theta_ref + project_weights(
                state[: self._n] - self._theta_ref, self._law.weight_bound
            )
            context.SetContinuousState(state)
