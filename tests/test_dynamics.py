import math

import numpy as np
import pytest

import oracle
from mm_drake import dynamics
from mm_drake.parameters import (TABLE_I_ESTIMATED, TABLE_I_TRUE, ModelParameters,
                                 ThreeLinkParameters, TwoLinkParameters)


def test_mass_matrix_symmetric_positive_definite(rng):
    for _ in range(100):
        M = dynamics.mass_matrix(rng.uniform(-math.pi, math.pi, 5), TABLE_I_TRUE)
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0


def test_estimated_set_is_not_physical():
    """Table I's estimated 3-link set has c4 c6 < c5^2: M1 is indefinite at some q."""
    a = TABLE_I_ESTIMATED.three_link
    assert a.c4 * a.c6 < a.c5 ** 2
    eigs = [np.linalg.eigvalsh(dynamics.mass_matrix([0, q12, 0, 0, 0], TABLE_I_ESTIMATED)).min()
            for q12 in np.linspace(-math.pi, math.pi, 73)]
    assert min(eigs) < 0


def test_mdot_minus_2c_is_skew_symmetric(rng):
    for _ in range(50):
        q, qdot = rng.uniform(-3, 3, 5), rng.uniform(-3, 3, 5)
        S = (oracle.mass_matrix_rate(q, qdot, TABLE_I_TRUE)
             - 2 * oracle.coriolis_matrix(q, qdot, TABLE_I_TRUE))
        np.testing.assert_allclose(S, -S.T, atol=1e-12)


def test_mass_matrix_rate_and_bias_from_lagrange(rng):
    """Mdot by finite differences; h = Mdot qdot - 1/2 d(qdot^T M qdot)/dq (Euler-Lagrange)."""
    eps = 1e-6
    for _ in range(10):
        q, qdot = rng.uniform(-3, 3, 5), rng.uniform(-3, 3, 5)

        def M(x):
            return dynamics.mass_matrix(x, TABLE_I_TRUE)
        Mdot = (M(q + eps * qdot) - M(q - eps * qdot)) / (2 * eps)
        np.testing.assert_allclose(oracle.mass_matrix_rate(q, qdot, TABLE_I_TRUE), Mdot,
                                   atol=1e-7)
        grad = np.array([(qdot @ M(q + eps * e) @ qdot - qdot @ M(q - eps * e) @ qdot) / (2 * eps)
                         for e in np.eye(5)])
        np.testing.assert_allclose(dynamics.bias_term(q, qdot, TABLE_I_TRUE),
                                   Mdot @ qdot - 0.5 * grad, atol=1e-6)


def test_parameter_sets_are_immutable():
    with pytest.raises(AttributeError):
        TABLE_I_TRUE.three_link.c1 = 1.0


@pytest.mark.parametrize("bad", [math.nan, math.inf, "x", None])
def test_non_finite_parameter_is_named(bad):
    with pytest.raises(ValueError, match=r"three_link\.c3"):
        ThreeLinkParameters(1, 1, bad, 1, 1, 1)
    with pytest.raises(ValueError, match=r"two_link\.c6"):
        TwoLinkParameters(1, 1, bad)


def test_missing_parameter_is_named():
    with pytest.raises(TypeError, match="c6"):
        ThreeLinkParameters(1, 1, 1, 1, 1)
    with pytest.raises(ValueError, match="two_link"):
        ModelParameters.from_lists([1] * 6, [1, 1])
