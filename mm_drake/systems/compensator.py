"""On-line learning compensators: a network whose weights are continuous state of the closed
loop. `LearningCompensator` holds what they share (ports, the normalised input Z, the cached
forward pass); `NeuralCompensator` is the paper's network learning by eq. (16)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem, ValueProducer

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
        - at_limit (optional)
        output_ports:
        - v
        - weights

    - ``state`` (10): the measured q (rad), qdot (rad/s), laid out as layout.STATE.
    - ``acceleration`` (2): q21'', q22'' (rad/s^2), estimated or desired.
    - ``delta_v`` (5): the control error of eq. (7) (rad/s^2).
    - ``v`` (5, rad/s^2): depends on the weights, q2, q2dot and the acceleration, not on
      delta_v.
    - ``weights``: the weights (the continuous state).
    - ``at_limit`` (n, with `anti_windup`): 1 where a joint's torque is at its effort limit
      (mm_drake.systems.loop.EffortMonitor); while any is, the weights' rate is 0.

    The network reads Z = (q21, q22, q21', q22', q21'', q22'') (layout.NETWORK_INPUT),
    normalised as (Z - centre) / half_range. Subclasses give `forward_pass(weights, z) ->
    (v, trace)`, computed once per context in a cache entry, and `weight_rates(weights, trace,
    delta_v)`.

    `set_learning(context, False)` freezes the weights (numeric parameter, 1 by default).

    per_trial: the weights hold still within a trial while their rate accumulates in a second
    half of the state, applied at the trial's end (`end_trial`): the setting of Theorem 2's
    proof, in which the weights change only from trial to trial. The ``weights`` port then
    gives the weights alone.

    sample_period > 0 (a sampled controller, loop.period): the network is part of the digital
    controller. Its weights are then discrete state, and eq. (16) is discretized by forward
    Euler at the controller's period T: over the interval from sample k to k + 1, v comes from
    Theta_k and the inputs held at sample k (by the diagram's holds), and at sample k + 1
    Theta_{k+1} = Theta_k + T rate(Theta_k, Z_k, Delta_v_k), the rate of eq. (16) (and of the
    law's modifications) at the held values. The last interval's update, due at the trial's
    end, is applied by `end_trial` (docs/LOOP.md)."""

    def __init__(
        self,
        weights0,
        centre=None,
        half_range=None,
        per_trial: bool = False,
        sizes=PAPER,
        q2_state=STATE.q2,
        q2dot_state=STATE.q2dot,
        sample_period: float = 0.0,
        anti_windup: bool = False,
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
        self._period = float(sample_period)
        self._sampled = sample_period > 0
        # per_trial: (weights, what the trial has accumulated for them)
        start = np.concatenate([weights0, np.zeros(self._n)]) if per_trial else weights0
        if self._sampled:  # a digital controller's weights: updated at each sample
            state = self.DeclareDiscreteState(BasicVector(start))
            # the update of the interval that ends at a sample, from its held values: at the
            # holds' own sample times (offset 0: the same floating-point times, so no extra
            # step), none at t = 0 (no interval ends there), the last interval's at the trial's
            # end (end_trial)
            self.DeclarePeriodicDiscreteUpdateEvent(sample_period, 0.0, self._update)
            weights_ticket = self.xd_ticket()
        else:
            state = self.DeclareContinuousState(BasicVector(start))
            weights_ticket = self.xc_ticket()
        # 1: the weights learn; 0: frozen (a held-out trial: set_learning)
        self._learning = self.DeclareNumericParameter(BasicVector([1.0]))
        self._at_limit = (
            self.DeclareVectorInputPort("at_limit", sizes.joints) if anti_windup else None
        )
        self._forward = self.DeclareCacheEntry(
            "forward",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_forward),
            prerequisites_of_calc={
                weights_ticket,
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
                prerequisites_of_calc={weights_ticket},
            )
        else:
            self.DeclareStateOutputPort("weights", state)

    @property
    def sampled(self) -> bool:
        """Whether the network runs at the controller's samples (sample_period > 0): its
        weights are then discrete state, v and the update computed once per sample."""
        return self._sampled

    def _state_vector(self, context):
        if self._sampled:
            return context.get_discrete_state_vector().get_value()
        return context.get_continuous_state_vector().get_value()

    def _weights(self, context):
        return self._state_vector(context)[: self._n]

    def _update(self, context, discrete_state):
        """At a sample t_k: Theta_k = Theta_{k-1} + T rate(Theta_{k-1}, Z_{k-1}, Delta_v_{k-1}),
        every value as held over the interval that ends now (the context before the update).
        None at t = 0: the trial's first interval starts there."""
        if context.get_time() <= 0.0:
            return EventStatus.DidNothing()
        state = self._state_vector(context) + self._period * self._state_rates(context)
        discrete_state.get_mutable_vector().SetFromVector(state)
        return EventStatus.Succeeded()

    def rate_time(self, context) -> float:
        """The time the weights' rate is evaluated at: now, or in a sampled network's update
        the start of the interval it integrates."""
        if self._sampled:
            return context.get_time() - self._period
        return context.get_time()

    def learned_state(self, context) -> np.ndarray:
        """What is learned: the weights (with per_trial, and their accumulated change)."""
        return np.array(self._state_vector(context))

    def set_learned_state(self, context, values) -> None:
        values = np.asarray(values, dtype=float).reshape(-1)
        size = len(self._state_vector(context))
        if len(values) != size:
            raise ValueError(f"the compensator's state has {size} values, got {len(values)}")
        if self._sampled:
            context.SetDiscreteState(values)
        else:
            context.SetContinuousState(values)

    def end_trial(self, context, times, delta_v) -> None:
        """A sampled network's last update (that of the trial's last interval, due at its
        end, which the Simulator leaves for a next step); with per_trial updates, the trial's
        accumulated change is applied now."""
        if self._sampled and context.get_numeric_parameter(self._learning).GetAtIndex(0):
            state = self._state_vector(context) + self._period * self._state_rates(context)
            self.set_learned_state(context, state)
        if self._per_trial:
            state = self.learned_state(context)
            state[: self._n] += state[self._n :]
            state[self._n :] = 0.0
            self.set_learned_state(context, state)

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

    def _state_rates(self, context) -> np.ndarray:
        """The continuous state's rate: the weights' (or, per_trial, their accumulated
        change's), 0 while the learning is frozen or a joint is at its limit (anti-windup)."""
        frozen = not context.get_numeric_parameter(self._learning).GetAtIndex(0)
        if frozen or (self._at_limit is not None and self._at_limit.Eval(context).any()):
            return np.zeros(len(self._state_vector(context)))
        rates = self.learning_rates(
            context,
            self._weights(context),
            self._forward.Eval(context)[1],
            self._delta_v.Eval(context),
        )
        if self._per_trial:  # the weights hold still; the change accumulates
            rates = np.concatenate([np.zeros(self._n), rates])
        return rates

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        if not self._sampled:  # a sampled network has no continuous state
            derivatives.get_mutable_vector().SetFromVector(self._state_rates(context))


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
        sample_period: float = 0.0,
        anti_windup: bool = False,
    ):
        super().__init__(
            theta0,
            centre,
            half_range,
            per_trial,
            sizes,
            q2_state,
            q2dot_state,
            sample_period=sample_period,
            anti_windup=anti_windup,
        )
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
            self.rate_time(context),
        )

    def end_trial(self, context, times, delta_v) -> None:
        super().end_trial(context, times, delta_v)
        if self._per_trial and self._law.weight_bound > 0:  # the discrete projection
            state = self.learned_state(context)
            state[: self._n] = self._theta_ref + project_weights(
                state[: self._n] - self._theta_ref, self._law.weight_bound
            )
            self.set_learned_state(context, state)
