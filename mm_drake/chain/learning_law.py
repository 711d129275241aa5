"""Robust modifications of the learning law of eq. (16), pure math.

Eq. (16) is Theta_dot = lambda_n (dv/dTheta)^T Delta_v. Each modification below is one function
(its source in a comment); `LearningLaw` holds which are on and `LearningLaw.rate` composes them:

    Theta_dot = Proj( lambda_p (dv/dTheta)^T P dz(Delta_v)
                      - sigma (Theta - Theta_ref) - lambda_p kappa |Delta_v| (Theta - Theta_ref) )

with Theta_ref 0 or the initial weights, Proj the projection onto |Theta - Theta_ref| <= M,
lambda_p the rate of trial p (a schedule across trials; times a factor per layer where the
layers learn at different rates), dz a dead zone, P a preconditioner (P = I: eq. 16), the two
leakage terms (sigma- and e-modification). With every option off this is eq. (16) exactly.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

SCHEDULES = ("constant", "harmonic", "exponential")


def sigma_leakage(theta, theta_ref, sigma: float):
    """-sigma (Theta - Theta_ref): the fixed sigma-modification (leakage) of P. A. Ioannou and
    P. V. Kokotovic, "Instability analysis and improvement of robustness of adaptive control",
    Automatica 20(5), 1984; Ioannou and Sun, Robust Adaptive Control, 1996, ch. 8. With
    Delta_v = 0 the weights decay to Theta_ref as exp(-sigma t)."""
    return -sigma * (np.asarray(theta) - theta_ref)


def e_leakage(theta, theta_ref, delta_v, kappa: float, rate: float):
    """-lambda kappa |Delta_v| (Theta - Theta_ref): the e-modification of K. S. Narendra and
    A. M. Annaswamy, "A new adaptive law for robust adaptation without persistent excitation",
    IEEE TAC 32(2), 1987 (Lewis et al. 1996 use it in mm_drake.systems.adaptive): the leakage grows
    with
    the error and vanishes with it."""
    return (
        -rate * kappa * math.sqrt(float(np.dot(delta_v, delta_v))) * (np.asarray(theta) - theta_ref)
    )


def dead_zone(delta_v, width: float):
    """Delta_v (1 - d / |Delta_v|) where |Delta_v| > d, else 0: the continuous dead zone on the
    error (B. B. Peterson and K. S. Narendra, "Bounded error adaptive control", IEEE TAC 27(6),
    1982; the continuous form: Ioannou and Sun 1996, ch. 8). The law does not learn from errors
    below d, the size of what noise alone puts into Delta_v."""
    delta_v = np.asarray(delta_v, dtype=float)
    norm = math.sqrt(float(np.dot(delta_v, delta_v)))
    if norm <= width:
        return np.zeros_like(delta_v)
    return delta_v * (1.0 - width / norm)


def project_rate(theta, rate, bound: float):
    """The gradient projection onto the ball |Theta| <= M (the projection operator of Ioannou and
    Sun, Robust Adaptive Control, 1996): on or outside the sphere, the outward radial part of
    the rate is removed, (I - Theta Theta^T / |Theta|^2) rate when |Theta| >= M and
    Theta . rate > 0; else the rate itself. The norm then never grows beyond M
    (d|Theta|^2/dt = 2 Theta . rate <= 0 there)."""
    theta = np.asarray(theta, dtype=float)
    squared = float(np.dot(theta, theta))
    outward = float(np.dot(theta, rate))
    if squared < bound * bound or outward <= 0.0:
        return rate
    return rate - (outward / squared) * theta


def project_weights(theta, bound: float):
    """Theta scaled back onto the ball |Theta| <= M (the discrete projection, for weights that
    change only between trials)."""
    theta = np.asarray(theta, dtype=float)
    norm = math.sqrt(float(np.dot(theta, theta)))
    return theta if norm <= bound else theta * (bound / norm)


def scheduled_rate(rate: float, trial: int, schedule: str, trials: float) -> float:
    """lambda_p, the rate of trial p (1-based) across trials: constant lambda_n; harmonic
    lambda_n / (1 + (p - 1) / n), the "search then converge" schedule of C. Darken and J. Moody,
    "Note on learning rate schedules for stochastic optimization", NIPS 1990 (sum lambda_p
    diverges, sum lambda_p^2 converges, as Robbins and Monro ask); exponential
    lambda_n 2^(-(p - 1) / n). n = `trials`: the rate halves at trial n + 1."""
    if schedule == "constant":
        return rate
    if schedule == "harmonic":
        return rate / (1.0 + (trial - 1) / trials)
    if schedule == "exponential":
        return rate * 2.0 ** (-(trial - 1) / trials)
    raise ValueError(f"schedule: must be one of {', '.join(SCHEDULES)}, got {schedule!r}")


def layer_weight_scale(slices, factors):
    """A factor per weight of Theta from one factor per layer (`NetworkSpec.slices`)."""
    size = max(max(w.stop, b.stop if b is not None else 0) for w, b in slices)
    scale = np.ones(size)
    for (w, b), factor in zip(slices, factors):
        scale[w] = factor
        if b is not None:
            scale[b] = factor
    return scale


def gauss_newton_preconditioner(D):
    """P = -D^T for a measured D = d(Delta_v)/dv. If Delta_v = eta + D v with D constant,
    grad_Theta (|Delta_v|^2 / 2) = (dv/dTheta)^T D^T Delta_v, so the rate
    lambda (dv/dTheta)^T P Delta_v is the steepest descent of |Delta_v|^2 and
    d|Delta_v|^2/dt = -2 lambda |(dv/dTheta)^T D^T Delta_v|^2 <= 0. D = -I gives P = I: eq. (16)."""
    return -np.asarray(D, dtype=float).T


@dc.dataclass(frozen=True)
class LearningLaw:
    """Which modifications of eq. (16) are on (each 0 / None / "constant": off)."""

    leakage: float = 0.0  # sigma, 1/s
    e_modification: float = 0.0  # kappa, s^2/rad
    dead_zone: float = 0.0  # d, rad/s^2
    weight_bound: float = 0.0  # M of |Theta - Theta_ref| <= M (0: no projection)
    schedule: str = "constant"
    schedule_trials: float = 50.0
    preconditioner: object = None  # P (n x n), or (P(t_k) (K, n, n), sample period) or None
    weight_scale: object = None  # a factor per weight on the gradient term (per-layer rates)

    @property
    def plain(self) -> bool:
        """Eq. (16) itself, at a constant rate."""
        return (
            self.leakage == 0
            and self.e_modification == 0
            and self.dead_zone == 0
            and self.weight_bound == 0
            and self.schedule == "constant"
            and self.preconditioner is None
            and self.weight_scale is None
        )

    def trial_rate(self, rate: float, trial: int) -> float:
        return scheduled_rate(rate, trial, self.schedule, self.schedule_trials)

    def error(self, delta_v, time: float = 0.0):
        """What the gradient term reads: P dz(Delta_v)."""
        e = dead_zone(delta_v, self.dead_zone) if self.dead_zone > 0 else np.asarray(delta_v)
        P = self.preconditioner
        if P is None:
            return e
        if isinstance(P, tuple):  # sampled along the trial, held between samples
            samples, period = P
            P = samples[min(int(time / period + 1e-9), len(samples) - 1)]
        return P @ e

    def rate(self, theta, theta_ref, delta_v, gradient, rate: float, time: float = 0.0):
        """Theta_dot of the modified law; `gradient(e)` is lambda_p (dv/dTheta)^T e."""
        out = gradient(self.error(delta_v, time))
        if self.weight_scale is not None:
            out = out * self.weight_scale
        if self.leakage > 0:
            out = out + sigma_leakage(theta, theta_ref, self.leakage)
        if self.e_modification > 0:
            out = out + e_leakage(theta, theta_ref, delta_v, self.e_modification, rate)
        if self.weight_bound > 0:
            out = project_rate(np.asarray(theta) - theta_ref, out, self.weight_bound)
        return out
