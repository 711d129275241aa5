"""Iterative learning control: a feedforward v(t) corrected between trials (a baseline).

P-type ILC on the control error: v_{p+1}(t) = Q[v_p(t) + gamma Delta_v_p(t)], with Q a centred
moving average over `window` samples (zero phase for odd and even windows, so it removes noise
without shifting the correction in time). Since Delta_v = eta - v, for a repeated task (eta the
same every trial) this contracts v towards eta at the rate |1 - gamma| when d(Delta_v)/dv ~ -I;
gamma in (0, 1] is the safe range. Delta_v = e'' + Kv e' + Kp e + Delta_f already holds the
derivative terms of a PD-type law on the position error. The table lives in a numeric parameter
of the context and changes only between trials (`end_trial`).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex

from ..core.layout import PAPER


def ilc_update(table, delta_v, gain: float, window: int):
    """Q[v + gain Delta_v], per output row, samples along the last axis. Q is the centred moving
    average of `window` samples: an odd window averages the sample and (window - 1) / 2 on each
    side; an even one, whose plain average would sit half a sample off, takes window + 1 taps
    with half weights at both ends (the symmetric average over a span of `window` samples).
    Both are symmetric, so zero phase; the ends are padded with the edge values."""
    raw = np.asarray(table) + gain * np.asarray(delta_v)
    if window <= 1:
        return raw
    half = window // 2
    kernel = np.ones(2 * half + 1)
    if window % 2 == 0:
        kernel[0] = kernel[-1] = 0.5
    kernel /= window  # the taps sum to window either way
    padded = np.pad(raw, ((0, 0), (half, half)), mode="edge")
    return np.array([np.convolve(row, kernel, mode="valid") for row in padded])


class IterativeLearningCompensator(LeafSystem):
    """P-type ILC in the network's place.

    .. pydrake_system::

        name: IterativeLearningCompensator
        input_ports:
        - state
        - acceleration
        - delta_v
        output_ports:
        - v

    ``v`` (5, rad/s^2): the table linearly interpolated at the trial's time. The inputs are
    declared (sized as the network's) so that it plugs in where the network does; the table
    (numeric parameter 0, 5 rows of samples) is learned from the trial's logged Delta_v in
    `end_trial`."""

    def __init__(self, duration: float, period: float, gain: float, window: int, sizes=PAPER):
        super().__init__()
        self._times = np.arange(0.0, duration + 0.5 * period, period)
        self._gain, self._window = float(gain), int(window)
        n = self._n = sizes.joints
        self.DeclareVectorInputPort("state", sizes.state)
        self.DeclareVectorInputPort("acceleration", sizes.independent)
        self.DeclareVectorInputPort("delta_v", n)
        self._table = self.DeclareNumericParameter(BasicVector(np.zeros(n * len(self._times))))
        self.DeclareVectorOutputPort(
            "v",
            n,
            self._calc_v,
            prerequisites_of_calc={
                self.time_ticket(),
                self.numeric_parameter_ticket(NumericParameterIndex(0)),
            },
        )

    def table(self, context) -> np.ndarray:
        return context.get_numeric_parameter(0).get_value().reshape(self._n, -1)

    def learned_state(self, context) -> np.ndarray:
        return context.get_numeric_parameter(0).CopyToVector()

    def set_learned_state(self, context, values) -> None:
        context.get_mutable_numeric_parameter(0).SetFromVector(values)

    def end_trial(self, context, times, delta_v) -> None:
        """The ILC update from the trial's Delta_v (sampled at `times`)."""
        resampled = np.array([np.interp(self._times, times, row) for row in delta_v])
        new = ilc_update(self.table(context), resampled, self._gain, self._window)
        self.set_learned_state(context, new.reshape(-1))

    def _calc_v(self, context, output: BasicVector) -> None:
        t = context.get_time()
        table = self.table(context)
        index = min(int(t / (self._times[1] - self._times[0])), len(self._times) - 2)
        w = (t - self._times[index]) / (self._times[index + 1] - self._times[index])
        output.SetFromVector((1 - w) * table[:, index] + w * table[:, index + 1])
