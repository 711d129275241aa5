"""The desired task of section 6 as a Drake system: q21, q22 and lambda on third-order
exponentials of the trial's time."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from .trajectory import exponential_profile, third_order_exponential


class ReferenceGenerator(LeafSystem):
    """q2^d (rad) with its first and second derivatives, and lambda^d (N, N, N m), at the
    context's time (reset to 0 at each trial).

    .. pydrake_system::

        name: ReferenceGenerator
        output_ports:
        - reference

    ``reference`` (3 k + m; 9 for the paper's pair): (q2^d, q2dot^d, q2ddot^d, lambda^d), laid
    out as layout.reference_layout. One port, so that the controller reads the whole task with
    one evaluation.
    """

    def __init__(self, q2_initial, q2_final, lambda_initial, lambda_final, alpha: float):
        super().__init__()
        self._q2 = (np.asarray(q2_initial, float), np.asarray(q2_final, float))
        self._lam = (np.asarray(lambda_initial, float), np.asarray(lambda_final, float))
        self._alpha = float(alpha)
        # starts and steps as tuples of floats: the output is scalar code
        self._q2_start = tuple(self._q2[0].tolist())
        self._q2_step = tuple((self._q2[1] - self._q2[0]).tolist())
        self._lam_start = tuple(self._lam[0].tolist())
        self._lam_step = tuple((self._lam[1] - self._lam[0]).tolist())
        size = 3 * len(self._q2_start) + len(self._lam_start)
        self.DeclareVectorOutputPort("reference", size, self._calc_reference,
                                     prerequisites_of_calc={self.time_ticket()})

    def motion(self, t: float):
        """(q2^d, q2dot^d, q2ddot^d) at t, arrays."""
        return third_order_exponential(t, *self._q2, self._alpha)

    def force(self, t: float) -> np.ndarray:
        """lambda^d at t."""
        return third_order_exponential(t, *self._lam, self._alpha)[0]

    def _calc_reference(self, context, output: BasicVector) -> None:
        f, fdot, fddot = exponential_profile(context.get_time(), self._alpha)
        steps = self._q2_step
        output.SetFromVector([y + d - d * f for y, d in zip(self._q2_start, steps)]
                             + [d * fdot for d in steps] + [d * fddot for d in steps]
                             + [z + e - e * f for z, e in zip(self._lam_start, self._lam_step)])
