import math

import numpy as np
import pytest

from mm_drake.paper import dynamics
from mm_drake.paper.table_i import (
    TABLE_I_ESTIMATED,
    TABLE_I_TRUE,
    ModelParameters,
    ThreeLinkParameters,
    TwoLinkParameters,
)

import oracle
from arm_sets import DISTINCT_ARMS, lumped_parameters

# Table I "True" (c2 = c3: blind to a swap of the two) and a physical set whose nine lumped
# constants all differ (tests/arm_sets.py).
PHYSICAL_SETS = pytest.mark.parametrize(
    "params", [TABLE_I_TRUE, lumped_parameters(DISTINCT_ARMS)], ids=["table_i_true", "distinct"]
)


@PHYSICAL_SETS
def test_mass_matrix_symmetric_positive_definite(rng, params):
    for _ in range(100):
        M = dynamics.mass_matrix(rng.uniform(-math.pi, math.pi, 5), params)
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0


def test_estimated_set_is_not_physical():
    """Table I's estimated 3-link set has c4 c6 < c5^2: M1 is indefinite at some q."""
    a = TABLE_I_ESTIMATED.three_link
    assert a.c4 * a.c6 < a.c5**2
    eigs = [
        np.linalg.eigvalsh(dynamics.mass_matrix([0, q12, 0, 0, 0], TABLE_I_ESTIMATED)).min()
        for q12 in np.linspace(-math.pi, math.pi, 73)
    ]
    assert min(eigs) < 0


@PHYSICAL_SETS
def test_mdot_minus_2c_is_skew_symmetric(rng, params):
    for _ in range(50):
        q, qdot = rng.uniform(-3, 3, 5), rng.uniform(-3, 3, 5)
        S = oracle.mass_matrix_rate(q, qdot, params) - 2 * oracle.coriolis_matrix(q, qdot, params)
        np.testing.assert_allclose(S, -S.T, atol=1e-12)


@PHYSICAL_SETS
def test_mass_matrix_rate_and_bias_from_lagrange(rng, params):
    """Mdot by finite differences; h = Mdot qdot - 1/2 d(qdot^T M qdot)/dq (Euler-Lagrange)."""
    eps = 1e-6
    for _ in range(10):
        q, qdot = rng.uniform(-3, 3, 5), rng.uniform(-3, 3, 5)

        def M(x):
            return dynamics.mass_matrix(x, params)

        Mdot = (M(q + eps * qdot) - M(q - eps * qdot)) / (2 * eps)
        np.testing.assert_allclose(oracle.mass_matrix_rate(q, qdot, params), Mdot, atol=1e-7)
        grad = np.array(
            [
                (qdot @ M(q + eps * e) @ qdot - qdot @ M(q - eps * e) @ qdot) / (2 * eps)
                for e in np.eye(5)
            ]
        )
        np.testing.assert_allclose(
            dynamics.bias_term(q, qdot, params), Mdot @ qdot - 0.5 * grad, atol=1e-6
        )
        # h = C qdot, the scalar path against the matrix one
        np.testing.assert_allclose(
            dynamics.bias_term(q, qdot, params),
            oracle.coriolis_matrix(q, qdot, params) @ qdot,
            atol=1e-12,
        )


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
