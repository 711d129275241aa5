"""The compensator network of section 4: v = g(Z, Theta), g = c tanh, trained by eq. (16).

Defined in torch (`TorchNetwork`); the simulation evaluates it with `NetworkEvaluator`, Drake's
C++ MultilayerPerceptron, which the tests check against torch autograd. Theta packs the layers
from the input to the output, each as its weight matrix (row-major) then its bias when biases
are on. In the paper's notation, for 6-20-20-5: S (20x6), R (20x20), W (5x20).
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


class NetworkEvaluator:
    """v = g(Z, Theta) and Theta_dot = lambda_n (dv/dTheta)^T Delta_v (eq. 16), evaluated by
    Drake's C++ MultilayerPerceptron.

    The MLP is tanh on every layer, y_(l+1) = tanh(W'_l y_l + b_l). The network's hidden scale c
    (h_(l+1) = c tanh(.)) is folded into the next layer's weights, W'_l = c W_l for l >= 1, and the
    output scale is applied outside (v = c_out tanh(.)). The rate is the MLP's backpropagation of
    the loss lambda_n (c_out * Delta_v) . y, which is lambda_n (dv/dTheta)^T Delta_v, times the
    same fold. Theta is mapped to the MLP's parameter layout (per layer the weights column-major,
    then the biases) with one index array; without biases the MLP's biases stay zero."""

    def __init__(self, spec: NetworkSpec):
        self.spec = spec
        self._mlp = None  # made at the first call: a System made while a diagram is being
        # built would shift the system ids that Drake writes into the diagram's graphviz
        self._output_scale = np.asarray(spec.scales[-1], dtype=float)
        self._dloss = np.zeros(spec.sizes[-1])
        fold = np.ones(spec.size)
        for layer, (w, _) in enumerate(spec.slices[1:], start=1):
            fold[w] = float(spec.scales[layer - 1])
        self._fold = None if (fold == 1.0).all() else fold

    def _make(self) -> None:
        from pydrake.systems.primitives import MultilayerPerceptron, PerceptronActivationType
        spec = self.spec
        mlp = MultilayerPerceptron(list(spec.sizes),
                                   [PerceptronActivationType.kTanh] * len(spec.layer_shapes))
        context = mlp.CreateDefaultContext()
        count = mlp.num_parameters()
        # where each MLP parameter is: set them to their own index and read them back per layer
        mlp.SetParameters(context, np.arange(count, dtype=float))
        index = np.empty(spec.size, dtype=np.intp)
        for layer, ((w, b), shape) in enumerate(zip(spec.slices, spec.layer_shapes)):
            index[w] = mlp.GetWeights(context, layer).reshape(-1)  # row-major
            if b is not None:
                index[b] = mlp.GetBiases(context, layer)
        self._index = index
        self._parameters = np.zeros(count)
        self._gradient = np.zeros(count)
        self._context = context
        self._mlp = mlp

    def _set(self, theta) -> None:
        if self._mlp is None:
            self._make()
        self._parameters[self._index] = theta if self._fold is None else theta * self._fold
        self._mlp.SetParameters(self._context, self._parameters)

    def forward(self, theta, z):
        """(v, trace): v a new array, the trace what `weight_rate` needs (z itself: the
        backpropagation repeats the forward pass in C++)."""
        self._set(theta)
        z = np.asarray(z, dtype=float)
        y = self._mlp.BatchOutput(self._context, z.reshape(-1, 1))
        return self._output_scale * y[:, 0], z

    def _loss(self, y, dloss_dy):
        dloss_dy[:, 0] = self._dloss
        return 0.0

    def weight_rate(self, theta, trace, delta_v, learning_rate: float) -> np.ndarray:
        """Theta_dot = lambda_n (dv/dTheta)^T Delta_v at Theta and the input of `forward`'s
        trace (eq. 16), a new array."""
        self._set(theta)
        np.multiply(self._output_scale, delta_v, out=self._dloss)
        self._dloss *= learning_rate
        self._mlp.Backpropagation(self._context, trace.reshape(-1, 1), self._loss,
                                  self._gradient)
        rate = self._gradient[self._index]
        return rate if self._fold is None else rate * self._fold
