"""The compensator network of section 4: v = g(Z, Theta), g = c tanh, trained by eq. (16).

Defined in torch (`TorchNetwork`); the inner loop of the simulation uses `forward` and
`weight_rate`, a numpy manual backpropagation of the same network, checked against torch
autograd in the tests. Theta packs the layers from the input to the output, each as its weight
matrix (row-major) then its bias when biases are on. In the paper's notation, for 6-20-20-5:
S (20x6), R (20x20), W (5x20).
"""
from __future__ import annotations

import dataclasses as dc
import functools

import numpy as np


@dc.dataclass(frozen=True)
class NetworkSpec:
    sizes: tuple            # (inputs, hidden..., outputs), e.g. (6, 20, 20, 5)
    scales: tuple           # c of each layer's c tanh, one array per layer (hidden: scalar)
    biases: bool = False

    @functools.cached_property
    def layer_shapes(self):
        return [(self.sizes[i + 1], self.sizes[i]) for i in range(len(self.sizes) - 1)]

    @property
    def size(self) -> int:
        return sum(o * i + (o if self.biases else 0) for o, i in self.layer_shapes)

    @functools.cached_property
    def slices(self):
        """Per layer (weight slice, bias slice or None) into Theta."""
        out, start = [], 0
        for o, i in self.layer_shapes:
            w = slice(start, start + o * i)
            start += o * i
            b = None
            if self.biases:
                b = slice(start, start + o)
                start += o
            out.append((w, b))
        return out

    def unpack(self, theta):
        """[(weight (o, i), bias (o,) or None)] per layer, views into theta."""
        return [(theta[w].reshape(shape), None if b is None else theta[b])
                for (w, b), shape in zip(self.slices, self.layer_shapes)]

    def weight(self, theta, layer: int, row: int, column: int) -> float:
        """One weight, 1-based row and column as in the paper (R(5,5): layer 1, 5, 5)."""
        return self.unpack(theta)[layer][0][row - 1, column - 1]


def make_spec(hidden_sizes, hidden_scale: float, output_scale, biases: bool,
              inputs: int = 6) -> NetworkSpec:
    sizes = (inputs, *hidden_sizes, len(output_scale))
    scales = tuple([np.float64(hidden_scale)] * len(hidden_sizes)
                   + [np.asarray(output_scale, dtype=float)])
    return NetworkSpec(sizes=sizes, scales=scales, biases=biases)


def initial_weights(spec: NetworkSpec, init: str, init_scale, seed: int) -> np.ndarray:
    """Theta at the first trial: per layer U(-s, s) ("uniform", s = init_scale of the layer) or
    s times the Glorot-uniform bound sqrt(6 / (fan_in + fan_out)) ("glorot"). Biases start at
    zero. Drawn with torch's generator from `seed`, so it is the torch network's init."""
    import torch
    generator = torch.Generator().manual_seed(int(seed))
    theta = np.zeros(spec.size)
    for (w, b), (o, i), s in zip(spec.slices, spec.layer_shapes, init_scale):
        bound = s * (np.sqrt(6.0 / (i + o)) if init == "glorot" else 1.0)
        draw = torch.rand(o * i, generator=generator, dtype=torch.float64)
        theta[w] = ((2 * draw - 1) * bound).numpy()
    return theta


def forward(spec: NetworkSpec, theta, z):
    """v (outputs,) and the per-layer (input, tanh) kept for `weight_rate`."""
    h = np.asarray(z, dtype=float)
    trace = []
    for (W, b), c in zip(spec.unpack(theta), spec.scales):
        pre = W @ h
        if b is not None:
            pre += b
        t = np.tanh(pre)
        trace.append((h, t))
        h = c * t
    return h, trace


def weight_rate(spec: NetworkSpec, theta, trace, delta_v, learning_rate: float) -> np.ndarray:
    """Theta_dot = lambda_n (dv/dTheta)^T Delta_v (eq. 16 with d(Delta_v)/dTheta = -dv/dTheta)."""
    rate = np.empty(spec.size)
    layers = spec.unpack(theta)
    grad = learning_rate * np.asarray(delta_v, dtype=float)  # d J / d(layer output), scaled
    for index in range(len(layers) - 1, -1, -1):
        (W, _), (h, t), c = layers[index], trace[index], spec.scales[index]
        w_slice, b_slice = spec.slices[index]
        delta = grad * c * (1.0 - t * t)
        rate[w_slice] = np.outer(delta, h).reshape(-1)
        if b_slice is not None:
            rate[b_slice] = delta
        if index:
            grad = W.T @ delta
    return rate


class TorchNetwork:
    """The network in torch: the definition the numpy fast path is tested against."""

    def __init__(self, spec: NetworkSpec, theta):
        import torch
        self.spec = spec
        self._torch = torch
        self.layers = torch.nn.ModuleList(
            torch.nn.Linear(i, o, bias=spec.biases, dtype=torch.float64)
            for o, i in spec.layer_shapes)
        with torch.no_grad():
            for layer, (W, b) in zip(self.layers, spec.unpack(np.asarray(theta, dtype=float))):
                layer.weight.copy_(torch.from_numpy(W.copy()))
                if b is not None:
                    layer.bias.copy_(torch.from_numpy(b.copy()))
        self.scales = [torch.as_tensor(c, dtype=torch.float64) for c in spec.scales]

    def parameters(self):
        return [p for layer in self.layers for p in layer.parameters()]

    def __call__(self, z):
        h = self._torch.as_tensor(z, dtype=self._torch.float64)
        for layer, c in zip(self.layers, self.scales):
            h = c * self._torch.tanh(layer(h))
        return h

    def theta(self) -> np.ndarray:
        """Parameters flattened in Theta's order (weight then bias, layer by layer)."""
        return np.concatenate([p.detach().numpy().reshape(-1) for p in self.parameters()])
