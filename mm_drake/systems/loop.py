"""The blocks of the real control loop that Drake's primitives do not give (mm_drake/LOOP.md):
encoders that count, and a monitor of the joints at their effort limit. The sampling, the delays
and the saturation are Drake's own ZeroOrderHold, DiscreteTimeDelay and Saturation
(mm_drake.experiment.diagram wires them)."""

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
    (n): 1 where |tau| >= the joint's limit, else 0. Integrated (an Integrator), it is the time
    each joint spends at its limit; the network's anti-windup reads it (loop.anti_windup)."""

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
    """EffortMonitor's output for torques `tau` (n, or n x samples)."""
    tau = np.asarray(tau, dtype=float)
    limits = np.asarray(limits, dtype=float)
    return (np.abs(tau) >= (limits if tau.ndim == 1 else limits[:, None])).astype(float)
