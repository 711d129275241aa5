"""Named layouts of the vectors that cross the diagram's ports.

One place for the sizes and the slices of every vector that more than one block reads: the
plant's state, the desired task on the reference port, the plant's cached solution and the
network's input. The paper's pair (5 joints, 3 closure constraints, q2 = (q21, q22)) is `PAPER`.
"""

from __future__ import annotations

from typing import NamedTuple


class Sizes(NamedTuple):
    """n joints, m closure constraints and k = dim(q2) independent joints."""

    joints: int
    constraints: int
    independent: int

    @property
    def state(self) -> int:
        """(q, qdot): 2 n."""
        return 2 * self.joints

    @property
    def reference(self) -> int:
        """(q2^d, q2dot^d, q2ddot^d, lambda^d): 3 k + m."""
        return 3 * self.independent + self.constraints

    @property
    def force_gain(self) -> int:
        """G, n x m, row-major."""
        return self.joints * self.constraints

    @property
    def network_inputs(self) -> int:
        """Z = (q2, q2dot, q2ddot): 3 k."""
        return 3 * self.independent


class StateLayout(NamedTuple):
    """Where q, qdot, q2 and q2dot sit in the state (q, qdot)."""

    q: slice
    qdot: slice
    q2: slice
    q2dot: slice


class ReferenceLayout(NamedTuple):
    """Where each desired signal sits on the reference port."""

    q2: slice
    q2dot: slice
    q2ddot: slice
    lambda_: slice


class SolutionLayout(NamedTuple):
    """The plant's cached solution: qddot, lambda, the applied torque tau_ff - G lambda, then the
    state derivative (qdot, qddot)."""

    qddot: slice
    lambda_: slice
    tau_applied: slice
    derivatives: slice
    size: int


class NetworkInputLayout(NamedTuple):
    """Z = (q2, q2dot, q2ddot), the network's input."""

    q2: slice
    q2dot: slice
    q2ddot: slice


def state_layout(sizes: Sizes, first_independent: int) -> StateLayout:
    """q2 = q[first_independent : first_independent + k] (contiguous)."""
    n, k = sizes.joints, sizes.independent
    start = first_independent
    return StateLayout(
        q=slice(0, n),
        qdot=slice(n, 2 * n),
        q2=slice(start, start + k),
        q2dot=slice(n + start, n + start + k),
    )


def reference_layout(sizes: Sizes) -> ReferenceLayout:
    k, m = sizes.independent, sizes.constraints
    return ReferenceLayout(
        q2=slice(0, k),
        q2dot=slice(k, 2 * k),
        q2ddot=slice(2 * k, 3 * k),
        lambda_=slice(3 * k, 3 * k + m),
    )


def solution_layout(sizes: Sizes) -> SolutionLayout:
    n, m = sizes.joints, sizes.constraints
    return SolutionLayout(
        qddot=slice(0, n),
        lambda_=slice(n, n + m),
        tau_applied=slice(n + m, 2 * n + m),
        derivatives=slice(2 * n + m, 4 * n + m),
        size=4 * n + m,
    )


def network_input_layout(sizes: Sizes) -> NetworkInputLayout:
    k = sizes.independent
    return NetworkInputLayout(q2=slice(0, k), q2dot=slice(k, 2 * k), q2ddot=slice(2 * k, 3 * k))


# The paper's pair: q = (q11, q12, q13, q21, q22), lambda = (lambda1, lambda2, lambda3).
PAPER = Sizes(joints=5, constraints=3, independent=2)
STATE = state_layout(PAPER, first_independent=3)
REFERENCE = reference_layout(PAPER)
SOLUTION = solution_layout(PAPER)
NETWORK_INPUT = network_input_layout(PAPER)
