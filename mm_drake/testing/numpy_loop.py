"""The whole closed loop in plain numpy, without Drake: an independent check of the diagram and
the baseline that its speed is measured against (scripts/benchmark.py --end-to-end).

What a researcher writes without Drake: one state vector (q, qdot, the Kalman estimator's
(v_hat, a_hat), the network's Theta), one derivative function that follows the equations in
matrix form, and fixed-step RK4 at the configured step. Nothing of the package's math is used
(kinematics, dynamics, appendix_g, closed_chain, the teams, network's forward pass and
backpropagation, the Drake systems): only the config, Table I and the arm geometry, and the
network's initial Theta (so that both loops start from the same weights).

One derivative evaluation at (t, X):
  1. the desired task (section 6): q2^d, q2dot^d, q2ddot^d, lambda^d on third-order
     exponentials;
  2. the acceleration estimate: the Kalman filter's a_hat (or the plant's qddot with
     estimator.kind exact, without a network reading it);
  3. the network v = g(Z, Theta), Z = (q2, q2dot, a_hat) normalised by the centre and the
     half-range of each input over the task (network.normalize_inputs);
  4. the controller's reduced model at q~ = (Omega(q2), q2): M~ = T^T M T,
     h~ = T^T (M Tdot xdot + h) (eq. 3), and eq. (6),
       T^T tau = M~ a + h~ + E1^T Kf E1 T^T (f^d - f) + T^T f^d,  f = J^T lambda,
     which is affine in lambda: tau = tau_ff - G lambda;
  5. the plant (true parameters) with that force law closed at the same instant, one KKT solve
       [M, J^T + G; J, 0] [qddot; lambda] = [tau_ff - h; -Jdot qdot - 2 a J qdot - a^2 phi]
     (eq. 17 with Baumgarte's drift stabilisation at rate a);
  6. the control error of eq. (7), Delta_v = e'' + Kv e' + Kp e + M~^-1 (Kf_bar + T^T)(f^d - f),
     with the estimated acceleration, and the learning law of eq. (16),
     Theta_dot = +lambda_n (dv/dTheta)^T Delta_v.

`run_numpy_loop(config, trials)` runs repeated trials (the plant and the estimator reset, the
weights carried over) and returns one row per trial with the metrics of mm_drake.studies.run (L2
norms by the trapezoid rule on the samples at every step) and the wall times.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time

import numpy as np

from ..chain.network import initial_weights, make_spec
from ..config.schema import Config, ScenarioConfig
from ..paper.table_i import BASE_POSITIONS, LINK_LENGTHS

ARM1 = np.array(LINK_LENGTHS[0])  # robot 1's links, m
ARM2 = np.array(LINK_LENGTHS[1])  # robot 2's links, m
BASE1 = np.array(BASE_POSITIONS[0])
BASE2 = np.array(BASE_POSITIONS[1])
E1 = np.eye(5)[:3]  # selects x1 = qbar1 - Omega(qbar2) (3 x 5)
E2 = np.eye(5)[3:]  # selects x2 = qbar2 (2 x 5)
NORMALIZATION_SAMPLES = 401  # samples of the task for the input normalisation, as the diagram

# the Butcher tableaux (c, a, b) of the fixed-step schemes
TABLEAUX = {
    "rk4": (
        (0.0, 0.5, 0.5, 1.0),
        ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
        (1 / 6, 1 / 3, 1 / 3, 1 / 6),
    ),
    # Kutta's third-order method, the tableau of Drake's RungeKutta3Integrator
    "rk3": ((0.0, 0.5, 1.0), ((), (0.5,), (-1.0, 2.0)), (1 / 6, 2 / 3, 1 / 6)),
}


# ---------------------------------------------------------------- the task (section 6)


def third_order_exponential(t: float, start, end, alpha: float):
    """y = y0 + d - d (1 + a t + a^2 t^2 / 2) e^(-a t), d = yf - y0: (y, y', y'')."""
    start, d = np.asarray(start, float), np.asarray(end, float) - np.asarray(start, float)
    e = math.exp(-alpha * t)
    return (
        start + d - d * (1 + alpha * t + 0.5 * (alpha * t) ** 2) * e,
        d * 0.5 * alpha**3 * t**2 * e,
        d * alpha**3 * (t - 0.5 * alpha * t**2) * e,
    )


@dc.dataclass(frozen=True)
class Task:
    q2_start: np.ndarray
    q2_end: np.ndarray
    lambda_start: np.ndarray
    lambda_end: np.ndarray
    alpha: float

    def at(self, t: float):
        """(q2^d, q2dot^d, q2ddot^d, lambda^d)."""
        q2d, q2dotd, q2ddotd = third_order_exponential(t, self.q2_start, self.q2_end, self.alpha)
        lambda_d = third_order_exponential(t, self.lambda_start, self.lambda_end, self.alpha)[0]
        return q2d, q2dotd, q2ddotd, lambda_d


def input_normalization(task: Task, duration: float):
    """(centre, half-range) of each network input (q2, q2dot, q2ddot) over the desired task."""
    samples = np.array(
        [np.concatenate(task.at(t)[:3]) for t in np.linspace(0.0, duration, NORMALIZATION_SAMPLES)]
    )
    low, high = samples.min(axis=0), samples.max(axis=0)
    half = (high - low) / 2
    return (high + low) / 2, np.where(half > 1e-12, half, 1.0)


# ---------------------------------------------------------------- dynamics (Appendix G)


def mass_matrix(q, c3, c2) -> np.ndarray:
    """M = diag(M1, M2), Appendix G with the corrected M1[1,1]; c3 = (c1..c6) of robot 1,
    c2 = (c4, c5, c6) of robot 2."""
    c1, cc2, cc3, c4, c5, c6 = c3
    d4, d5, d6 = c2
    cos2, cos3, cos23, cos22 = math.cos(q[1]), math.cos(q[2]), math.cos(q[1] + q[2]), math.cos(q[4])
    M1 = np.array(
        [
            [
                c1 + c4 + c6 + 2 * c5 * cos2 + 2 * cc2 * cos3 + 2 * cc3 * cos23,
                c1 + c4 + c5 * cos2 + 2 * cc2 * cos3 + cc3 * cos23,
                c1 + cc2 * cos3 + cc3 * cos23,
            ],
            [
                c1 + c4 + c5 * cos2 + 2 * cc2 * cos3 + cc3 * cos23,
                c1 + c4 + 2 * cc2 * cos3,
                c1 + cc2 * cos3,
            ],
            [c1 + cc2 * cos3 + cc3 * cos23, c1 + cc2 * cos3, c1],
        ]
    )
    M2 = np.array([[d4 + d6 + 2 * d5 * cos22, d4 + d5 * cos22], [d4 + d5 * cos22, d4]])
    M = np.zeros((5, 5))
    M[:3, :3], M[3:, 3:] = M1, M2
    return M


def mass_matrix_gradient(q, c3, c2) -> np.ndarray:
    """dM/dq as (5, 5, 5): [:, :, k] = dM/dq_k (only q12, q13, q22 appear in M)."""
    _, cc2, cc3, _, c5, _ = c3
    d5 = c2[1]
    sin2, sin3, sin23, sin22 = math.sin(q[1]), math.sin(q[2]), math.sin(q[1] + q[2]), math.sin(q[4])
    dM = np.zeros((5, 5, 5))
    dM[:3, :3, 1] = [
        [-2 * c5 * sin2 - 2 * cc3 * sin23, -c5 * sin2 - cc3 * sin23, -cc3 * sin23],
        [-c5 * sin2 - cc3 * sin23, 0.0, 0.0],
        [-cc3 * sin23, 0.0, 0.0],
    ]
    dM[:3, :3, 2] = [
        [
            -2 * cc2 * sin3 - 2 * cc3 * sin23,
            -2 * cc2 * sin3 - cc3 * sin23,
            -cc2 * sin3 - cc3 * sin23,
        ],
        [-2 * cc2 * sin3 - cc3 * sin23, -2 * cc2 * sin3, -cc2 * sin3],
        [-cc2 * sin3 - cc3 * sin23, -cc2 * sin3, 0.0],
    ]
    dM[3:, 3:, 4] = [[-2 * d5 * sin22, -d5 * sin22], [-d5 * sin22, 0.0]]
    return dM


def bias(q, qdot, c3, c2) -> np.ndarray:
    """h = C(q, qdot) qdot with C from the Christoffel symbols of M (no gravity):
    h_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) qdot_j qdot_k."""
    dM = mass_matrix_gradient(q, c3, c2)
    return np.einsum("ijk,j,k->i", dM, qdot, qdot) - 0.5 * np.einsum("jki,j,k->i", dM, qdot, qdot)


# ---------------------------------------------------------------- kinematics (section 6)
# Points of the plane as complex numbers x + i y: link k of a chain is l_k e^(i theta_k) with
# theta_k the sum of the joint angles up to k; d/dq_j of it is i times it for j <= k.


def _links(angles, lengths) -> np.ndarray:
    """The links of a planar chain as complex vectors, (n,)."""
    return lengths * np.exp(1j * np.cumsum(angles))


def _tip_jacobian(links) -> np.ndarray:
    """d tip / d joints as complex numbers, (n,): entry j is i times the sum of links k >= j."""
    return 1j * np.cumsum(links[::-1])[::-1]


def constraint(q) -> np.ndarray:
    """phi1..phi3: tip x and tip y of robot 1 minus those of robot 2, and the orientation
    mismatch q11 + q12 + q13 - q21 - q22 + pi (the two last links form one common link)."""
    gap = (BASE1 @ (1, 1j) + _links(q[:3], ARM1).sum()) - (
        BASE2 @ (1, 1j) + _links(q[3:], ARM2).sum()
    )
    return np.array([gap.real, gap.imag, q[:3].sum() - q[3:].sum() + math.pi])


def constraint_jacobian(q) -> np.ndarray:
    """J = dphi/dq (3, 5)."""
    tip = np.concatenate([_tip_jacobian(_links(q[:3], ARM1)), -_tip_jacobian(_links(q[3:], ARM2))])
    return np.array([tip.real, tip.imag, [1.0, 1.0, 1.0, -1.0, -1.0]])


def constraint_bias(q, qdot) -> np.ndarray:
    """Jdot qdot (3,): link k turns at the absolute rate w_k, so at zero qddot it accelerates
    by -w_k^2 times itself."""
    gap = -(np.cumsum(qdot[:3]) ** 2) @ _links(q[:3], ARM1) + (np.cumsum(qdot[3:]) ** 2) @ _links(
        q[3:], ARM2
    )
    return np.array([gap.real, gap.imag, 0.0])


def omega(q2) -> np.ndarray:
    """qbar1 = Omega(qbar2), robot 1's joints that close the chain, on the elbow branch of the
    initial pose (q12 < 0): robot 1's wrist is the common tip moved back along the common
    link (robot 1's last link points opposite to robot 2's)."""
    links2 = _links(q2, ARM2)
    direction = links2[-1] / ARM2[-1]
    wrist = BASE2 @ (1, 1j) + links2.sum() + ARM1[2] * direction - BASE1 @ (1, 1j)
    a, b = ARM1[0], ARM1[1]
    cos12 = (abs(wrist) ** 2 - a * a - b * b) / (2 * a * b)
    if not abs(cos12) < 1.0:
        raise ValueError(f"q2 = {np.degrees(q2).tolist()} deg: robot 1 cannot reach the tip")
    q12 = -math.acos(cos12)
    q11 = np.angle(wrist) - math.atan2(b * math.sin(q12), a + b * math.cos(q12))
    q13 = q2.sum() - math.pi - q11 - q12
    return np.array([q11, q12, q13])


# ---------------------------------------------------------------- the controller (eqs. 3, 6, 7)


@dc.dataclass(frozen=True)
class Reduced:
    T: np.ndarray  # dQ/dx (5, 5)
    J: np.ndarray  # the constraint Jacobian at q~ (3, 5)
    M: np.ndarray  # M~ = T^T M T (5, 5)
    h: np.ndarray  # h~ = T^T (M Tdot xdot + h) (5,)


def reduced_model(q2, q2dot, c3, c2) -> Reduced:
    """The controller's model on the manifold: q~ = (Omega(q2), q2), xdot = (0, q2dot),
    qdot~ = T xdot, and Tdot xdot = (-J1^-1 Jdot qdot~, 0) (from J qdot = 0 on the manifold)."""
    q = np.concatenate([omega(q2), q2])
    J = constraint_jacobian(q)
    J1, J2 = J[:, :3], J[:, 3:]
    T = np.eye(5)
    T[:3, 3:] = -np.linalg.solve(J1, J2)  # dOmega
    xdot = E2.T @ q2dot
    qdot = T @ xdot
    Tdot_xdot = E1.T @ -np.linalg.solve(J1, constraint_bias(q, qdot))
    M = mass_matrix(q, c3, c2)
    return Reduced(T=T, J=J, M=T.T @ M @ T, h=T.T @ (M @ Tdot_xdot + bias(q, qdot, c3, c2)))


def hybrid_control(model: Reduced, gains, a, lambda_d):
    """Eq. (6), T^T tau = M~ a + h~ + E1^T Kf E1 T^T (f^d - f) + T^T f^d with f = J^T lambda,
    split as tau = tau_ff - G lambda (the plant closes the force loop): (tau_ff, G)."""
    T, J = model.T, model.J
    Kf = np.diag(gains.kf)
    force_rows = E1.T @ Kf @ E1 @ T.T @ J.T  # E1^T Kf E1 T^T J^T (5 x 3)
    tau_ff = np.linalg.solve(
        T.T, model.M @ a + model.h + force_rows @ lambda_d + T.T @ J.T @ lambda_d
    )
    return tau_ff, np.linalg.solve(T.T, force_rows)


def control_error(model: Reduced, gains, e, edot, eddot, lambda_d, lambda_):
    """Eq. (7): Delta_v = e'' + Kv e' + Kp e + M~^-1 (E1^T Kf E1 + I) T^T (f^d - f), with the
    motion errors e = x^d - x on x2 = q2 (the controller takes x1 = 0)."""
    T, J = model.T, model.J
    Kf_bar = E1.T @ np.diag(gains.kf) @ E1
    force = np.linalg.solve(model.M, (Kf_bar + np.eye(5)) @ T.T @ J.T @ (lambda_d - lambda_))
    return E2.T @ (eddot + np.diag(gains.kv) @ edot + np.diag(gains.kp) @ e) + force


def plant_dynamics(q, qdot, tau_ff, G, c3, c2, baumgarte: float):
    """(qddot, lambda) of M qddot + h = tau_ff - G lambda - J^T lambda under
    phi'' + 2 a phi' + a^2 phi = 0, one KKT solve."""
    M = mass_matrix(q, c3, c2)
    J = constraint_jacobian(q)
    K = np.block([[M, J.T + G], [J, np.zeros((3, 3))]])
    rhs = np.concatenate(
        [
            tau_ff - bias(q, qdot, c3, c2),
            -constraint_bias(q, qdot) - 2 * baumgarte * J @ qdot - baumgarte**2 * constraint(q),
        ]
    )
    solution = np.linalg.solve(K, rhs)
    return solution[:5], solution[5:]


# ---------------------------------------------------------------- the network (section 4)


class Network:
    """v = g(Z, Theta): layers h_l = c_l tanh(W_l h_(l-1) + b_l); Theta packs the layers from
    the input to the output, each as W_l (row-major) then b_l when there are biases."""

    def __init__(self, sizes, scales, biases: bool):
        self.shapes = [(sizes[i + 1], sizes[i]) for i in range(len(sizes) - 1)]
        self.scales = scales
        self.biases = biases
        self.size = sum(o * i + (o if biases else 0) for o, i in self.shapes)

    def layers(self, theta):
        out, start = [], 0
        for o, i in self.shapes:
            W = theta[start : start + o * i].reshape(o, i)
            start += o * i
            b = np.zeros(o)
            if self.biases:
                b = theta[start : start + o]
                start += o
            out.append((W, b))
        return out

    def forward(self, theta, z):
        """(v, the layers' inputs and tanh values)."""
        h, trace = z, []
        for (W, b), c in zip(self.layers(theta), self.scales):
            t = np.tanh(W @ h + b)
            trace.append((h, t))
            h = c * t
        return h, trace

    def weight_rate(self, theta, trace, delta_v, rate: float):
        """Eq. (16): Theta_dot = rate (dv/dTheta)^T Delta_v, by backpropagation."""
        layers = self.layers(theta)
        grads, g = [], np.asarray(delta_v, float)
        for (W, _), (h, t), c in reversed(list(zip(layers, trace, self.scales))):
            delta = g * c * (1 - t**2)
            grads.append(
                np.concatenate([np.outer(delta, h).ravel()] + ([delta] if self.biases else []))
            )
            g = W.T @ delta
        return rate * np.concatenate(grads[::-1])


# ---------------------------------------------------------------- the closed loop


@dc.dataclass(frozen=True)
class Gains:
    kp: np.ndarray
    kv: np.ndarray
    kf: np.ndarray


class ClosedLoop:
    """The state X = (q (5), qdot (5), v_hat (2), a_hat (2), Theta) and its derivative."""

    def __init__(self, config: Config, normalization=None):
        _check_supported(config)
        self.config = config
        t = config.trajectory
        self.task = Task(
            np.radians(t.q2_initial_deg),
            np.radians(t.q2_final_deg),
            np.asarray(t.lambda_initial, float),
            np.asarray(t.lambda_final, float),
            t.alpha,
        )
        self.gains = Gains(
            *(np.asarray(g, float) for g in (config.gains.kp, config.gains.kv, config.gains.kf))
        )
        self.true = (config.plant_parameters.three_link, config.plant_parameters.two_link)
        self.nominal = (
            config.controller_parameters.three_link,
            config.controller_parameters.two_link,
        )
        self.baumgarte = config.simulation.baumgarte
        w = config.estimator.bandwidth
        # the steady-state Kalman gain of vdot = a, adot = noise with q / r = w^4
        self.kalman = (math.sqrt(2) * w, w * w)
        self.exact_acceleration = config.estimator.kind == "exact"
        n = config.network
        self.network = None
        if n.enabled:
            self.network = Network(
                (6, *n.hidden_sizes, 5),
                [n.hidden_scale] * len(n.hidden_sizes) + [np.asarray(n.output_scale, float)],
                n.biases,
            )
            if normalization is None:
                normalization = (
                    input_normalization(self.task, config.simulation.trial_duration)
                    if n.normalize_inputs
                    else (np.zeros(6), np.ones(6))
                )
            self.centre, self.half_range = (np.asarray(a, float) for a in normalization)
        self.theta_size = self.network.size if self.network else 0

    def initial_state(self, theta) -> np.ndarray:
        q2 = self.task.q2_start
        return np.concatenate([omega(q2), q2, np.zeros(5), np.zeros(4), np.asarray(theta, float)])

    def derivative(self, t: float, X):
        """(Xdot, the signals logged at this instant: Delta_v, lambda, lambda^d, q2^d, phi)."""
        q, qdot, estimate, theta = X[:5], X[5:10], X[10:14], X[14:]
        q2, q2dot = q[3:], qdot[3:]
        v_hat, a_hat = estimate[:2], estimate[2:]
        q2d, q2dotd, q2ddotd, lambda_d = self.task.at(t)
        v = np.zeros(5)
        if self.network:
            read = q2ddotd if self.config.network.acceleration_input == "desired" else a_hat
            z = (np.concatenate([q2, q2dot, read]) - self.centre) / self.half_range
            v, trace = self.network.forward(theta, z)
        model = reduced_model(q2, q2dot, *self.nominal)
        e, edot = q2d - q2, q2dotd - q2dot
        a = E2.T @ (q2ddotd + np.diag(self.gains.kv) @ edot + np.diag(self.gains.kp) @ e) + v
        tau_ff, G = hybrid_control(model, self.gains, a, lambda_d)
        qddot, lambda_ = plant_dynamics(q, qdot, tau_ff, G, *self.true, self.baumgarte)
        acceleration = qddot[3:] if self.exact_acceleration else a_hat
        delta_v = control_error(
            model, self.gains, e, edot, q2ddotd - acceleration, lambda_d, lambda_
        )
        l1, l2 = self.kalman
        estimate_rate = np.concatenate([a_hat + l1 * (q2dot - v_hat), l2 * (q2dot - v_hat)])
        theta_rate = (
            self.network.weight_rate(theta, trace, delta_v, self.config.network.learning_rate)
            if self.network
            else np.zeros(0)
        )
        Xdot = np.concatenate([qdot, qddot, estimate_rate, theta_rate])
        return Xdot, (delta_v, lambda_, lambda_d, q2d, constraint(q), q)

    def run_trial(self, trial: int, theta, scheme: str = "rk4"):
        """One trial from the initial pose at rest, the estimator at zero, the weights theta:
        (metrics, theta at the end, logged signals)."""
        s = self.config.simulation
        h = s.step
        steps = round(s.trial_duration / h)
        c, a, b = TABLEAUX[scheme]
        X = self.initial_state(theta)
        samples = []
        for k in range(steps + 1):
            t = k * h
            slope, signals = self.derivative(t, X)
            samples.append(signals)
            self._monitor(trial, t, signals)
            if k == steps:
                break
            slopes = [slope]
            for ci, ai in zip(c[1:], a[1:]):
                stage = X + h * sum(aij * kj for aij, kj in zip(ai, slopes))
                slopes.append(self.derivative(t + ci * h, stage)[0])
            X = X + h * sum(bi * ki for bi, ki in zip(b, slopes))
        logs = [np.array(column).T for column in zip(*samples)]
        return _metrics(np.arange(steps + 1) * h, *logs), X[14:], logs

    def _monitor(self, trial: int, t: float, signals) -> None:
        s = self.config.simulation
        residual = np.abs(signals[4]).max()
        if not (
            residual <= s.residual_bound and all(np.abs(x).max() <= s.signal_bound for x in signals)
        ):
            raise RuntimeError(
                f"numpy loop: trial {trial} diverged at t = {t:.4f} s "
                f"(constraint residual {residual:.3g}, bound {s.residual_bound:g})"
            )


def _l2(times, samples) -> float:
    samples = np.atleast_2d(samples)
    return math.sqrt(np.trapezoid((samples**2).sum(axis=0), times))


def _metrics(times, delta_v, lambda_, lambda_d, q2d, residual, q) -> dict:
    position, force = q2d - q[3:], lambda_d - lambda_
    return {
        "mu": _l2(times, delta_v),
        "position_error": _l2(times, position),
        "force_error": _l2(times, force),
        "peak_position_error_deg": float(np.degrees(np.abs(position).max())),
        "peak_position_error_q21_deg": float(np.degrees(np.abs(position[0]).max())),
        "peak_position_error_q22_deg": float(np.degrees(np.abs(position[1]).max())),
        "peak_force_error": float(np.abs(force).max()),
        "peak_residual": float(np.abs(residual).max()),
    }


# ---------------------------------------------------------------- entry point


@dc.dataclass
class NumpyRun:
    rows: list  # one dict per trial: trial, mu, position_error, force_error, ...
    theta: np.ndarray  # the weights after the last trial (empty without a network)
    wall_time: float  # s, all trials (the set-up included)


def run_numpy_loop(
    config: Config, trials: int, theta0=None, normalization=None, scheme: str = "rk4", progress=None
) -> NumpyRun:
    """`trials` trials of the closed loop of `config` in plain numpy, fixed-step `scheme`
    ("rk4"; "rk3": Drake's RungeKutta3 tableau) at config.simulation.step (the config's
    integration_scheme is Drake's and is not read). theta0: the initial weights (default: the
    diagram's, network.initial_weights from the config's init and seed); normalization:
    (centre, half-range) of the network's inputs instead of the config's. Raises ValueError,
    naming the field, for a setting it does not model (TypeError for a config that is not one)."""
    started = time.perf_counter()
    if not isinstance(config, Config):
        raise TypeError(
            f"config: must be a mm_drake.config.schema.Config, got {type(config).__name__}"
        )
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials: must be an integer >= 1, got {trials!r}")
    if scheme not in TABLEAUX:
        raise ValueError(f"scheme: must be one of {', '.join(TABLEAUX)}, got {scheme!r}")
    from ..config.resolve import resolve

    config = resolve(config).config
    loop = ClosedLoop(config, normalization)
    n = config.network
    theta = np.zeros(0)
    if n.enabled:
        if theta0 is None:
            spec = make_spec(n.hidden_sizes, n.hidden_scale, n.output_scale, n.biases)
            theta0 = initial_weights(spec, n.init, n.init_scale, n.seed)
        theta = np.array(theta0, dtype=float)
        if theta.shape != (loop.theta_size,):
            raise ValueError(f"theta0: must have {loop.theta_size} weights, got {theta.shape}")
    rows = []
    for trial in range(1, trials + 1):
        trial_started = time.perf_counter()
        metrics, end_theta, _ = loop.run_trial(trial, theta, scheme)
        row = {
            "trial": trial,
            **metrics,
            "weight_norm": float(np.linalg.norm(end_theta)),
            "max_weight_change": float(np.abs(end_theta - theta).max()) if theta.size else 0.0,
            "wall_time": time.perf_counter() - trial_started,
        }
        theta = end_theta
        rows.append(row)
        if progress:
            progress(row)
    return NumpyRun(rows=rows, theta=theta, wall_time=time.perf_counter() - started)


def _check_supported(config: Config) -> None:
    """One line naming the first setting the numpy loop does not model."""

    def refuse(field, value, allowed):
        raise ValueError(f"{field}: the numpy loop supports only {allowed}, got {value!r}")

    if config.baseline.kind != "none":
        refuse("baseline.kind", config.baseline.kind, "'none' (the paper's network or v = 0)")
    if config.force_sensor.time_constant != 0:
        refuse(
            "force_sensor.time_constant",
            config.force_sensor.time_constant,
            "0 (the force loop closed in the plant)",
        )
    default = ScenarioConfig()
    for field in dc.fields(ScenarioConfig):
        value = getattr(config.scenario, field.name)
        if value != getattr(default, field.name):
            refuse(
                f"scenario.{field.name}",
                value,
                f"{getattr(default, field.name)!r} (the ideal plant)",
            )
    if config.network.enabled and config.network.update != "continuous":
        refuse("network.update", config.network.update, "'continuous' (eq. 16 during the trial)")
    s = config.simulation
    if s.publish_period != s.step:
        refuse(
            "simulation.publish_period",
            s.publish_period,
            f"the step {s.step!r} (a sample at every step)",
        )
    steps = s.trial_duration / s.step
    if abs(steps - round(steps)) > 1e-9 * steps:
        refuse(
            "simulation.trial_duration",
            s.trial_duration,
            f"a whole number of steps of {s.step!r} s",
        )
