"""The compensator network of section 4: v = g(Z, Theta), g = c tanh, trained by eq. (16).

Defined in torch (`TorchNetwork`); the simulation evaluates it with `NetworkEvaluator`, the
forward pass and eq. (16) by backpropagation compiled with numba, which the tests check against
torch autograd. Theta packs the layers
from the input to the output, each as its weight matrix (row-major) then its bias when biases
are on. In the paper's notation, for 6-20-20-5: S (20x6), R (20x20), W (5x20).
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math

import numba
import numpy as np

from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401  (first: the kernels' cache stamp)


@dc.dataclass(frozen=True)
class NetworkSpec:
    sizes: tuple  # (inputs, hidden..., outputs), e.g. (6, 20, 20, 5)
    scales: tuple  # c of each layer's c tanh, one array per layer (hidden: scalar)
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
        return [
            (theta[w].reshape(shape), None if b is None else theta[b])
            for (w, b), shape in zip(self.slices, self.layer_shapes)
        ]

    def weight(self, theta, layer: int, row: int, column: int) -> float:
        """One weight, 1-based row and column as in the paper (R(5,5): layer 1, 5, 5)."""
        return self.unpack(theta)[layer][0][row - 1, column - 1]


def make_spec(
    hidden_sizes, hidden_scale: float, output_scale, biases: bool, inputs: int = 6
) -> NetworkSpec:
    sizes = (inputs, *hidden_sizes, len(output_scale))
    scales = tuple(
        [np.float64(hidden_scale)] * len(hidden_sizes) + [np.asarray(output_scale, dtype=float)]
    )
    return NetworkSpec(sizes=sizes, scales=scales, biases=biases)


def initial_weights(spec: NetworkSpec, init: str, init_scale, seed: int) -> np.ndarray:
    """Theta at the first trial: per layer U(-s, s) ("uniform", s = init_scale of the layer) or
    s times the Glorot-uniform bound sqrt(6 / (fan_in + fan_out)) ("glorot"). Biases start at
    zero. The draws are torch's (torch.rand(..., generator=torch.Generator().manual_seed(seed),
    dtype=torch.float64), layer after layer; the tests compare), made without importing torch
    (TorchUniform)."""
    generator = TorchUniform(seed)
    theta = np.zeros(spec.size)
    for (w, _), (o, i), s in zip(spec.slices, spec.layer_shapes, init_scale):
        bound = s * (np.sqrt(6.0 / (i + o)) if init == "glorot" else 1.0)
        theta[w] = (2 * generator.rand(o * i) - 1) * bound
    return theta


class TorchUniform:
    """torch.rand's float64 draws of a CPU generator seeded with manual_seed(seed), without
    torch (whose import costs over a second of start-up): torch's mt19937 is the reference
    Mersenne twister with its 32-bit seeding (numpy's RandomState), and each double is the low
    53 bits of two consecutive 32-bit outputs (the first high) times 2^-53."""

    def __init__(self, seed: int):
        self._state = np.random.RandomState(int(seed))

    def rand(self, count: int) -> np.ndarray:
        raw = self._state.randint(0, 2**32, size=2 * count, dtype=np.uint32).astype(np.uint64)
        bits = ((raw[0::2] << np.uint64(32)) | raw[1::2]) & np.uint64((1 << 53) - 1)
        return bits.astype(np.float64) * 2.0**-53


class TorchNetwork:
    """The network in torch: the definition the numpy fast path is tested against."""

    def __init__(self, spec: NetworkSpec, theta):
        import torch

        self.spec = spec
        self._torch = torch
        self.layers = torch.nn.ModuleList(
            torch.nn.Linear(i, o, bias=spec.biases, dtype=torch.float64)
            for o, i in spec.layer_shapes
        )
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


@numba.njit(cache=True)
def normalized_inputs(x, acceleration, q2, q2dot, centre, scale):
    """Z = (q2, q2dot, q2'') from the state x (at the indices q2, q2dot) and the acceleration,
    as (Z - centre) * scale (scale: 1 / half range)."""
    k = q2.shape[0]
    z = np.empty(3 * k)
    for c in range(k):
        z[c] = (x[q2[c]] - centre[c]) * scale[c]
        z[k + c] = (x[q2dot[c]] - centre[k + c]) * scale[k + c]
        z[2 * k + c] = (acceleration[c] - centre[2 * k + c]) * scale[2 * k + c]
    return z


@numba.njit(cache=True)
def network_forward(theta, z, sizes, unit_scale, biases):
    """(v, trace) of v = g(Z, Theta): per layer h_(layer+1) = c_l tanh(W_l h_l + b_l), with W_l
    row-major then b_l (when biases) in Theta, layer after layer; unit_scale holds c of every
    unit of every layer (the hidden scale repeated, then the output scales). trace: the input
    and every layer's tanh, concatenated (what network_rate needs)."""
    layers = sizes.shape[0] - 1
    total = z.shape[0]
    for layer in range(layers):
        total += sizes[layer + 1]
    trace = np.empty(total)
    trace[: z.shape[0]] = z
    h = z.copy()
    offset, start, unit = 0, z.shape[0], 0
    for layer in range(layers):
        rows, columns = sizes[layer + 1], sizes[layer]
        out = np.empty(rows)
        for r in range(rows):
            acc = 0.0
            base = offset + r * columns
            for c in range(columns):
                acc += theta[base + c] * h[c]
            if biases:
                acc += theta[offset + rows * columns + r]
            t = math.tanh(acc)
            trace[start + r] = t
            out[r] = unit_scale[unit + r] * t
        offset += rows * columns + (rows if biases else 0)
        start += rows
        unit += rows
        h = out
    return h, trace


@numba.njit(cache=True)
def network_rate(theta, trace, delta_v, learning_rate, sizes, unit_scale, biases):
    """Theta_dot = lambda_n (dv/dTheta)^T Delta_v (eq. 16 with d(Delta_v)/dTheta = -dv/dTheta)
    by backpropagation through the trace of network_forward."""
    layers = sizes.shape[0] - 1
    rate = np.empty(theta.shape[0])
    # where each layer's parameters, tanh values and unit scales start
    offsets = np.empty(layers, np.int64)
    starts = np.empty(layers + 1, np.int64)
    units = np.empty(layers, np.int64)
    offset, start, unit = 0, 0, 0
    for layer in range(layers):
        offsets[layer], starts[layer], units[layer] = offset, start, unit
        offset += sizes[layer + 1] * sizes[layer] + (sizes[layer + 1] if biases else 0)
        start += sizes[layer]
        unit += sizes[layer + 1]
    starts[layers] = start
    grad = learning_rate * delta_v
    for layer in range(layers - 1, -1, -1):
        rows, columns = sizes[layer + 1], sizes[layer]
        t0 = starts[layer + 1]  # this layer's tanh in the trace
        h0 = starts[layer]  # its input: z, or the previous layer's c * tanh
        delta = np.empty(rows)
        for r in range(rows):
            t = trace[t0 + r]
            delta[r] = grad[r] * unit_scale[units[layer] + r] * (1.0 - t * t)
        for r in range(rows):
            base = offsets[layer] + r * columns
            for c in range(columns):
                h = trace[h0 + c]
                if layer:
                    h *= unit_scale[units[layer - 1] + c]
                rate[base + c] = delta[r] * h
            if biases:
                rate[offsets[layer] + rows * columns + r] = delta[r]
        if layer:
            back = np.zeros(columns)
            for r in range(rows):
                base = offsets[layer] + r * columns
                for c in range(columns):
                    back[c] += theta[base + c] * delta[r]
            grad = back
    return rate


class NetworkEvaluator:
    """v = g(Z, Theta) and Theta_dot = lambda_n (dv/dTheta)^T Delta_v (eq. 16) for a spec,
    compiled (network_forward, network_rate); tests check both against torch autograd."""

    def __init__(self, spec: NetworkSpec):
        self.spec = spec
        self._sizes = np.array(spec.sizes, dtype=np.int64)
        self._unit_scale = np.concatenate(
            [
                np.broadcast_to(np.asarray(c, float), (o,))
                for c, (o, _) in zip(spec.scales, spec.layer_shapes)
            ]
        )
        self._biases = bool(spec.biases)

    def forward(self, theta, z):
        """(v, trace): v a new array, the trace what `weight_rate` needs."""
        return network_forward(theta, z, self._sizes, self._unit_scale, self._biases)

    def weight_rate(self, theta, trace, delta_v, learning_rate: float) -> np.ndarray:
        """Theta_dot at Theta and the trace of `forward`, a new array."""
        return network_rate(
            theta,
            trace,
            np.asarray(delta_v, float),
            float(learning_rate),
            self._sizes,
            self._unit_scale,
            self._biases,
        )
