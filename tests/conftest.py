import gc

import numpy as np
import pytest

from mm_drake.paper import kinematics

INITIAL_Q2 = np.radians([90.0, 30.0])
FINAL_Q2 = np.radians([70.0, 60.0])


@pytest.fixture
def initial_pose():
    return kinematics.closed_chain_pose(INITIAL_Q2)


@pytest.fixture
def rng():
    return np.random.default_rng(1234)


@pytest.fixture(autouse=True, scope="module")
def _garbage_freed_on_the_main_thread():
    """After each test file, its cyclic garbage is freed here, on the main thread: a Meshcat a
    test dropped (tests/test_meshcat.py says why that matters) is never left for a thread that
    a later file starts (a fake scheduler's server, a Dask client) to free."""
    yield
    gc.collect()
