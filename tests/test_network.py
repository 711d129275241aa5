"""The network's packing of Theta and its compiled forward pass and eq. (16), against plain numpy
written here: v = c tanh(W h + b) layer by layer, and Theta_dot = lambda (dv/dTheta)^T Delta_v
against central differences of v (torch autograd is test_fast_paths.py's oracle)."""

import numpy as np
import pytest

from mm_drake.chain.network import NetworkEvaluator, make_spec


def forward(spec, theta, z):
    h = np.asarray(z, float)
    for (W, b), c in zip(spec.unpack(theta), spec.scales):
        h = c * np.tanh(W @ h + (0.0 if b is None else b))
    return h


def test_theta_packs_the_paper_s_layers():
    # 6-20-20-5 (the paper's S 20x6, R 20x20, W 5x20): 620 weights, 665 with the biases
    assert make_spec([20, 20], 1.0, [15.0] * 5, biases=False).size == 620
    spec = make_spec([20, 20], 1.0, [15.0] * 5, biases=True)
    assert spec.size == 665
    covered = np.zeros(spec.size, int)
    for w, b in spec.slices:
        covered[w] += 1
        covered[b] += 1
    assert (covered == 1).all()  # every entry once, nothing left out
    theta = np.arange(spec.size, dtype=float)
    # R(5,5): layer 1, row 5, column 5, after S (120) and its biases (20), row-major
    assert spec.weight(theta, 1, 5, 5) == 120 + 20 + 4 * 20 + 4


@pytest.mark.parametrize("biases", [False, True])
def test_the_compiled_forward_pass_is_c_tanh_layer_by_layer(biases):
    spec = make_spec([4, 3], 2.0, [15.0, 15.0, 3.0], biases=biases, inputs=6)
    rng = np.random.default_rng(1)
    theta = rng.normal(scale=0.5, size=spec.size)
    z = rng.normal(size=6)
    v, _ = NetworkEvaluator(spec).forward(theta, z)
    np.testing.assert_allclose(v, forward(spec, theta, z), rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("biases", [False, True])
def test_eq_16_is_the_transpose_of_dv_dtheta(biases):
    spec = make_spec([4, 3], 2.0, [15.0, 15.0, 3.0], biases=biases, inputs=6)
    rng = np.random.default_rng(2)
    theta = rng.normal(scale=0.5, size=spec.size)
    z, delta_v = rng.normal(size=6), rng.normal(size=3)
    evaluator = NetworkEvaluator(spec)
    _, trace = evaluator.forward(theta, z)
    rate = evaluator.weight_rate(theta, trace, delta_v, 0.25)
    h = 1e-6
    J = np.empty((3, spec.size))
    for i in range(spec.size):
        step = np.zeros(spec.size)
        step[i] = h
        J[:, i] = (forward(spec, theta + step, z) - forward(spec, theta - step, z)) / (2 * h)
    np.testing.assert_allclose(rate, 0.25 * J.T @ delta_v, rtol=1e-6, atol=1e-8)
