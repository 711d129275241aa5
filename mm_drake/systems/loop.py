"""The blocks of the real control loop that Drake's primitives do not give (docs/LOOP.md):
encoders that count, and a monitor of the joints at their effort limit. The sampling, the delays
and the saturation are Drake's own ZeroOrderHold, DiscreteTimeDelay and Saturation
(mm_drake.diagram.closed_loop wires them)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem


def encoder_quantum(counts: int) -> float:
    """The angle of one encoder count, rad."""
    return 2.0 * math.pi / counts


def quantize(values, quantum):
    """Each value rounded to a whole number of its quantum (0: left as it is)."""
    values = np.asarray(values, dtype=float)
    quantum = np.asarray(quantum, dtype=float)
    safe = np.where(quantum > 0, quantum, 1.0)
    return np.where(quantum > 0, np.round(values / safe) * safe, values)


class Quantizer(LeafSystem):
    """Encoders: the measured joint angles rounded to whole counts.

    .. pydrake_system::

        name: Quantizer
        input_ports:
        - signal
        output_ports:
        - quantized

    ``signal`` (2 n): q (rad), qdot (rad/s); ``quantized`` (2 n): q rounded to whole counts of
    2 pi / `counts` (an encoder of `counts` counts per revolution), qdot as measured (the drives'
    velocity estimate; its noise is scenario.noise_qdot)."""

    def __init__(self, joints: int, counts: int):
        super().__init__()
        self._quantum = np.concatenate([np.full(joints, encoder_quantum(counts)), np.zeros(joints)])
        port = self.DeclareVectorInputPort("signal", 2 * joints)
        self.DeclareVectorOutputPort(
            "quantized",
            2 * joints,
            lambda context, out: out.SetFromVector(quantize(port.Eval(context), self._quantum)),
            prerequisites_of_calc={self.input_port_ticket(port.get_index())},
        )


class EffortMonitor(LeafSystem):
    """Which joints' commanded torque is at (or beyond) its effort limit.

    .. pydrake_system::

        name: EffortMonitor
        input_ports:
        - tau
        output_ports:
        - at_limit

    ``tau`` (n, N m): the torque commanded to the motors, before the saturation; ``at_limit``
    (n): 1 where |tau| >= the joint's limit, else 0. Its clock (LimitClock in a sampled loop, an
    Integrator in a continuous one) sums the time each joint spends at its limit; the network's
    anti-windup reads it (loop.anti_windup)."""

    def __init__(self, limits):
        super().__init__()
        self._limits = np.asarray(limits, dtype=float)
        n = len(self._limits)
        port = self.DeclareVectorInputPort("tau", n)
        self.DeclareVectorOutputPort(
            "at_limit",
            n,
            lambda context, out: out.SetFromVector(at_limit(port.Eval(context), self._limits)),
            prerequisites_of_calc={self.input_port_ticket(port.get_index())},
        )


def at_limit(tau, limits) -> np.ndarray:
    """EffortMonitor's output for the torques `tau` (n)."""
    return (np.abs(tau) >= limits).astype(float)


class LimitClock(LeafSystem):
    """A sampled loop's clock of the time each joint spends at its effort limit.

    .. pydrake_system::

        name: LimitClock
        input_ports:
        - at_limit

    ``at_limit`` (n): EffortMonitor's flags. In a sampled loop the commanded torque, and with
    it the flags, hold still between samples t_k = k T: at each sample the clock adds the
    interval that ends there, (t_k - t_(k-1)) times the flags held over it, in its discrete
    state (n times, then the time of its last sample). `time_at_limit(context)` adds the
    interval under way, so that a trial's end (or an early stop) between or at samples counts
    whole. A continuous loop's clock is Drake's Integrator instead (mm_drake.diagram.closed_loop):
    this one evaluates the flags once per sample, not at every integrator stage."""

    def __init__(self, joints: int, period: float):
        super().__init__()
        self._n = joints
        self._flags = self.DeclareVectorInputPort("at_limit", joints)
        self.DeclareDiscreteState(joints + 1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def _update(self, context, discrete_state) -> None:
        discrete_state.get_mutable_vector().SetFromVector(self._advanced(context))

    def _advanced(self, context) -> np.ndarray:
        x = context.get_discrete_state_vector().CopyToVector()
        t = context.get_time()
        x[: self._n] += (t - x[self._n]) * self._flags.Eval(context)
        x[self._n] = t
        return x

    def time_at_limit(self, context) -> np.ndarray:
        """s each joint has spent at its limit since the trial's start, up to now."""
        return self._advanced(context)[: self._n]

    def reset(self, context) -> None:
        context.SetDiscreteState(np.zeros(self._n + 1))
