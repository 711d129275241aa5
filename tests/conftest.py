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
