"""The ILC's filter Q: a centred (zero-phase) moving average for every window, odd or even."""

import numpy as np
import pytest

from mm_drake.systems.ilc import ilc_update

WINDOWS = range(1, 9)


@pytest.mark.parametrize("window", WINDOWS)
def test_a_ramp_is_kept_in_the_interior(window):
    """A symmetric kernel keeps a linear function; one off centre by half a sample (the plain
    average of an even window) shifts it by half the slope."""
    samples = np.arange(40.0)
    delta_v = np.array(
        [
            slope * samples + offset
            for slope, offset in [(1.0, 0.0), (-2.0, 3.0), (0.5, -1.0), (3.0, 2.0), (0.0, 7.0)]
        ]
    )
    smoothed = ilc_update(np.zeros_like(delta_v), delta_v, 1.0, window)
    edge = window // 2
    inner = slice(edge, samples.size - edge)
    np.testing.assert_allclose(smoothed[:, inner], delta_v[:, inner], rtol=0, atol=1e-12)


@pytest.mark.parametrize("window", WINDOWS)
def test_an_impulse_spreads_symmetrically_over_the_window(window):
    spike = np.zeros((5, 31))
    spike[:, 15] = 1.0
    response = ilc_update(np.zeros_like(spike), spike, 1.0, window)
    np.testing.assert_allclose(response, response[:, ::-1], rtol=0, atol=1e-15)  # centred
    assert response.sum(axis=1) == pytest.approx([1.0] * 5, abs=1e-15)  # an average
    half = window // 2
    nonzero = np.flatnonzero(response[0])
    assert (nonzero.min(), nonzero.max()) == (15 - half, 15 + half)
    if window % 2:
        np.testing.assert_allclose(response[0, nonzero], 1.0 / window)  # the plain mean
    else:  # half weights at both ends
        np.testing.assert_allclose(
            response[0, nonzero], np.r_[0.5, [1.0] * (window - 1), 0.5] / window
        )


def test_the_update_adds_gain_times_delta_v_before_filtering():
    rng = np.random.default_rng(3)
    table, delta_v = rng.normal(size=(5, 20)), rng.normal(size=(5, 20))
    np.testing.assert_allclose(
        ilc_update(table, delta_v, 0.3, 4),
        ilc_update(table + 0.3 * delta_v, np.zeros_like(delta_v), 1.0, 4),
    )
