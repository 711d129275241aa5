import numpy as np

from mm_drake.config import load_config
from mm_drake.experiment.sensitivity import control_error_sensitivity


def test_sensitivity_is_stable_but_not_a_gradient():
    """D = d(Delta_v)/dv: eigenvalues near -1 (ILC contracts), but its symmetric part has a
    positive eigenvalue, so eq. (16)'s update (which takes D = -I) is not always a descent
    direction for mu^2."""
    D, times, D_t = control_error_sensitivity(load_config("no-compensator"))
    assert D_t.shape == (5, 5, len(times))
    eigenvalues = np.linalg.eigvals(D)
    assert np.all(eigenvalues.real < -0.5) and np.all(eigenvalues.real > -1.5)
    assert np.linalg.eigvalsh(0.5 * (D + D.T)).max() > 0.1
