"""Facts about the controller's model that docs/MODEL.md states, measured along the desired
path.

The path: q2 of the `working` config's trajectory (third-order exponential from (90, 30) to
(70, 60) deg, alpha 5) sampled at the publish period over the 2 s trial, 401 samples; the
closed chain's q = (Omega(q2), q2). Table I's estimated 3-link set is not physical
(c4 c6 < c5^2), and it shows along the whole path (measured, `-s` prints them):

- the estimated M (5x5) is indefinite at every sample: smallest eigenvalue -1.046 (t = 0) to
  -0.399 (t = 2 s);
- so is the reduced inertia M~ = T^T M T (5x5) that the controller inverts in eq. (7): exactly
  one negative eigenvalue, smallest -9.89 (t = 0) to -2.84 (t = 2 s);
- only M~'s 2x2 block of the motion coordinates q2 (M2 + dOmega^T M1 dOmega) is positive
  definite: smallest eigenvalue 0.323 (t = 0.43 s) to 0.611.
With Table I "True" both M and M~ are positive definite along the path.

And the size of eta (eq. 7) without compensation, max |eta_i| over the nominal trial (v = 0,
the true acceleration, so Delta_v = eta): 7.12, 11.23, 10.69, 0.739, 5.30 (paper-notes: 7.1,
11.2, 10.7, 0.74, 5.3).
"""

from __future__ import annotations

import numpy as np
import pytest

from mm_drake.config import load_config
from mm_drake.core.trajectory import third_order_exponential
from mm_drake.paper import dynamics, kinematics
from mm_drake.paper.table_i import TABLE_I_ESTIMATED, TABLE_I_TRUE
from mm_drake.studies.run import TrialRunner

import oracle

MOTION = slice(3, 5)  # q21, q22 in q and in x


def desired_path():
    """(t, q2, q2dot) of the `working` trajectory at every publish period of one trial."""
    config = load_config("working")
    t, s = config.trajectory, config.simulation
    times = np.linspace(0.0, s.trial_duration, round(s.trial_duration / s.publish_period) + 1)
    start, end = np.radians(t.q2_initial_deg), np.radians(t.q2_final_deg)
    for time in times:
        q2, q2dot, _ = third_order_exponential(time, start, end, t.alpha)
        yield time, q2, q2dot


def smallest_eigenvalues(params):
    """Per sample: smallest eigenvalue of M, of M~, of M~'s motion block; negatives of M~."""
    rows = []
    for _, q2, q2dot in desired_path():
        M = dynamics.mass_matrix(kinematics.closed_chain_pose(q2), params)
        Mr = oracle.reduced_model(q2, q2dot, params).M_reduced
        eig = np.linalg.eigvalsh(Mr)
        rows.append(
            (
                np.linalg.eigvalsh(M).min(),
                eig.min(),
                np.linalg.eigvalsh(Mr[MOTION, MOTION]).min(),
                (eig < 0).sum(),
            )
        )
    return np.array(rows).T


@pytest.fixture(scope="module")
def estimated():
    return smallest_eigenvalues(TABLE_I_ESTIMATED)


def test_the_path_has_401_samples():
    assert len(list(desired_path())) == 401


def test_estimated_mass_matrix_is_indefinite_at_every_sample(estimated):
    M, _, _, _ = estimated
    print(f"\nestimated M: smallest eigenvalue {M.min():.4f} to {M.max():.4f}")
    assert (M < 0).all()
    assert M.min() == pytest.approx(-1.046, abs=0.005)
    assert M.max() == pytest.approx(-0.399, abs=0.005)


def test_estimated_reduced_inertia_is_indefinite_but_its_motion_block_is_not(estimated):
    _, Mr, block, negative = estimated
    print(
        f"\nestimated M~: smallest eigenvalue {Mr.min():.3f} to {Mr.max():.3f}; motion block "
        f"{block.min():.4f} to {block.max():.4f}"
    )
    assert (negative == 1).all()
    assert Mr.min() == pytest.approx(-9.89, abs=0.01)
    assert Mr.max() == pytest.approx(-2.84, abs=0.01)
    assert (block > 0).all()
    assert block.min() == pytest.approx(0.323, abs=0.001)
    assert block.max() == pytest.approx(0.611, abs=0.001)


def test_true_model_is_positive_definite_along_the_path():
    M, Mr, block, negative = smallest_eigenvalues(TABLE_I_TRUE)
    assert (M > 0).all() and (Mr > 0).all() and (block > 0).all() and (negative == 0).all()


def test_eta_maxima_without_compensation():
    """max |eta_i| of the uncompensated nominal trial: Delta_v = eta - v with v = 0 and the
    true acceleration (tests/test_closed_loop.py checks Delta_v = eta - v); each within half a
    unit of the last digit that paper-notes prints."""
    log = TrialRunner(load_config("no-compensator", ["estimator.kind=exact"])).run_trial(1)
    eta_max = np.abs(log.delta_v).max(axis=1)
    print("\nmax |eta|: " + ", ".join(f"{x:.3f}" for x in eta_max))
    notes = np.array([7.1, 11.2, 10.7, 0.74, 5.3])
    half_unit = np.array([0.05, 0.05, 0.05, 0.005, 0.05])
    assert (np.abs(eta_max - notes) <= half_unit).all(), eta_max
    # what the output scales of docs/CHANGES.md rest on: 15 is above every |eta_i|, and the
    # paper's c3 = 5 is below eta3
    assert eta_max.max() < 15.0 and eta_max[2] > 5.0
